// The search map layer (GET missions/{id}/map: values[i][j], row i = north cell i, column j =
// east cell j) as an image: rasterised once per answer into an offscreen canvas, so a frame
// only scales one drawImage. rasterizeLayer is pure (ImageData-shaped output) for the tests.
import { LUT, lutIndex } from "../colormap.js";

export const LAYER_ALPHA = 200;

// {width: cells_y, height: cells_x, data: RGBA}, north up (image row 0 = northmost cells);
// null cells are transparent, the others viridis over the layer's [min, max]
export function rasterizeLayer(d, lut = LUT) {
  const cx = d.cells_x;
  const cy = d.cells_y;
  const data = new Uint8ClampedArray(cx * cy * 4);
  const lo = d.min === null ? 0 : d.min;
  const span = d.max === null || d.max <= lo ? 0 : d.max - lo;
  for (let i = 0; i < cx; i++) {
    const row = d.values[i];
    const y = cx - 1 - i;
    for (let j = 0; j < cy; j++) {
      const v = row[j];
      if (v === null) continue; // alpha stays 0
      const o = (y * cy + j) * 4;
      const k = lutIndex(v, lo, span) * 3;
      data[o] = lut[k];
      data[o + 1] = lut[k + 1];
      data[o + 2] = lut[k + 2];
      data[o + 3] = LAYER_ALPHA;
    }
  }
  return { width: cy, height: cx, data };
}

// the state's layer: the answer's metadata plus its picture (the values are not kept)
export function layerFromResponse(d) {
  const img = rasterizeLayer(d);
  const canvas = document.createElement("canvas");
  canvas.width = img.width;
  canvas.height = img.height;
  canvas.getContext("2d").putImageData(new ImageData(img.data, img.width, img.height), 0, 0);
  return { ...d, values: null, canvas };
}
