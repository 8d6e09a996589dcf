// The heat map's colour map: viridis at the same 17 anchors as gcs/views/colormap.py, linear
// between, so the API's PNG, this heat map and the 3D ground texture agree on a value's colour.
// Pure: a 256-entry lookup table, built once.

export const VIRIDIS = [
  [68, 1, 84], [72, 24, 106], [71, 45, 123], [66, 64, 134],
  [59, 82, 139], [51, 99, 141], [44, 114, 142], [38, 130, 142],
  [33, 145, 140], [31, 160, 136], [40, 174, 128], [63, 188, 115],
  [94, 201, 98], [132, 212, 75], [173, 220, 48], [216, 226, 25],
  [253, 231, 37],
];

// RGB triples for k = 0..255 (entry k is the colour of u = k / 255); Uint8ClampedArray rounds
// half to even like numpy's rint, so entries equal colorize(k / 255) exactly
export function buildLut(anchors = VIRIDIS) {
  const lut = new Uint8ClampedArray(256 * 3);
  const last = anchors.length - 1;
  for (let k = 0; k < 256; k++) {
    const x = (k / 255) * last;
    const i = Math.min(Math.floor(x), last - 1);
    const f = x - i;
    for (let c = 0; c < 3; c++) lut[k * 3 + c] = anchors[i][c] * (1 - f) + anchors[i + 1][c] * f;
  }
  return lut;
}

export const LUT = buildLut();

// the table index of value v in [lo, lo + span]; a constant field (span 0) is the low end
export function lutIndex(v, lo, span) {
  if (!(span > 0)) return 0;
  return Math.max(0, Math.min(255, Math.round(((v - lo) / span) * 255)));
}
