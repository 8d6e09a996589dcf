// Operator-facing text: known answers for numbers, rows and status lines.
import {
  clockText, connText, eventText, fleetCountText, fmt, layerRangeText, missionOptionText,
  scaleLabel, shortJson, streamStatsText, summaryRows, vehicleCells,
} from "../../../web/js/format.js";
import { deepEq, eq, test } from "./harness.js";

test("fmt: dash for missing, integers as is, 2 or 1 decimals, exponent at the extremes", () => {
  for (const v of [null, undefined, NaN]) eq(fmt(v), "–");
  eq(fmt(true), "yes");
  eq(fmt(false), "no");
  eq(fmt("abc"), "abc");
  eq(fmt(0), "0");
  eq(fmt(42), "42");
  eq(fmt(3.14159), "3.14");
  eq(fmt(-9.999), "-10.00");
  eq(fmt(12.345), "12.3");
  eq(fmt(0.005), "5.00e-3");
  eq(fmt(123456), "1.23e+5");
});

test("shortJson: one line, cut at 60 characters with an ellipsis", () => {
  eq(shortJson({ a: 1, b: 0.5 }), "a:1 b:0.50");
  const long = shortJson(Object.fromEntries([...Array(20).keys()].map((k) => [`key${k}`, k])));
  eq(long.length, 58);
  eq(long.slice(-1), "…");
});

test("vehicleCells: the table's ten columns", () => {
  const v = {
    id: "0-1", kind: "uav", mode: "OFFBOARD", armed: true, battery_remaining_pct: 87,
    link_state: "connected", duplicate: false, last_seen_age_s: 0.12, pos_ned_m: [1, 2, -30.5],
    speed_m_s: 4.25, heading_deg: 89.6,
  };
  deepEq(vehicleCells(v), ["0-1", "uav", "OFFBOARD", "yes", "87%", "connected", "0.12 s ago", "30.5", "4.25", "90°"]);
  const lost = { ...v, armed: false, battery_remaining_pct: null, link_state: "lost", duplicate: true,
    pos_ned_m: [null, null, null], heading_deg: null };
  deepEq(vehicleCells(lost).slice(3), ["no", "–", "lost (dup!)", "0.12 s ago", "–", "4.25", "–"]);
});

test("fleetCountText counts connected vehicles", () => {
  eq(fleetCountText([{ link_state: "connected" }, { link_state: "lost" }]), "1 connected / 2 known");
});

test("status lines: stream stats, clock, connection, events, layer range", () => {
  const s = { ratePerS: 9.96, lagMs: 12.4, lagMaxMs: 80.6, coalesced: 3, reconnects: 1 };
  eq(streamStatsText(s), "stream: 10.0 msg/s, lag 12 ms (max 81), coalesced 3, reconnects 1");
  eq(clockText(null), "t = –");
  eq(clockText(12.345), "t = 12.3 s");
  eq(connText(true), "live");
  eq(connText(false), "reconnecting…");
  eq(eventText({ t_s: 1.5, kind: "link_lost", vehicle: "0-2" }), "1.50 s  link_lost  0-2  ");
  const d = { layer: "probability", min: 0, max: 0.25, cells_x: 100, cells_y: 80, cell_size_m: 50 };
  eq(layerRangeText(d), "probability: 0 … 0.25 (100×80 cells of 50 m)");
  eq(missionOptionText({ id: "m1", scenario: "search", kind: "search", state: "running" }),
    "m1 · search (search) · running");
});

test("summaryRows: start, reason, then the metrics summary", () => {
  const m = { started_s: 12.5, reason: "operator abort" };
  const metrics = { summary: { coverage: 0.5, found: 3, pair: { a: 1 } } };
  deepEq(summaryRows(m, metrics), [
    ["started", "12.5 s"], ["reason", "operator abort"], ["coverage", "0.50"], ["found", "3"],
    ["pair", "a:1"],
  ]);
  deepEq(summaryRows({ started_s: null }, null), [["started", "–"]]);
  deepEq(summaryRows(null, null), []);
});

test("scaleLabel switches to km at 1000 m", () => {
  eq(scaleLabel(500), "500 m");
  eq(scaleLabel(2000), "2 km");
});
