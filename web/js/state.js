// The one owner of dashboard state. Stream messages, REST answers and the operator's input
// change it only through these functions, which mark the view keys that became stale
// (`dirty`); the scheduler then redraws the views of those keys. No DOM here:
// window.swarmgcs.state is this object (the browser tests read it) and the unit tests drive
// it with plain messages.
import { LIVE_TRAIL_POINTS, LIVE_TRAIL_STEP_S } from "./config.js";
import { appendLatest, appendTrail, mergeTracks } from "./merge.js";
import { updateItems } from "./stream.js";

// the dirty keys views subscribe to (a view's `key`); markAllDirty marks every one
export const VIEW_KEYS = ["header", "footer", "mission", "map", "plots", "table", "safety"];

export function createState(now) {
  return {
    token: null, connected: false, health: null, truthAvailable: false, viserPort: null,
    vehicles: new Map(), missions: new Map(), scenarios: [],
    selectedId: null, userSelected: false, loadedId: null,
    metrics: new Map(), overlays: new Map(), streamOverlays: new Map(),
    layer: null, tracks: new Map(), tracksUntil: null, liveTrails: new Map(),
    detections: [], truth: [], events: [], simTime: null, safetyAlerts: [],
    view: null, manualView: null, xf: null,
    // toolbar choices (what to draw, which layer to fetch), mirrored from the controls
    ui: { layer: "probability", viewMode: "auto", tracks: true, planned: true, detections: true, truth: false },
    stats: {
      messages: 0, lastSeq: 0, lagMs: 0, lagMaxMs: 0, coalesced: 0, ratePerS: 0,
      windowStart: now, windowCount: 0, frames: 0, tableUpdates: 0, reconnects: 0, handleMsMax: 0,
    },
    dirty: Object.fromEntries(VIEW_KEYS.map((k) => [k, true])),
  };
}

export function markDirty(state, ...keys) {
  for (const k of keys) state.dirty[k] = true;
}

export function markAllDirty(state) {
  markDirty(state, ...Object.keys(state.dirty));
}

// what is shown for one mission; cleared when another mission is shown
export function clearMissionView(state, id) {
  state.loadedId = id;
  state.tracks.clear();
  state.tracksUntil = null;
  state.layer = null;
  state.detections = [];
  state.view = null;
  markAllDirty(state);
}

// every cache, on (re)connect: a restarted GCS has new mission ids
export function resetCaches(state) {
  for (const m of [state.vehicles, state.missions, state.metrics, state.overlays,
    state.streamOverlays, state.liveTrails]) m.clear();
  state.truth = [];
  clearMissionView(state, null);
}

export function setConnected(state, up) {
  state.connected = up;
  if (!up) state.stats.reconnects += 1;
  markDirty(state, "header");
}

export function setHealth(state, h) {
  state.health = h;
  state.truthAvailable = !!h.truth_available;
  state.viserPort = h.viser_port || null;
  markDirty(state, "header", "map");
}

export function applyMessage(state, msg, nowUnixMs) {
  if (msg.type === "hello") {
    state.truthAvailable = !!msg.truth_available;
    state.viserPort = msg.viser_port || null;
    markDirty(state, "header", "map");
    return;
  }
  if (msg.type !== "update") return;
  const s = state.stats;
  s.messages += 1;
  s.lastSeq = msg.seq;
  s.coalesced = msg.coalesced || 0;
  s.lagMs = Math.max(0, nowUnixMs - msg.sent_unix_ms);
  s.lagMaxMs = Math.max(s.lagMaxMs, s.lagMs);
  s.windowCount += 1;
  state.simTime = msg.t_s;
  for (const [kind, id, value] of updateItems(msg)) {
    if (kind === "vehicle") applyVehicle(state, id, value, msg.t_s);
    else if (kind === "mission") setMission(state, id, value);
    else if (kind === "metrics") applyLatestMetrics(state, id, value);
    else if (kind === "overlay") state.streamOverlays.set(id, value);
    else if (kind === "events") state.events = value || [];
    else if (kind === "safety") setSafetyAlerts(state, value);
  }
  markDirty(state, "map");
}

