// Planned paths from the program's overlay (e.g. the search's next waypoints), dashed.
import { tracePath } from "../paint.js";

export function plannedPaths(overlay) {
  return Object.values(overlay.planned || {}).filter((p) => Array.isArray(p) && p.length >= 2);
}

export const planned = {
  id: "planned",
  visible: ({ ui, overlay }) => ui.planned && !!overlay.planned,
  draw(ctx, { overlay, X, Y, dpr }) {
    ctx.setLineDash([4 * dpr, 4 * dpr]);
    ctx.lineWidth = 1 * dpr;
    ctx.strokeStyle = "#c8c8c8";
    for (const path of plannedPaths(overlay)) {
      ctx.beginPath();
      tracePath(ctx, path, X, Y);
      ctx.stroke();
    }
  },
};
