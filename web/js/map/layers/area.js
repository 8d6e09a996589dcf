// The search area's outline (the grid's extent from the mission overlay).
export const area = {
  id: "area",
  visible: ({ overlay }) => !!overlay.area,
  draw(ctx, { overlay, X, Y, s, dpr }) {
    const a = overlay.area;
    const n1 = a.cells_x * a.cell_size_m;
    const e1 = a.cells_y * a.cell_size_m;
    ctx.strokeStyle = "#3a4250";
    ctx.lineWidth = 1 * dpr;
    ctx.strokeRect(X(0), Y(n1), e1 * s, n1 * s);
  },
};
