// Text shown to the operator, as pure functions of the data (numbers, vehicles, missions,
// stream statistics), so the panels only place strings and the wording is unit-tested.

const DASH = "–";

// a number in at most ~4 significant characters; exponent form for the very small or large
export function fmt(v) {
  if (v === null || v === undefined || Number.isNaN(v)) return DASH;
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (typeof v !== "number") return String(v);
  const a = Math.abs(v);
  if (a !== 0 && (a < 0.01 || a >= 1e5)) return v.toExponential(2);
  if (Number.isInteger(v)) return String(v);
  return v.toFixed(a < 10 ? 2 : 1);
}

// a small object on one line (mission summaries hold a few nested dicts), cut at 60 chars
export function shortJson(v) {
  const s = Object.entries(v).map(([k, x]) => `${k}:${fmt(x)}`).join(" ");
  return s.length > 60 ? `${s.slice(0, 57)}…` : s;
}

// the ten cells of a vehicle table row, in the order of index.html's header
export function vehicleCells(v) {
  const alt = v.pos_ned_m && v.pos_ned_m[2] !== null ? -v.pos_ned_m[2] : null;
  return [
    v.id, v.kind, v.mode, v.armed ? "yes" : "no",
    v.battery_remaining_pct === null ? DASH : `${v.battery_remaining_pct}%`,
    v.link_state + (v.duplicate ? " (dup!)" : ""), `${fmt(v.last_seen_age_s)} s ago`,
    fmt(alt), fmt(v.speed_m_s), v.heading_deg === null ? DASH : `${Math.round(v.heading_deg)}°`,
  ];
}

export function fleetCountText(vehicles) {
  const connected = vehicles.filter((v) => v.link_state === "connected").length;
  return `${connected} connected / ${vehicles.length} known`;
}

export function eventText(e) {
  return `${fmt(e.t_s)} s  ${e.kind}  ${e.vehicle || ""}  ${e.detail || ""}`;
}

export function streamStatsText(s) {
  return `stream: ${s.ratePerS.toFixed(1)} msg/s, lag ${s.lagMs.toFixed(0)} ms` +
    ` (max ${s.lagMaxMs.toFixed(0)}), coalesced ${s.coalesced}, reconnects ${s.reconnects}`;
}

export function clockText(simTime) {
  return simTime === null ? `t = ${DASH}` : `t = ${simTime.toFixed(1)} s`;
}

export function connText(up) {
  return up ? "live" : "reconnecting…";
}

export function layerRangeText(d) {
  return `${d.layer}: ${fmt(d.min)} … ${fmt(d.max)} (${d.cells_x}×${d.cells_y} cells of ${d.cell_size_m} m)`;
}

export function healthText(h) {
  return `scenario ${h.scenario} · ×${h.time_scale}`;
}

export function scenarioOptionText(s) {
  return `${s.name} (${s.mission})`;
}

export function missionOptionText(m) {
  return `${m.id} · ${m.scenario} (${m.kind}) · ${m.state}`;
}

// the mission card's key/value rows: start time, reason, then the metrics summary
export function summaryRows(mission, metrics) {
  const rows = [];
  if (mission) {
    rows.push(["started", mission.started_s === null ? DASH : `${fmt(mission.started_s)} s`]);
    if (mission.reason) rows.push(["reason", mission.reason]);
  }
  for (const [k, v] of Object.entries((metrics && metrics.summary) || {})) {
    rows.push([k, typeof v === "object" && v !== null ? shortJson(v) : fmt(v)]);
  }
  return rows;
}

export function scaleLabel(metres) {
  return metres >= 1000 ? `${metres / 1000} km` : `${metres} m`;
}
