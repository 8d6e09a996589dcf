// Safety alerts from the live closest-approach monitor: a red line between the two vehicles
// of every pair inside a separation threshold, a ring around each, and the distance.
import { COLORS } from "../../config.js";

// the pairs whose both vehicles have a position, as [[n, e], [n, e], alert]
export function alertSegments(alerts, vehicles) {
  const out = [];
  for (const a of alerts) {
    const p = a.vehicles.map((id) => vehicles.get(id));
    if (p.every((v) => v && v.pos_ned_m && v.pos_ned_m[0] !== null)) {
      out.push([p[0].pos_ned_m, p[1].pos_ned_m, a]);
    }
  }
  return out;
}

export const safety = {
  id: "safety",
  visible: ({ state }) => state.safetyAlerts.length > 0,
  draw(ctx, { state, X, Y, dpr }) {
    ctx.strokeStyle = COLORS.alert;
    ctx.fillStyle = COLORS.alert;
    ctx.lineWidth = 2.5 * dpr;
    ctx.font = `${11 * dpr}px system-ui, sans-serif`;
    for (const [a, b, alert] of alertSegments(state.safetyAlerts, state.vehicles)) {
      const [xa, ya, xb, yb] = [X(a[1]), Y(a[0]), X(b[1]), Y(b[0])];
      ctx.beginPath();
      ctx.moveTo(xa, ya); ctx.lineTo(xb, yb);
      for (const [x, y] of [[xa, ya], [xb, yb]]) {
        ctx.moveTo(x + 9 * dpr, y);
        ctx.arc(x, y, 9 * dpr, 0, 2 * Math.PI);
      }
      ctx.stroke();
      ctx.fillText(`${alert.distance_m.toFixed(1)} m`, (xa + xb) / 2 + 6 * dpr, (ya + yb) / 2);
    }
  },
};