// the pairs of vehicles inside a separation threshold now (the live monitor's alerts)
export function setSafetyAlerts(state, value) {
  state.safetyAlerts = (value && value.alerts) || [];
  markDirty(state, "safety", "map");
}

// a vehicle's newest state (null: forgotten); its position also feeds the live trail
export function applyVehicle(state, id, v, t) {
  if (v === null) {
    state.vehicles.delete(id);
  } else {
    state.vehicles.set(id, v);
    if (v.pos_ned_m && v.pos_ned_m[0] !== null) {
      let trail = state.liveTrails.get(id);
      if (!trail) state.liveTrails.set(id, (trail = []));
      appendTrail(trail, t, v.pos_ned_m, LIVE_TRAIL_POINTS, LIVE_TRAIL_STEP_S);
    }
  }
  markDirty(state, "table");
}

// the map follows the mission too (its overlay, layers and which tracks are drawn)
export function setMission(state, id, m) {
  if (m === null) state.missions.delete(id);
  else state.missions.set(id, m);
  markDirty(state, "mission", "map");
}

export function setScenarios(state, scenarios) {
  state.scenarios = scenarios.filter((s) => !s.error);
  markDirty(state, "mission");
}

export function setToken(state, token) {
  state.token = token;
}

export function selectMission(state, id) {
  state.selectedId = id;
  state.userSelected = true;
  markDirty(state, "mission");
}

function metricsEntry(state, id) {
  let cur = state.metrics.get(id);
  if (!cur) state.metrics.set(id, (cur = { summary: {}, series: {} }));
  return cur;
}

// the stream's {summary, latest}: summary replaced, latest points appended to the series
export function applyLatestMetrics(state, id, m) {
  const cur = metricsEntry(state, id);
  cur.summary = m.summary || {};
  appendLatest(cur.series, m.latest);
  markDirty(state, "plots", "mission");
}

// the REST {summary, series}: the whole history, replacing what the stream accumulated
export function setMetrics(state, id, d) {
  state.metrics.set(id, { summary: d.summary, series: d.series });
  markDirty(state, "plots");
}

export function setOverlay(state, id, overlay) {
  state.overlays.set(id, overlay);
  markDirty(state, "map");
}

export function addTracks(state, page) {
  state.tracksUntil = mergeTracks(state.tracks, page, state.tracksUntil);
  markDirty(state, "map");
}

export function setMapData(state, key, value) {
  state[key] = value; // "detections", "truth" or "layer"
  markDirty(state, "map");
}

export function setUi(state, key, value) {
  state.ui[key] = value;
  markDirty(state, "map");
}

// the map's user view: null returns to the automatic fit
export function setManualView(state, bounds) {
  state.manualView = bounds;
  markDirty(state, "map");
}

// another view mode forgets both the manual and the remembered automatic view
export function setViewMode(state, mode) {
  state.ui.viewMode = mode;
  state.view = null;
  setManualView(state, null);
}

// what a drawn map frame leaves behind: the automatic view (hysteresis) and the transform
// (the pointer handlers invert the one on screen)
export function noteMapFrame(state, view, xf) {
  state.view = view;
  state.xf = xf;
  state.stats.frames += 1;
}

export function noteTableRender(state) {
  state.stats.tableUpdates += 1;
}

// the slowest a stream message took to handle and ack
export function noteHandled(state, ms) {
  state.stats.handleMsMax = Math.max(state.stats.handleMsMax, ms);
}

// message rate over ~1 s windows; true when a window closed (the footer then refreshes)
export function rollRate(stats, now) {
  if (now - stats.windowStart < 1000) return false;
  stats.ratePerS = (stats.windowCount * 1000) / (now - stats.windowStart);
  stats.windowStart = now;
  stats.windowCount = 0;
  return true;
}
