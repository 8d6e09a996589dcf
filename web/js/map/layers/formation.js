// The flock's reference points from the overlay: the UGV group centre (a cross) and the
// virtual leader (a diamond with a heading tick along its velocity).
import { COLORS } from "../../config.js";

// the end of a tick of length len from (x, y) along velocity [vn, ve] (screen y points south)
export function headingTip(x, y, vel, len) {
  const sp = Math.hypot(vel[0], vel[1]) || 1;
  return [x + (vel[1] / sp) * len, y - (vel[0] / sp) * len];
}

function drawCentre(ctx, x, y, dpr) {
  const r = 6 * dpr;
  ctx.strokeStyle = COLORS.centre;
  ctx.lineWidth = 1.5 * dpr;
  ctx.beginPath();
  ctx.moveTo(x - r, y); ctx.lineTo(x + r, y);
  ctx.moveTo(x, y - r); ctx.lineTo(x, y + r);
  ctx.stroke();
}

function drawLeader(ctx, x, y, vel, dpr) {
  const r = 7 * dpr;
  ctx.fillStyle = COLORS.leader;
  ctx.beginPath();
  ctx.moveTo(x, y - r); ctx.lineTo(x + r, y); ctx.lineTo(x, y + r); ctx.lineTo(x - r, y);
  ctx.closePath();
  ctx.fill();
  if (!vel) return;
  ctx.strokeStyle = COLORS.leader;
  ctx.lineWidth = 1.5 * dpr;
  ctx.beginPath();
  ctx.moveTo(x, y);
  ctx.lineTo(...headingTip(x, y, vel, 3 * r));
  ctx.stroke();
}

export const formation = {
  id: "formation",
  draw(ctx, { overlay, X, Y, dpr }) {
    const centre = overlay.centre && overlay.centre.pos_ne_m;
    if (centre) drawCentre(ctx, X(centre[1]), Y(centre[0]), dpr);
    const leader = overlay.leader && overlay.leader.pos_ne_m;
    if (leader) drawLeader(ctx, X(leader[1]), Y(leader[0]), overlay.leader.vel_ne_m_s, dpr);
  },
};
