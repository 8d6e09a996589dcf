// Pointer control of the map: the wheel zooms about the cursor, a drag pans, a double-click
// returns to the automatic fit. Both work on the transform of the frame on screen (state.xf)
// and leave a manual view in the state; the next frame draws it.
import { setManualView } from "../state.js";
import { panBounds, screenToWorld, visibleBounds, zoomBounds } from "./view.js";

// the world point under a mouse event, in the frame's transform
function eventToWorld(canvas, xf, ev) {
  const rect = canvas.getBoundingClientRect();
  return screenToWorld(xf, (ev.clientX - rect.left) * xf.dpr, (ev.clientY - rect.top) * xf.dpr);
}

export function mountMapPointer(state, canvas) {
  canvas.addEventListener("wheel", (ev) => {
    if (!state.xf) return;
    ev.preventDefault();
    const p = eventToWorld(canvas, state.xf, ev);
    setManualView(state, zoomBounds(visibleBounds(state.xf), p, ev.deltaY));
  }, { passive: false });
  let drag = null;
  canvas.addEventListener("mousedown", (ev) => {
    if (!state.xf) return;
    drag = { x: ev.clientX, y: ev.clientY, b: visibleBounds(state.xf), s: state.xf.s / state.xf.dpr };
  });
  window.addEventListener("mousemove", (ev) => {
    if (drag) setManualView(state, panBounds(drag.b, ev.clientX - drag.x, ev.clientY - drag.y, drag.s));
  });
  window.addEventListener("mouseup", () => (drag = null));
  canvas.addEventListener("dblclick", () => setManualView(state, null));
}
