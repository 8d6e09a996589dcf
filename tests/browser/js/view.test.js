// World <-> screen transforms of the map: known answers and round trips.
import {
  areaBounds, autoView, DEFAULT_BOUNDS, fitTransform, niceLength, panBounds, projector,
  screenToWorld, viewPoints, visibleBounds, zoomBounds,
} from "../../../web/js/map/view.js";
import { close, deepEq, eq, ok, rng, test } from "./harness.js";

const B = { n0: 0, e0: 0, n1: 100, e1: 200 };

test("fitTransform keeps the aspect and centres the bounds (letterboxed vertically)", () => {
  const xf = fitTransform(B, 400, 400, 0);
  eq(xf.s, 2); // 200 m of east over 400 px
  eq(xf.ox, 0);
  eq(xf.oy, 100); // 100 m of north = 200 px, centred in 400
  const { X, Y } = projector(xf);
  eq(X(0), 0);
  eq(X(200), 400);
  eq(Y(0), 300); // north up: n0 at the bottom of the band
  eq(Y(100), 100);
});

test("the margin shrinks the scale on both sides", () => {
  const xf = fitTransform(B, 440, 400, 20);
  eq(xf.s, 2);
  eq(xf.ox, 20);
});

test("screenToWorld inverts the projection (random points, several transforms)", () => {
  const r = rng(7);
  for (let k = 0; k < 50; k++) {
    const b = { n0: -500 * r(), e0: -500 * r(), n1: 10 + 800 * r(), e1: 10 + 800 * r() };
    const xf = fitTransform(b, 200 + 600 * r(), 200 + 600 * r(), 24 * r(), 1 + r());
    const { X, Y } = projector(xf);
    const n = b.n0 + (b.n1 - b.n0) * r();
    const e = b.e0 + (b.e1 - b.e0) * r();
    const w = screenToWorld(xf, X(e), Y(n));
    close(w.n, n, 1e-6, "n");
    close(w.e, e, 1e-6, "e");
  }
});

test("visibleBounds is the whole canvas and contains the fitted bounds", () => {
  const xf = fitTransform(B, 400, 400, 0);
  deepEq(visibleBounds(xf), { e0: 0, e1: 200, n0: -50, n1: 150 });
  const v = visibleBounds(fitTransform(B, 333, 517, 11));
  ok(v.n0 <= B.n0 && v.n1 >= B.n1 && v.e0 <= B.e0 && v.e1 >= B.e1);
});

test("zoomBounds keeps the point under the cursor fixed on screen", () => {
  const xf = fitTransform(B, 400, 400, 0);
  const p = screenToWorld(xf, 300, 120);
  const zoomed = zoomBounds(visibleBounds(xf), p, -240);
  const xf2 = fitTransform(zoomed, 400, 400, 0); // a manual view is drawn without margin
  const { X, Y } = projector(xf2);
  close(X(p.e), 300, 1e-6);
  close(Y(p.n), 120, 1e-6);
  ok(xf2.s > xf.s, "a negative wheel delta zooms in");
  close(zoomBounds(B, { n: 50, e: 100 }, 1e6).n1 - 50, 50 * Math.E, 1e-9, "clamped to e^1");
});

test("panBounds follows the pointer: dragging right shows what is west", () => {
  deepEq(panBounds(B, 20, 10, 2), { n0: 5, n1: 105, e0: -10, e1: 190 });
});

test("areaBounds: cells_x north cells by cells_y east cells", () => {
  deepEq(areaBounds({ cells_x: 100, cells_y: 50, cell_size_m: 10 }), { n0: 0, e0: 0, n1: 1000, e1: 500 });
});

test("viewPoints filters by kind and adds leader and centre except for UAVs only", () => {
  const vs = [
    { kind: "uav", pos_ned_m: [1, 2, -30] }, { kind: "ugv", pos_ned_m: [3, 4, 0] },
    { kind: "ugv", pos_ned_m: [null, null, null] },
  ];
  const ov = { leader: { pos_ne_m: [9, 9] }, centre: { pos_ne_m: [8, 8] } };
  deepEq(viewPoints(vs, ov, "auto"), [[1, 2], [3, 4], [9, 9], [8, 8]]);
  deepEq(viewPoints(vs, ov, "ugv"), [[3, 4], [9, 9], [8, 8]]);
  deepEq(viewPoints(vs, ov, "uav"), [[1, 2]]);
});

test("autoView: the area in auto mode, the default with nothing to fit", () => {
  const area = { cells_x: 10, cells_y: 20, cell_size_m: 5 };
  deepEq(autoView("auto", area, [[1, 1]], null), { bounds: { n0: 0, e0: 0, n1: 50, e1: 100 }, view: null });
  deepEq(autoView("ugv", null, [], null), { bounds: DEFAULT_BOUNDS, view: null });
});

test("autoView pads the points by 15 % of the span (at least 60 m)", () => {
  const { bounds, view } = autoView("ugv", null, [[0, 0], [100, 40]], null);
  deepEq(bounds, { n0: -15, e0: -15, n1: 115, e1: 55, mode: "ugv" });
  eq(view, bounds);
  deepEq(autoView("uav", null, [[10, 10]], null).bounds, { n0: 1, e0: 1, n1: 19, e1: 19, mode: "uav" });
});

test("autoView hysteresis: keeps a view that still fits, refits one far too large", () => {
  const first = autoView("ugv", null, [[0, 0], [100, 100]], null).view;
  eq(autoView("ugv", null, [[10, 10], [90, 90]], first).view, first, "still fits");
  const moved = autoView("ugv", null, [[500, 500], [600, 600]], first).view;
  ok(moved !== first && moved.n0 > 400, "points left the view");
  const tiny = autoView("ugv", null, [[50, 50], [51, 51]], first).view;
  eq(tiny, first, "3x rule: 130 m view vs 78 m wanted is kept");
  const huge = { n0: -1e4, e0: -1e4, n1: 1e4, e1: 1e4, mode: "ugv" };
  ok(autoView("ugv", null, [[0, 0], [10, 10]], huge).view !== huge, "far too large");
  ok(autoView("uav", null, [[10, 10], [90, 90]], first).view !== first, "another mode refits");
});

test("niceLength: the largest 1-2-5 step not above the length", () => {
  for (const [raw, nice] of [[137, 100], [250, 200], [7.3, 5], [1000, 1000], [999, 500], [0.42, 0.2]]) {
    close(niceLength(raw), nice, 1e-12, `${raw}`);
  }
});
