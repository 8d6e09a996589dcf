// Vehicle tracks: the mission's recorded tracks (REST) once it has started, else the live
// trails sampled from the stream; a connected vehicle's line ends at its live position, so
// the track never lags behind the marker.
import { COLORS } from "../../config.js";
import { hasPosition } from "../../selectors.js";
import { tracePath } from "../paint.js";

// [{id, kind, pts: [[n, e], ...]}] to stroke, pure
export function trackLines(mission, tracks, liveTrails, vehicles) {
  const useMission = !!(mission && mission.started_s !== null && tracks.size > 0);
  const lines = [];
  for (const [id, tr] of useMission ? tracks : liveTrails) {
    const samples = useMission ? tr.points : tr;
    if (samples.length < 2) continue;
    const v = vehicles.get(id);
    const kind = useMission ? tr.kind : v ? v.kind : "other";
    const pts = samples.map((p) => [p[1], p[2]]);
    if (v && v.link_state === "connected" && hasPosition(v)) pts.push([v.pos_ned_m[0], v.pos_ned_m[1]]);
    lines.push({ id, kind, pts });
  }
  return lines;
}

export const tracks = {
  id: "tracks",
  visible: ({ ui }) => ui.tracks,
  draw(ctx, { state, mission, X, Y, dpr }) {
    ctx.lineWidth = 1.2 * dpr;
    ctx.globalAlpha = 0.6;
    for (const line of trackLines(mission, state.tracks, state.liveTrails, state.vehicles)) {
      ctx.strokeStyle = COLORS[line.kind] || COLORS.other;
      ctx.beginPath();
      tracePath(ctx, line.pts, X, Y);
      ctx.stroke();
    }
  },
};
