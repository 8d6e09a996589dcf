// The state owner: stream messages update state and mark views dirty; selectors derive.
import { mergeOverlay } from "../../../web/js/merge.js";
import { activeMission, overlayOf, selectedMission } from "../../../web/js/selectors.js";
import {
  applyMessage, clearMissionView, createState, markAllDirty, resetCaches, rollRate, selectMission,
  setConnected, VIEW_KEYS,
} from "../../../web/js/state.js";
import { deepEq, eq, ok, test } from "./harness.js";

function fresh() {
  const s = createState(0);
  for (const k of VIEW_KEYS) s.dirty[k] = false;
  return s;
}

const veh = (id, n, e, extra = {}) => ({ id, kind: "ugv", link_state: "connected", pos_ned_m: [n, e, 0], ...extra });
const update = (seq, t, items, extra = {}) => ({
  type: "update", seq, t_s: t, sent_unix_ms: 1000, coalesced: 0, items, ...extra,
});

test("hello: truth availability and the 3D view's port, header and map dirty", () => {
  const s = fresh();
  applyMessage(s, { type: "hello", truth_available: true, viser_port: 8080 }, 0);
  eq(s.truthAvailable, true);
  eq(s.viserPort, 8080);
  ok(s.dirty.header && s.dirty.map && !s.dirty.table);
  eq(s.stats.messages, 0, "hello is not an update");
});

test("update: stats, sim time, the newest vehicle state, table and map dirty", () => {
  const s = fresh();
  applyMessage(s, update(7, 12.5, { "vehicle:0-101": veh("0-101", 1, 2) }, { coalesced: 3 }), 1250);
  deepEq([s.stats.messages, s.stats.lastSeq, s.stats.coalesced, s.stats.lagMs], [1, 7, 3, 250]);
  eq(s.simTime, 12.5);
  eq(s.vehicles.get("0-101").pos_ned_m[1], 2);
  ok(s.dirty.table && s.dirty.map && !s.dirty.mission);
  applyMessage(s, update(8, 12.6, { "vehicle:0-101": veh("0-101", 5, 6) }), 900);
  eq(s.vehicles.get("0-101").pos_ned_m[0], 5, "newer state replaces");
  eq(s.stats.lagMs, 0, "a clock behind the server is no negative lag");
  eq(s.stats.lagMaxMs, 250);
  applyMessage(s, update(9, 12.7, { "vehicle:0-101": null }), 1000);
  eq(s.vehicles.size, 0, "null forgets the vehicle");
});

test("live trails: one sample per second of sim time", () => {
  const s = fresh();
  for (let k = 0; k <= 30; k++) applyMessage(s, update(k, k / 10, { "vehicle:a": veh("a", k, 0) }), 1000);
  deepEq(s.liveTrails.get("a").map((p) => p[0]), [0, 1, 2, 3]);
  const noPos = veh("b", null, null);
  applyMessage(s, update(99, 4, { "vehicle:b": noPos }), 1000);
  ok(!s.liveTrails.has("b"), "no trail without a position");
});

test("metrics: summary replaced, only newer latest points appended", () => {
  const s = fresh();
  const m = (t, v) => ({ summary: { n: t }, latest: { coverage_fraction: [t, v] } });
  applyMessage(s, update(1, 1, { "metrics:m1": m(1, 0.1) }), 0);
  applyMessage(s, update(2, 1, { "metrics:m1": m(1, 0.1) }), 0);
  applyMessage(s, update(3, 2, { "metrics:m1": m(2, 0.2) }), 0);
  deepEq(s.metrics.get("m1").series.coverage_fraction, [[1, 0.1], [2, 0.2]]);
  deepEq(s.metrics.get("m1").summary, { n: 2 });
  ok(s.dirty.plots && s.dirty.mission);
});

