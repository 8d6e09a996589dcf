// The rendering policy: a view redraws only when its dirty flag is set, at most once per
// animation frame, and no more often than its minMs (the vehicle table: 4 Hz). Views run in
// list order within a frame, so one that changes what is shown (the mission panel switching
// missions) has the later views of the same frame draw the new one.

export function isDue(view, dirty, lastRun, now) {
  if (!view.key || !dirty[view.key]) return false;
  const last = lastRun.has(view) ? lastRun.get(view) : -Infinity;
  return now - last >= (view.minMs || 0);
}

// one frame: clear each due view's flag, then render it (a flag set while rendering is kept
// for the next frame)
export function runFrame(views, ctx, lastRun, now) {
  const rendered = [];
  for (const view of views) {
    if (!isDue(view, ctx.state.dirty, lastRun, now)) continue;
    ctx.state.dirty[view.key] = false;
    lastRun.set(view, now);
    view.render(ctx);
    rendered.push(view.id);
  }
  return rendered;
}

// requestAnimationFrame loop; beforeFrame(now) runs first (the footer's rate window). The next
// frame is requested before rendering, so one failing view cannot stop the dashboard.
export function startFrameLoop(views, ctx, beforeFrame) {
  const lastRun = new Map();
  const frame = (now) => {
    requestAnimationFrame(frame);
    beforeFrame(now);
    runFrame(views, ctx, lastRun, now);
  };
  requestAnimationFrame(frame);
}
