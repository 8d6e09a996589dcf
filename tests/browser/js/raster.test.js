// The search map layer as an RGBA image: orientation, transparency, colours.
import { LUT } from "../../../web/js/colormap.js";
import { LAYER_ALPHA, rasterizeLayer } from "../../../web/js/map/raster.js";
import { deepEq, eq, test } from "./harness.js";

const px = (img, x, y) => Array.from(img.data.slice((y * img.width + x) * 4, (y * img.width + x) * 4 + 4));
const lut = (k) => [...LUT.slice(k * 3, k * 3 + 3)];

// 2 north cells (rows) by 3 east cells (columns); row 0 is the southern row
const LAYER = { cells_x: 2, cells_y: 3, min: 0, max: 1, values: [[0, 0.5, null], [1, 0.25, 0]] };

test("image size is east cells by north cells", () => {
  const img = rasterizeLayer(LAYER);
  deepEq([img.width, img.height, img.data.length], [3, 2, 24]);
});

test("north up: the last row of values is the top image row", () => {
  const img = rasterizeLayer(LAYER);
  deepEq(px(img, 0, 0), [...lut(255), LAYER_ALPHA], "north-west cell = 1 (max)");
  deepEq(px(img, 0, 1), [...lut(0), LAYER_ALPHA], "south-west cell = 0 (min)");
  deepEq(px(img, 1, 1), [...lut(128), LAYER_ALPHA], "0.5 -> index 128");
  deepEq(px(img, 1, 0), [...lut(64), LAYER_ALPHA], "0.25 -> index 64");
});

test("null cells are transparent", () => {
  eq(px(rasterizeLayer(LAYER), 2, 1)[3], 0);
});

test("a constant field, or no range at all, is the low end of the map", () => {
  const flat = rasterizeLayer({ cells_x: 1, cells_y: 2, min: 3, max: 3, values: [[3, 3]] });
  deepEq(px(flat, 1, 0), [...lut(0), LAYER_ALPHA]);
  const none = rasterizeLayer({ cells_x: 1, cells_y: 1, min: null, max: null, values: [[7]] });
  deepEq(px(none, 0, 0), [...lut(0), LAYER_ALPHA]);
});

test("the rasterised data makes a real ImageData", () => {
  const img = rasterizeLayer(LAYER);
  const real = new ImageData(img.data, img.width, img.height);
  deepEq([real.width, real.height], [3, 2]);
});
