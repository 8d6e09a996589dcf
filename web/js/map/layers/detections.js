// Detections reported by the mission (REST): a circled cross at the estimated position.
import { COLORS } from "../../config.js";

export const detections = {
  id: "detections",
  visible: ({ ui }) => ui.detections,
  draw(ctx, { state, X, Y, dpr }) {
    const r = 6 * dpr;
    ctx.strokeStyle = COLORS.det;
    ctx.lineWidth = 2 * dpr;
    for (const d of state.detections) {
      const x = X(d.pos_ne_m[1]);
      const y = Y(d.pos_ne_m[0]);
      ctx.beginPath();
      ctx.arc(x, y, r, 0, 2 * Math.PI);
      ctx.moveTo(x - r, y - r); ctx.lineTo(x + r, y + r);
      ctx.moveTo(x + r, y - r); ctx.lineTo(x - r, y + r);
      ctx.stroke();
    }
  },
};
