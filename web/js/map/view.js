// World <-> screen geometry of the map, pure. World is local NED metres (n north, e east),
// bounds are {n0, e0, n1, e1}; screen is canvas device pixels, y down. The transform `xf`
// keeps the aspect ratio (one scale s for both axes) and centres the bounds in the canvas.

export const DEFAULT_BOUNDS = { n0: -100, e0: -100, n1: 100, e1: 100 };
const MIN_SPAN_M = 60; // a single vehicle still gets a readable neighbourhood
const PAD = 0.15; // of the span, around the fitted points
const SHRINK_AT = 3; // refit when the kept view is this many times too large

export function fitTransform(b, W, H, margin, dpr = 1) {
  const s = Math.min((W - 2 * margin) / (b.e1 - b.e0), (H - 2 * margin) / (b.n1 - b.n0));
  const ox = (W - s * (b.e1 - b.e0)) / 2;
  const oy = (H - s * (b.n1 - b.n0)) / 2;
  return { s, ox, oy, b, W, H, dpr };
}

// X(e), Y(n): the projection painters use (a closure is cheaper than passing xf around)
export function projector(xf) {
  const { s, ox, oy, b, H } = xf;
  return { X: (e) => ox + (e - b.e0) * s, Y: (n) => H - oy - (n - b.n0) * s };
}

export function screenToWorld(xf, x, y) {
  return { e: xf.b.e0 + (x - xf.ox) / xf.s, n: xf.b.n0 + (xf.H - xf.oy - y) / xf.s };
}

// the world rectangle the whole canvas shows (wider than b on the letterboxed axis)
export function visibleBounds(xf) {
  return {
    e0: xf.b.e0 - xf.ox / xf.s, e1: xf.b.e0 + (xf.W - xf.ox) / xf.s,
    n0: xf.b.n0 - xf.oy / xf.s, n1: xf.b.n0 + (xf.H - xf.oy) / xf.s,
  };
}

// wheel zoom about world point p: the point under the cursor stays put
export function zoomBounds(b, p, deltaY) {
  const k = Math.exp(Math.max(-1, Math.min(1, deltaY * 0.002)));
  return {
    n0: p.n - (p.n - b.n0) * k, n1: p.n + (b.n1 - p.n) * k,
    e0: p.e - (p.e - b.e0) * k, e1: p.e + (b.e1 - p.e) * k,
  };
}

// drag by (dx, dy) CSS pixels at sCss pixels per metre: the map follows the pointer
export function panBounds(b, dx, dy, sCss) {
  const de = dx / sCss;
  const dn = dy / sCss;
  return { n0: b.n0 + dn, n1: b.n1 + dn, e0: b.e0 - de, e1: b.e1 - de };
}

export function areaBounds(area) {
  return { n0: 0, e0: 0, n1: area.cells_x * area.cell_size_m, e1: area.cells_y * area.cell_size_m };
}

// [n, e] points the automatic view fits: vehicles of the mode's kind, plus the formation's
// leader and centre unless only UAVs are wanted
export function viewPoints(vehicles, overlay, mode) {
  const pts = [];
  for (const v of vehicles) {
    if (mode !== "auto" && v.kind !== mode) continue;
    if (v.pos_ned_m && v.pos_ned_m[0] !== null) pts.push([v.pos_ned_m[0], v.pos_ned_m[1]]);
  }
  if (mode !== "uav") {
    for (const key of ["leader", "centre"]) {
      const p = overlay[key] && overlay[key].pos_ne_m;
      if (p) pts.push(p);
    }
  }
  return pts;
}

// The automatic view: the search area in "auto" mode when there is one, else the points with
// padding. Hysteresis: the previous view is kept while everything fits in it and it is not far
// too large, so the map does not breathe with every move. Returns {bounds, view} (view: the
// state's new remembered view).
export function autoView(mode, area, pts, prev) {
  if (mode === "auto" && area && area.cells_x) return { bounds: areaBounds(area), view: prev };
  if (!pts.length) return { bounds: prev || DEFAULT_BOUNDS, view: prev };
  let n0 = Infinity, e0 = Infinity, n1 = -Infinity, e1 = -Infinity;
  for (const [n, e] of pts) {
    n0 = Math.min(n0, n); n1 = Math.max(n1, n); e0 = Math.min(e0, e); e1 = Math.max(e1, e);
  }
  const span = Math.max(n1 - n0, e1 - e0, MIN_SPAN_M);
  const pad = span * PAD;
  const v = prev;
  if (v && v.mode === mode && n0 >= v.n0 && e0 >= v.e0 && n1 <= v.n1 && e1 <= v.e1) {
    const vs = Math.max(v.n1 - v.n0, v.e1 - v.e0);
    if (vs < SHRINK_AT * (span + 2 * pad)) return { bounds: v, view: v };
  }
  const view = { n0: n0 - pad, e0: e0 - pad, n1: n1 + pad, e1: e1 + pad, mode };
  return { bounds: view, view };
}

// the largest 1-2-5 length (metres) not longer than `raw`, for the scale bar
export function niceLength(raw) {
  const exp = Math.pow(10, Math.floor(Math.log10(raw)));
  return [1, 2, 5, 10].map((k) => k * exp).filter((k) => k <= raw).pop() || exp;
}