test("missions, overlays and events from the stream", () => {
  const s = fresh();
  applyMessage(s, update(1, 0, {
    "mission:m1": { id: "m1", state: "created" }, "overlay:m1": { leader: { pos_ne_m: [1, 1] } },
    events: [{ t_s: 0, kind: "x" }],
  }), 0);
  eq(s.missions.get("m1").state, "created");
  ok(s.streamOverlays.get("m1").leader);
  eq(s.events.length, 1);
  applyMessage(s, update(2, 0, { "mission:m1": null, events: null }), 0);
  eq(s.missions.size, 0);
  deepEq(s.events, []);
});

test("selectedMission: the operator's pick, else the active one, else the newest", () => {
  const s = fresh();
  eq(selectedMission(s), null);
  s.missions.set("m1", { id: "m1", state: "completed" });
  s.missions.set("m2", { id: "m2", state: "paused" });
  s.missions.set("m3", { id: "m3", state: "created" });
  eq(activeMission(s).id, "m2");
  eq(selectedMission(s).id, "m2");
  selectMission(s, "m1");
  eq(selectedMission(s).id, "m1");
  s.missions.delete("m1");
  eq(selectedMission(s).id, "m2", "a pick that went away falls back");
  s.missions.delete("m2");
  eq(selectedMission(s).id, "m3");
});

test("overlay merge: the stream's live parts over REST's static area and threats", () => {
  const rest = { area: { cells_x: 1 }, threats: [{ id: "M1" }], leader: { pos_ne_m: [0, 0] } };
  const live = { leader: { pos_ne_m: [5, 5] }, planned: {} };
  deepEq(mergeOverlay(rest, live), { area: { cells_x: 1 }, threats: [{ id: "M1" }], leader: { pos_ne_m: [5, 5] }, planned: {} });
  deepEq(mergeOverlay(undefined, undefined), { threats: [] });
  deepEq(mergeOverlay(rest, { threats: [] }).threats, [], "the stream may clear threats");
  const s = fresh();
  s.overlays.set("m1", rest);
  deepEq(overlayOf(s, "m1").threats, [{ id: "M1" }]);
});

test("resetCaches forgets everything of the old GCS and marks every view dirty", () => {
  const s = fresh();
  applyMessage(s, update(1, 1, { "vehicle:a": veh("a", 1, 1), "mission:m1": { id: "m1" } }), 0);
  s.tracks.set("a", { kind: "ugv", points: [] });
  s.tracksUntil = 5;
  s.layer = { layer: "probability" };
  s.detections = [1];
  resetCaches(s);
  deepEq([s.vehicles.size, s.missions.size, s.tracks.size, s.liveTrails.size], [0, 0, 0, 0]);
  deepEq([s.tracksUntil, s.layer, s.loadedId, s.view], [null, null, null, null]);
  deepEq(s.detections, []);
  ok(VIEW_KEYS.every((k) => s.dirty[k]));
});

test("clearMissionView keeps the fleet, drops the mission's map data", () => {
  const s = fresh();
  applyMessage(s, update(1, 1, { "vehicle:a": veh("a", 1, 1) }), 0);
  s.tracks.set("a", {});
  clearMissionView(s, "m2");
  eq(s.loadedId, "m2");
  eq(s.tracks.size, 0);
  eq(s.vehicles.size, 1);
});

test("setConnected counts reconnects on close", () => {
  const s = fresh();
  setConnected(s, true);
  setConnected(s, false);
  setConnected(s, true);
  setConnected(s, false);
  eq(s.stats.reconnects, 2);
  eq(s.connected, false);
  ok(s.dirty.header);
});

test("rollRate: messages per second over windows of at least 1 s", () => {
  const st = createState(0).stats;
  st.windowCount = 9;
  eq(rollRate(st, 999), false);
  eq(rollRate(st, 1200), true);
  eq(st.ratePerS, 7.5);
  eq(st.windowStart, 1200);
  eq(st.windowCount, 0);
});

test("markAllDirty sets every view's flag", () => {
  const s = fresh();
  markAllDirty(s);
  deepEq(Object.values(s.dirty), VIEW_KEYS.map(() => true));
});
