// Joining new pieces to what the dashboard holds: trails, series, track pages.
import { appendLatest, appendTrail, mergeTracks } from "../../../web/js/merge.js";
import { deepEq, eq, test } from "./harness.js";

test("appendTrail: one sample per step, the newest maxPoints kept", () => {
  const trail = [];
  for (let k = 0; k < 50; k++) appendTrail(trail, k * 0.5, [k, -k, 0], 10, 1.0);
  eq(trail.length, 10);
  deepEq(trail[0], [15, 30, -30, 0]);
  deepEq(trail[9], [24, 48, -48, 0]);
});

test("appendLatest: a repeated point is not appended twice, an older one never", () => {
  const series = { a: [[1, 10]] };
  appendLatest(series, { a: [1, 10], b: [0, 5] });
  appendLatest(series, { a: [0.5, 7] });
  appendLatest(series, { a: [2, 11] });
  deepEq(series, { a: [[1, 10], [2, 11]], b: [[0, 5]] });
  appendLatest(series, undefined);
});

test("mergeTracks: new vehicles added, pages appended after the last time, until advances", () => {
  const tracks = new Map();
  let until = mergeTracks(tracks, [
    { vehicle: "a", kind: "uav", points: [[0, 1, 1, 0], [1, 2, 2, 0]] },
    { vehicle: "b", kind: "ugv", points: [] },
  ], null);
  eq(until, 1);
  until = mergeTracks(tracks, [
    { vehicle: "a", kind: "uav", points: [[1, 2, 2, 0], [2, 3, 3, 0]] }, // overlaps by one
    { vehicle: "b", kind: "ugv", points: [[3, 0, 0, 0]] },
  ], until);
  eq(until, 3);
  deepEq(tracks.get("a").points.map((p) => p[0]), [0, 1, 2]);
  deepEq(tracks.get("b"), { kind: "ugv", points: [[3, 0, 0, 0]] });
  eq(mergeTracks(tracks, [{ vehicle: "a", kind: "uav", points: [[0.5, 0, 0, 0]] }], until), 3,
    "an old page never moves until back");
});
