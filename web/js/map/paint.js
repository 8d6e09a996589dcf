// Canvas helpers shared by the painters (each painter stays a few lines of "what", these are
// the "how"). pts are [n, e] pairs unless an accessor says otherwise.

export function tracePath(ctx, pts, X, Y, n = (p) => p[0], e = (p) => p[1]) {
  pts.forEach((p, k) => (k ? ctx.lineTo(X(e(p)), Y(n(p))) : ctx.moveTo(X(e(p)), Y(n(p)))));
}

export function font(ctx, px, dpr) {
  ctx.font = `${px * dpr}px system-ui`;
}
