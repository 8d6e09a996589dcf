// One map frame: fit the canvas, work out the view, then run every layer painter in order.
// Called at most once per animation frame by the scheduler, and only when something changed.
import { fitCanvas } from "../dom.js";
import { overlayOf, selectedMission } from "../selectors.js";
import { noteMapFrame } from "../state.js";
import { LAYERS } from "./layers/index.js";
import { autoView, fitTransform, projector, viewPoints } from "./view.js";

const BACKGROUND = "#0c0e11";

// Everything a painter needs, pure: the shown mission and its overlay, the transform, and the
// automatic view to remember (a manual view, from zoom or pan, fills the canvas edge to edge).
export function buildScene(state, W, H, dpr) {
  const mission = selectedMission(state);
  const overlay = mission ? overlayOf(state, mission.id) : {};
  let bounds = state.manualView;
  let view = state.view;
  if (!bounds) {
    const mode = state.ui.viewMode;
    const pts = viewPoints(state.vehicles.values(), overlay, mode);
    ({ bounds, view } = autoView(mode, overlay.area || state.layer, pts, state.view));
  }
  const margin = (state.manualView ? 0 : 24) * dpr;
  const xf = fitTransform(bounds, W, H, margin, dpr);
  return { state, ui: state.ui, mission, overlay, xf, view, W, H, dpr, s: xf.s, ...projector(xf) };
}

export function drawLayers(ctx, scene, layers = LAYERS) {
  for (const layer of layers) {
    if (layer.visible && !layer.visible(scene)) continue;
    ctx.save();
    try {
      layer.draw(ctx, scene);
    } finally {
      ctx.restore();
    }
  }
}

export function drawMap(state, canvas, layers = LAYERS) {
  const dpr = fitCanvas(canvas);
  const ctx = canvas.getContext("2d");
  const scene = buildScene(state, canvas.width, canvas.height, dpr);
  ctx.fillStyle = BACKGROUND;
  ctx.fillRect(0, 0, scene.W, scene.H);
  drawLayers(ctx, scene, layers);
  noteMapFrame(state, scene.view, scene.xf);
}
