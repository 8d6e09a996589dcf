// The live safety alerts: the state they land in, the pairs the map can draw, the banner.
import { alertSegments } from "../../../web/js/map/layers/safety.js";
import { bannerText } from "../../../web/js/panels/safety.js";
import { applyMessage, createState } from "../../../web/js/state.js";
import { deepEq, eq, ok, test } from "./harness.js";

const ALERT = {
  kind: "ugv_radius", vehicles: ["0-101", "0-102"], distance_m: 3.2, since_s: 12.0,
  text: "UGV pair inside the safety radius: 0-101 and 0-102, 3.2 m",
};

test("a safety update replaces the alerts and marks the banner and the map", () => {
  const state = createState(0);
  state.dirty.safety = false;
  state.dirty.map = false;
  applyMessage(state, { type: "update", seq: 1, sent_unix_ms: 0, t_s: 1, items: { safety: { alerts: [ALERT] } } }, 0);
  deepEq(state.safetyAlerts, [ALERT]);
  ok(state.dirty.safety && state.dirty.map);
  applyMessage(state, { type: "update", seq: 2, sent_unix_ms: 0, t_s: 2, items: { safety: { alerts: [] } } }, 0);
  eq(state.safetyAlerts.length, 0);
});

test("alertSegments pairs the two vehicles' positions and skips a vehicle without one", () => {
  const vehicles = new Map([
    ["0-101", { pos_ned_m: [10, 20, 0] }],
    ["0-102", { pos_ned_m: [12, 22, 0] }],
    ["0-103", { pos_ned_m: [null, null, null] }],
  ]);
  const segs = alertSegments([ALERT, { ...ALERT, vehicles: ["0-101", "0-103"] }], vehicles);
  eq(segs.length, 1);
  deepEq(segs[0].slice(0, 2), [[10, 20, 0], [12, 22, 0]]);
});

test("the banner counts the pairs and is empty when safe", () => {
  eq(bannerText([]), "");
  eq(bannerText([ALERT]), "1 pair too close");
  eq(bannerText([ALERT, ALERT]), "2 pairs too close");
});
