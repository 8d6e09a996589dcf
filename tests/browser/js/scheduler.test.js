// The rendering policy: dirty views once per frame, the table at most 4 Hz, list order.
import { TABLE_MS } from "../../../web/js/config.js";
import { isDue, runFrame } from "../../../web/js/scheduler.js";
import { deepEq, eq, ok, test } from "./harness.js";

function setup() {
  const log = [];
  const state = { dirty: { map: false, table: false, mission: false } };
  const view = (id, key, extra = {}) => ({ id, key, render: () => log.push(id), ...extra });
  return { log, state, ctx: { state }, view };
}

test("only dirty views render, and their flag is cleared", () => {
  const { log, state, ctx, view } = setup();
  const views = [view("m", "map"), view("t", "table")];
  const last = new Map();
  state.dirty.map = true;
  deepEq(runFrame(views, ctx, last, 0), ["m"]);
  deepEq(runFrame(views, ctx, last, 16), []);
  deepEq(log, ["m"]);
  eq(state.dirty.map, false);
});

test("a 60 fps stream of changes redraws the map every frame, the table at 4 Hz", () => {
  const { log, state, ctx, view } = setup();
  const views = [view("map", "map"), view("table", "table", { minMs: TABLE_MS })];
  const last = new Map();
  for (let f = 0; f < 60; f++) {
    state.dirty.map = true;
    state.dirty.table = true;
    runFrame(views, ctx, last, 1000 + f * (1000 / 60));
  }
  eq(log.filter((x) => x === "map").length, 60);
  eq(log.filter((x) => x === "table").length, 4);
  ok(state.dirty.table, "the last change is still pending, not lost");
});

test("a view that marks another dirty has it drawn later in the same frame", () => {
  const { log, state, ctx, view } = setup();
  const mission = view("mission", "mission", {
    render: () => {
      log.push("mission");
      state.dirty.map = true;
      state.dirty.mission = true; // set again while rendering: kept for the next frame
    },
  });
  const views = [mission, view("map", "map")];
  state.dirty.mission = true;
  deepEq(runFrame(views, ctx, new Map(), 0), ["mission", "map"]);
  eq(state.dirty.mission, true);
});

test("mount-only views (no key) never render", () => {
  eq(isDue({ id: "token" }, { undefined: true }, new Map(), 0), false);
});
