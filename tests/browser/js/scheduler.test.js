// The rendering policy: dirty views once per frame, the table at most 4 Hz, list order,
// shared keys.
import { TABLE_MS } from "../../../web/js/config.js";
import { createScheduler } from "../../../web/js/scheduler.js";
import { deepEq, eq, test } from "./harness.js";

function setup() {
  const log = [];
  const state = { dirty: { map: false, table: false, mission: false } };
  const view = (id, key, extra = {}) => ({ id, key, render: () => log.push(id), ...extra });
  const count = (id) => log.filter((x) => x === id).length;
  return { log, count, state, ctx: { state }, view };
}

test("only views whose key was marked render, once per mark", () => {
  const { log, state, ctx, view } = setup();
  const run = createScheduler([view("m", "map"), view("t", "table")]);
  state.dirty.map = true;
  deepEq(run(ctx, 0), ["m"]);
  deepEq(run(ctx, 16), []);
  deepEq(log, ["m"]);
  eq(state.dirty.map, false, "the mark was absorbed");
});

test("a 60 fps stream of changes redraws the map every frame, the table at 4 Hz", () => {
  const { count, state, ctx, view } = setup();
  const run = createScheduler([view("map", "map"), view("table", "table", { minMs: TABLE_MS })]);
  for (let f = 0; f < 60; f++) {
    state.dirty.map = true;
    state.dirty.table = true;
    run(ctx, 1000 + f * (1000 / 60));
  }
  eq(count("map"), 60);
  eq(count("table"), 4);
  deepEq(run(ctx, 2100), ["table"], "the last change was pending, not lost");
});

test("a view that marks another has it drawn later in the same frame, itself next frame", () => {
  const { log, state, ctx, view } = setup();
  const mission = view("mission", "mission", {
    render: () => {
      log.push("mission");
      state.dirty.map = true;
      state.dirty.mission = true;
    },
  });
  const run = createScheduler([mission, view("map", "map")]);
  state.dirty.mission = true;
  deepEq(run(ctx, 0), ["mission", "map"]);
  deepEq(run(ctx, 16), ["mission", "map"]);
});

test("views sharing a key at different rates each see every change", () => {
  const { count, state, ctx, view } = setup();
  const run = createScheduler([view("fast", "table"), view("slow", "table", { minMs: 250 })]);
  state.dirty.table = true;
  run(ctx, 0);
  state.dirty.table = true;
  run(ctx, 100); // slow is rate-limited here; fast draws
  run(ctx, 300); // no new mark: slow still owes the change of t=100
  deepEq([count("fast"), count("slow")], [2, 2]);
  run(ctx, 600);
  deepEq([count("fast"), count("slow")], [2, 2], "nothing new, nothing drawn");
});

test("mount-only views (no key) never render", () => {
  const { log, ctx } = setup();
  createScheduler([{ id: "token", render: () => log.push("token") }])(ctx, 0);
  deepEq(log, []);
});
