// Threat zones (prior information: drawn before the mission starts): filled polygons in the
// kind's colour, labelled at the vertex centroid.
import { COLORS } from "../../config.js";
import { font, tracePath } from "../paint.js";

export function centroid(poly) {
  const n = poly.reduce((acc, p) => acc + p[0], 0) / poly.length;
  const e = poly.reduce((acc, p) => acc + p[1], 0) / poly.length;
  return [n, e];
}

export function threatLabel(z) {
  return `${z.id} (${z.kind.replace("_", " ")})`;
}

export function threatRgb(kind) {
  return COLORS.threat[kind] || "200,200,200";
}

export const threats = {
  id: "threats",
  draw(ctx, { overlay, X, Y, dpr }) {
    font(ctx, 11, dpr);
    for (const z of overlay.threats || []) {
      const poly = z.polygon_ne_m || [];
      if (poly.length < 3) continue;
      const rgb = threatRgb(z.kind);
      ctx.beginPath();
      tracePath(ctx, poly, X, Y);
      ctx.closePath();
      ctx.fillStyle = `rgba(${rgb},0.28)`;
      ctx.fill();
      ctx.strokeStyle = `rgba(${rgb},0.95)`;
      ctx.lineWidth = 1.5 * dpr;
      ctx.stroke();
      const [cn, ce] = centroid(poly);
      ctx.fillStyle = "#e6e6e6";
      ctx.fillText(threatLabel(z), X(ce) + 3, Y(cn));
    }
  },
};
