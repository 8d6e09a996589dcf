// Plot series: which series, what ranges, and decimation that keeps the drawn line.
import { decimate, pickSeries, plotVisible, timeSpan, valueRange } from "../../../web/js/series.js";
import { deepEq, eq, ok, rng, test } from "./harness.js";

test("pickSeries: the first named series that has points", () => {
  const series = { a: [], b: [[0, 1]], c: [[0, 2]] };
  deepEq(pickSeries(series, ["a", "b", "c"]), { name: "b", points: [[0, 1]] });
  eq(pickSeries(series, ["x"]), null);
});

test("timeSpan over both series, never empty", () => {
  deepEq(timeSpan([{ points: [[2, 0], [5, 0]] }, { points: [[1, 0], [3, 0]] }]), [1, 5]);
  deepEq(timeSpan([null, { points: [[4, 0]] }]), [4, 5]);
});

test("valueRange: data range unless fixed, gaps ignored, never empty", () => {
  const pts = [[0, 2], [1, null], [2, 8]];
  deepEq(valueRange(pts, {}), [2, 8]);
  deepEq(valueRange(pts, { min: 0 }), [0, 8]);
  deepEq(valueRange(pts, { min: 0, max: 1 }), [0, 1]);
  deepEq(valueRange([[0, 3]], {}), [3, 4]);
});

test("decimate leaves short series alone", () => {
  const pts = [[0, 1], [1, 2], [2, 3]];
  eq(decimate(pts, 0, 2, 10), pts);
});

test("decimate: first, min, max and last of every column, in time order", () => {
  const r = rng(3);
  const pts = [];
  for (let k = 0; k < 10000; k++) pts.push([k / 100, Math.sin(k / 300) + r()]);
  const cols = 50;
  const out = decimate(pts, 0, 99.99, cols);
  ok(out.length <= 4 * cols, `bounded: ${out.length}`);
  eq(out[0], pts[0]);
  eq(out[out.length - 1], pts[pts.length - 1]);
  for (let k = 1; k < out.length; k++) ok(out[k][0] > out[k - 1][0], "time order");
  for (let c = 0; c < cols; c++) {
    const inCol = pts.filter((p) => Math.min(cols - 1, Math.floor((p[0] / 99.99) * cols)) === c);
    const kept = out.filter((p) => inCol.includes(p));
    eq(Math.min(...kept.map((p) => p[1])), Math.min(...inCol.map((p) => p[1])), `min of column ${c}`);
    eq(Math.max(...kept.map((p) => p[1])), Math.max(...inCol.map((p) => p[1])), `max of column ${c}`);
    eq(kept[0], inCol[0], `first of column ${c}`);
    eq(kept[kept.length - 1], inCol[inCol.length - 1], `last of column ${c}`);
  }
});

test("decimate keeps every gap (the pen lifts there)", () => {
  const pts = [];
  for (let k = 0; k < 1000; k++) pts.push([k, k % 250 === 100 ? null : k]);
  const out = decimate(pts, 0, 999, 10);
  deepEq(out.filter((p) => p[1] === null).map((p) => p[0]), [100, 350, 600, 850]);
});

test("plotVisible: the mission kind's plot, or every plot for other kinds", () => {
  ok(plotVisible(null, "search") && plotVisible(null, "flocking"));
  ok(plotVisible({ kind: "search" }, "search"));
  ok(!plotVisible({ kind: "search" }, "flocking"));
  ok(plotVisible({ kind: "none" }, "flocking"));
});
