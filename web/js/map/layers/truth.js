// The simulator's true targets, only when the operator asks and the runtime is a simulation:
// an open square with the target's id, to compare against detections.
import { COLORS } from "../../config.js";
import { font } from "../paint.js";

export const truth = {
  id: "truth",
  visible: ({ ui, state }) => ui.truth && state.truthAvailable,
  draw(ctx, { state, X, Y, dpr }) {
    const r = 7 * dpr;
    ctx.strokeStyle = COLORS.truth;
    ctx.fillStyle = COLORS.truth;
    ctx.lineWidth = 2 * dpr;
    font(ctx, 11, dpr);
    for (const t of state.truth) {
      const x = X(t.pos_ne_m[1]);
      const y = Y(t.pos_ne_m[0]);
      ctx.strokeRect(x - r, y - r, 2 * r, 2 * r);
      if (t.id) ctx.fillText(t.id, x + r + 2, y - r);
    }
  },
};
