// Metric time series for the plots, pure: which series a plot shows, its time and value
// ranges, and decimation to the plot's pixel columns. A series is [[t_s, value|null], ...] in
// time order; null is a gap (the pen lifts).

// the first of `names` that has points (programs name the same quantity differently)
export function pickSeries(series, names) {
  for (const n of names) if (series[n] && series[n].length) return { name: n, points: series[n] };
  return null;
}

// [t0, t1] over the picked series, never empty
export function timeSpan(picked) {
  let t0 = Infinity, t1 = -Infinity;
  for (const S of picked) {
    if (!S) continue;
    t0 = Math.min(t0, S.points[0][0]);
    t1 = Math.max(t1, S.points[S.points.length - 1][0]);
  }
  if (!(t1 > t0)) t1 = t0 + 1;
  return [t0, t1];
}

// [lo, hi] of the values; a configured min or max is fixed (coverage is always 0..1)
export function valueRange(points, cfg) {
  let lo = cfg.min !== undefined ? cfg.min : Infinity;
  let hi = cfg.max !== undefined ? cfg.max : -Infinity;
  for (const p of points) {
    if (p[1] === null) continue;
    if (cfg.min === undefined) lo = Math.min(lo, p[1]);
    if (cfg.max === undefined) hi = Math.max(hi, p[1]);
  }
  if (!(hi > lo)) hi = lo + 1;
  return [lo, hi];
}

// M4 decimation: per column over [t0, t1] keep the first, lowest, highest and last point (in
// time order) and every gap. With sub-pixel columns this keeps the line's envelope exactly
// (only anti-aliased edges can differ) at a cost bounded by the plot's width, however long the
// mission runs; a series of at most 4 points per column is returned as is
export function decimate(points, t0, t1, columns) {
  if (points.length <= 4 * columns) return points;
  const out = [];
  let col = null;
  let idx = [];
  const flush = () => {
    for (const i of [...new Set(idx)].sort((a, b) => a - b)) out.push(points[i]);
    col = null;
    idx = [];
  };
  const width = t1 - t0 || 1;
  for (let i = 0; i < points.length; i++) {
    const p = points[i];
    if (p[1] === null) {
      flush();
      out.push(p);
      continue;
    }
    const c = Math.min(columns - 1, Math.max(0, Math.floor(((p[0] - t0) / width) * columns)));
    if (c !== col) {
      flush();
      col = c;
      idx = [i, i, i, i];
    } else {
      if (p[1] < points[idx[1]][1]) idx[1] = i;
      if (p[1] > points[idx[2]][1]) idx[2] = i;
      idx[3] = i;
    }
  }
  flush();
  return out;
}

// a plot box shows when its kind is the mission's; with no mission, or a mission of another
// kind (none, a new program), every plot shows
export function plotVisible(mission, boxKind, kinds = ["search", "flocking"]) {
  return !(mission && kinds.includes(mission.kind) && boxKind !== mission.kind);
}
