// The scale bar (a round 1-2-5 length near 120 CSS pixels) and the north arrow, last, so
// they stay readable over everything.
import { scaleLabel } from "../../format.js";
import { font } from "../paint.js";
import { niceLength } from "../view.js";

// {metres, px}: the bar for s device pixels per metre
export function scaleBar(s, dpr) {
  const metres = niceLength((120 * dpr) / s);
  return { metres, px: metres * s };
}

export const scalebar = {
  id: "scalebar",
  draw(ctx, { s, W, H, dpr }) {
    const { metres, px } = scaleBar(s, dpr);
    const x0 = 14 * dpr;
    const y0 = H - 12 * dpr;
    ctx.strokeStyle = "#d8dde6";
    ctx.lineWidth = 2 * dpr;
    ctx.beginPath();
    ctx.moveTo(x0, y0); ctx.lineTo(x0 + px, y0);
    ctx.stroke();
    ctx.fillStyle = "#d8dde6";
    font(ctx, 11, dpr);
    ctx.fillText(scaleLabel(metres), x0, y0 - 5 * dpr);
    ctx.fillText("N↑", W - 28 * dpr, 18 * dpr);
  },
};
