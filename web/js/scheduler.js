// The rendering policy: a view redraws only after something it shows changed (its dirty key
// was marked), at most once per animation frame, and no more often than its minMs (the
// vehicle table: 4 Hz). Views run in list order within a frame, so one that changes what is
// shown (the mission panel switching missions) has the later views draw the new one at once.
//
// Marks are absorbed into a change counter per key, and each view remembers the count it last
// drew, so several views can share a key at different rates without one eating another's
// update (a 4 Hz table and a faster panel on the same "table" key both see every change).

export function createScheduler(views) {
  const changes = new Map(); // key -> marks absorbed so far
  const drawn = new Map(); // view -> changes of its key when it last rendered
  const lastRun = new Map(); // view -> frame time it last rendered

  const absorb = (dirty, key) => {
    if (dirty[key]) {
      dirty[key] = false;
      changes.set(key, (changes.get(key) || 0) + 1);
    }
    return changes.get(key) || 0;
  };

  // one frame at time `now`; returns the ids of the views rendered (for tests and debugging)
  return function runFrame(ctx, now) {
    const rendered = [];
    for (const view of views) {
      if (!view.key) continue; // mount-only views
      const count = absorb(ctx.state.dirty, view.key);
      if ((drawn.get(view) || 0) >= count) continue;
      const last = lastRun.has(view) ? lastRun.get(view) : -Infinity;
      if (now - last < (view.minMs || 0)) continue; // still pending, drawn when allowed
      drawn.set(view, count);
      lastRun.set(view, now);
      view.render(ctx);
      rendered.push(view.id);
    }
    return rendered;
  };
}

// requestAnimationFrame loop; beforeFrame(now) runs first (the footer's rate window). The next
// frame is requested before rendering, so one failing view cannot stop the dashboard.
export function startFrameLoop(views, ctx, beforeFrame) {
  const runFrame = createScheduler(views);
  const frame = (now) => {
    requestAnimationFrame(frame);
    beforeFrame(now);
    runFrame(ctx, now);
  };
  requestAnimationFrame(frame);
}
