// How incoming pieces join what the dashboard already holds: stream samples into live trails,
// the stream's latest metric points into series, REST track pages into tracks. Pure (arrays and
// Maps in, mutated in place), so appending stays O(new points) and is unit-tested.

// one [t, n, e, d] sample per `stepS` of sim time, the newest `maxPoints` kept
export function appendTrail(trail, t, pos, maxPoints, stepS) {
  const last = trail[trail.length - 1];
  if (last && t - last[0] < stepS) return false;
  trail.push([t, pos[0], pos[1], pos[2]]);
  if (trail.length > maxPoints) trail.splice(0, trail.length - maxPoints);
  return true;
}

// {name: [t, value]} -> series[name] gets the point when it is newer than its last one (the
// stream repeats a point until the program produces the next)
export function appendLatest(series, latest) {
  for (const [name, point] of Object.entries(latest || {})) {
    const arr = series[name] || (series[name] = []);
    const last = arr[arr.length - 1];
    if (!last || point[0] > last[0]) arr.push(point);
  }
}

// a page of GET missions/{id}/tracks?since_s=... into tracks (Map vehicle -> {kind, points});
// returns the newest time seen, the next page's since_s
export function mergeTracks(tracks, page, until) {
  for (const tr of page) {
    const cur = tracks.get(tr.vehicle);
    if (!cur) {
      tracks.set(tr.vehicle, { kind: tr.kind, points: tr.points });
    } else {
      const last = cur.points.length ? cur.points[cur.points.length - 1][0] : -Infinity;
      for (const p of tr.points) if (p[0] > last) cur.points.push(p);
    }
    const lastT = tr.points.length ? tr.points[tr.points.length - 1][0] : null;
    if (lastT !== null && (until === null || lastT > until)) until = lastT;
  }
  return until;
}

// REST overlay (static: area, threats) under the stream's (live: leader, planned...): the
// stream's payload may omit the static parts, which then come from REST
export function mergeOverlay(rest = {}, live = {}) {
  const merged = { ...rest, ...live };
  if (!Array.isArray(live.threats)) merged.threats = rest.threats || [];
  if (!live.area && rest.area) merged.area = rest.area;
  return merged;
}
