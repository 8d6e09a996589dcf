// The search map layer (probability, certainty, hormone) under everything else: the
// pre-rasterised picture scaled onto the area, nearest-neighbour so cells stay cells.
export const heatmap = {
  id: "heatmap",
  visible: ({ state }) => !!(state.layer && state.layer.canvas),
  draw(ctx, { state, X, Y }) {
    const L = state.layer;
    const e1 = L.cells_y * L.cell_size_m;
    const n1 = L.cells_x * L.cell_size_m;
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(L.canvas, X(0), Y(n1), X(e1) - X(0), Y(0) - Y(n1));
  },
};
