// The map's layer list and painters: order, isolation, what they draw, and real pixels from
// drawMap on a canvas in this Chromium.
import { LUT } from "../../../web/js/colormap.js";
import { LAYERS } from "../../../web/js/map/layers/index.js";
import { headingTip } from "../../../web/js/map/layers/formation.js";
import { plannedPaths } from "../../../web/js/map/layers/planned.js";
import { scaleBar } from "../../../web/js/map/layers/scalebar.js";
import { centroid, threatLabel, threatRgb } from "../../../web/js/map/layers/threats.js";
import { trackLines } from "../../../web/js/map/layers/tracks.js";
import { arrowOutline, vehicleColor } from "../../../web/js/map/layers/vehicles.js";
import { layerFromResponse } from "../../../web/js/map/raster.js";
import { drawLayers, drawMap } from "../../../web/js/map/render.js";
import { projector } from "../../../web/js/map/view.js";
import { createState } from "../../../web/js/state.js";
import { close, deepEq, eq, ok, test } from "./harness.js";

test("layers bottom to top: heat map first, scale bar last, vehicles over tracks", () => {
  const ids = LAYERS.map((l) => l.id);
  eq(new Set(ids).size, ids.length, "unique ids");
  eq(ids[0], "heatmap");
  eq(ids[ids.length - 1], "scalebar");
  ok(ids.indexOf("tracks") < ids.indexOf("vehicles") && ids.indexOf("threats") < ids.indexOf("tracks"));
  ok(LAYERS.every((l) => typeof l.draw === "function"));
});

test("drawLayers isolates painters and skips invisible ones", () => {
  const ctx = document.createElement("canvas").getContext("2d");
  const seen = [];
  const messy = { id: "messy", draw: (c) => { c.globalAlpha = 0.1; c.fillStyle = "#ff0000"; c.setLineDash([2, 2]); } };
  const probe = { id: "probe", draw: (c) => seen.push([c.globalAlpha, c.fillStyle, c.getLineDash().length]) };
  const hidden = { id: "hidden", visible: () => false, draw: () => seen.push("drawn") };
  drawLayers(ctx, {}, [messy, hidden, probe]);
  deepEq(seen, [[1, "#000000", 0]]);
});

test("trackLines: recorded tracks once started, ending at the live position", () => {
  const vehicles = new Map([
    ["a", { kind: "uav", link_state: "connected", pos_ned_m: [9, 9, -5] }],
    ["b", { kind: "ugv", link_state: "lost", pos_ned_m: [7, 7, 0] }],
  ]);
  const tracks = new Map([["a", { kind: "uav", points: [[0, 1, 2, 0], [1, 3, 4, 0]] }],
    ["b", { kind: "ugv", points: [[0, 5, 5, 0], [1, 6, 6, 0]] }]]);
  const live = new Map([["a", [[0, 0, 0, 0], [1, 1, 1, 0]]]]);
  deepEq(trackLines({ started_s: 0 }, tracks, live, vehicles), [
    { id: "a", kind: "uav", pts: [[1, 2], [3, 4], [9, 9]] },
    { id: "b", kind: "ugv", pts: [[5, 5], [6, 6]] }, // lost: no live head
  ]);
  deepEq(trackLines({ started_s: null }, tracks, live, vehicles), [
    { id: "a", kind: "uav", pts: [[0, 0], [1, 1], [9, 9]] },
  ], "not started: the stream's live trails");
  deepEq(trackLines(null, new Map(), new Map([["z", [[0, 0, 0, 0], [1, 1, 1, 0]]]]), new Map())[0].kind,
    "other", "an unknown vehicle's trail");
});

test("painter geometry: centroid, labels, planned paths, heading tick, arrow, scale", () => {
  deepEq(centroid([[0, 0], [0, 2], [2, 2], [2, 0]]), [1, 1]);
  eq(threatLabel({ id: "Fd1", kind: "no_fly" }), "Fd1 (no fly)");
  eq(threatRgb("no_fly"), "220,40,40");
  eq(threatRgb("volcano"), "200,200,200");
  deepEq(plannedPaths({ planned: { a: [[0, 0], [1, 1]], b: [[0, 0]], c: null } }), [[[0, 0], [1, 1]]]);
  deepEq(plannedPaths({}), []);
  deepEq(headingTip(10, 10, [1, 0], 5), [10, 5], "north is up the screen");
  deepEq(headingTip(10, 10, [0, 2], 5), [15, 10], "east is right");
  deepEq(arrowOutline(10)[0], [0, -10], "the tip points north before rotation");
  eq(vehicleColor({ kind: "uav", link_state: "connected" }), "#2878ff");
  eq(vehicleColor({ kind: "uav", link_state: "lost" }), "#969696");
  eq(vehicleColor({ kind: "boat", link_state: "connected" }), "#b0b0b0");
  const bar = scaleBar(0.5, 1); // 0.5 px per metre: 120 px is 240 m -> a 200 m bar of 100 px
  deepEq([bar.metres, bar.px], [200, 100]);
});

// the map canvas of the test page (400 x 320 CSS px), read back after drawMap
function pixel(canvas, x, y) {
  return Array.from(canvas.getContext("2d").getImageData(Math.round(x), Math.round(y), 1, 1).data);
}

function near(actual, expected, tol, msg) {
  expected.forEach((c, k) => close(actual[k], c, tol, `${msg} channel ${k}`));
}

test("drawMap paints vehicles in their link colour where the transform puts them", () => {
  const state = createState(0);
  state.vehicles.set("0-1", { id: "0-1", kind: "uav", link_state: "connected", pos_ned_m: [0, 0, -10], heading_deg: 0 });
  state.vehicles.set("0-101", { id: "0-101", kind: "ugv", link_state: "lost", pos_ned_m: [40, 40, 0], heading_deg: 90 });
  const canvas = document.getElementById("test-map");
  drawMap(state, canvas);
  eq(state.stats.frames, 1);
  ok(state.view && state.view.mode === "auto", "the automatic view is remembered");
  const { X, Y } = projector(state.xf);
  near(pixel(canvas, X(0), Y(0)), [0x28, 0x78, 0xff, 255], 1, "UAV blue");
  near(pixel(canvas, X(40), Y(40)), [0x96, 0x96, 0x96, 255], 1, "lost grey");
  near(pixel(canvas, X(20), Y(-5)), [0x0c, 0x0e, 0x11, 255], 1, "background between them");
});

test("drawMap puts the heat map north up over the area, null cells see-through", () => {
  const state = createState(0);
  state.layer = layerFromResponse({
    layer: "probability", cells_x: 2, cells_y: 2, cell_size_m: 100, min: 0, max: 1,
    values: [[0, null], [null, 1]], // south row: SW = 0; north row: NE = 1
  });
  const canvas = document.getElementById("test-map");
  drawMap(state, canvas);
  const { X, Y } = projector(state.xf);
  const a = 200 / 255;
  const over = (k) => [0, 1, 2].map((c) => LUT[k * 3 + c] * a + [0x0c, 0x0e, 0x11][c] * (1 - a));
  near(pixel(canvas, X(150), Y(150)).slice(0, 3), over(255), 2, "north-east = max");
  near(pixel(canvas, X(50), Y(50)).slice(0, 3), over(0), 2, "south-west = min");
  near(pixel(canvas, X(50), Y(150)), [0x0c, 0x0e, 0x11, 255], 1, "north-west = no data");
});
