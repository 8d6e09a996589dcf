// Vehicles on top: an arrowhead along the heading (UAVs larger than UGVs), grey when the link
// is lost, labelled with the vehicle id.
import { COLORS } from "../../config.js";
import { hasPosition } from "../../selectors.js";
import { font } from "../paint.js";

export function vehicleColor(v) {
  return v.link_state === "connected" ? COLORS[v.kind] || COLORS.other : COLORS.lost;
}

// the arrowhead's outline for a marker of radius `size`, pointing up (north) before rotation
export function arrowOutline(size) {
  return [[0, -size], [size * 0.65, size * 0.8], [0, size * 0.35], [-size * 0.65, size * 0.8]];
}

function drawArrow(ctx, x, y, headingDeg, size, color) {
  ctx.save();
  ctx.translate(x, y);
  ctx.rotate(((headingDeg || 0) * Math.PI) / 180);
  ctx.beginPath();
  arrowOutline(size).forEach(([px, py], k) => (k ? ctx.lineTo(px, py) : ctx.moveTo(px, py)));
  ctx.closePath();
  ctx.fillStyle = color;
  ctx.fill();
  ctx.strokeStyle = "#000";
  ctx.lineWidth = 1;
  ctx.stroke();
  ctx.restore();
}

export const vehicles = {
  id: "vehicles",
  draw(ctx, { state, X, Y, dpr }) {
    font(ctx, 10, dpr);
    for (const v of state.vehicles.values()) {
      if (!hasPosition(v)) continue;
      const x = X(v.pos_ned_m[1]);
      const y = Y(v.pos_ned_m[0]);
      const size = (v.kind === "uav" ? 9 : 7) * dpr;
      drawArrow(ctx, x, y, v.heading_deg, size, vehicleColor(v));
      ctx.fillStyle = "#c8ced8";
      ctx.fillText(v.id, x + size, y - size * 0.4);
    }
  },
};
