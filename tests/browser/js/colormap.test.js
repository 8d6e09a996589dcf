// The heat map's colours are gcs/views/colormap.py's: same anchors, same 256 colours.
import { buildLut, LUT, lutIndex, VIRIDIS } from "../../../web/js/colormap.js";
import { deepEq, eq, fixture, test } from "./harness.js";

test("anchors equal gcs/views/colormap.py VIRIDIS_ANCHORS", async () => {
  const py = await fixture("colormap");
  deepEq(VIRIDIS, py.anchors);
});

test("LUT entry k equals colorize(k / 255) of gcs/views/colormap.py for all 256 k", async () => {
  const py = await fixture("colormap");
  eq(py.lut.length, 256);
  for (let k = 0; k < 256; k++) deepEq(Array.from(LUT.slice(k * 3, k * 3 + 3)), py.lut[k], `k=${k}`);
});

test("LUT ends are the first and last anchors", () => {
  deepEq(Array.from(LUT.slice(0, 3)), [68, 1, 84]);
  deepEq(Array.from(LUT.slice(255 * 3)), [253, 231, 37]);
});

test("a two-anchor table is a linear ramp", () => {
  const lut = buildLut([[0, 0, 0], [255, 255, 255]]);
  for (const k of [0, 1, 64, 128, 254, 255]) eq(lut[k * 3], k, `k=${k}`);
});

test("lutIndex maps [lo, lo + span] onto 0..255, constant fields to 0, clamps outliers", () => {
  eq(lutIndex(2, 2, 4), 0);
  eq(lutIndex(6, 2, 4), 255);
  eq(lutIndex(4, 2, 4), 128); // 127.5 rounds up
  eq(lutIndex(5, 5, 0), 0);
  eq(lutIndex(-1, 0, 1), 0);
  eq(lutIndex(9, 0, 1), 255);
});
