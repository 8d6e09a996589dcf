// The few DOM helpers every panel uses. Only DOM code imports this; pure modules never do, so
// they run in a test page without the dashboard's markup.

export const $ = (id) => document.getElementById(id);

// an element with text and properties, for option lists and table cells
export function el(tag, text, props = {}) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  return Object.assign(e, props);
}

// size the canvas backing store to its CSS box at the device pixel ratio (sharp on HiDPI);
// assigning width/height clears the canvas, so it is done only when the size changed
export function fitCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  return dpr;
}

// replace a container's children only when their signature changed (keeps a focused <select>
// open and avoids re-layout when nothing is new)
export function replaceIfChanged(container, sig, build) {
  if (container.dataset.sig === sig) return false;
  container.replaceChildren(...build());
  container.dataset.sig = sig;
  return true;
}
