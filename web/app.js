// swarmgcs dashboard: plain JavaScript, no build step, no external resources.
//
// Data: the WebSocket /api/v1/stream pushes the newest state per key (vehicles, missions,
// metrics' latest points, the active mission's overlay); the REST API gives what is bigger or
// slower (map layers, tracks since t, detections, full metric series) and takes the operator's
// actions. Incoming messages only update state; drawing happens at most once per animation
// frame, the vehicle table at most 4 times a second, so a 10 Hz stream of a large fleet never
// queues work. The stream reconnects with backoff and every cache is rebuilt on reconnect (a
// restarted GCS has new mission ids).
//
// The API token (needed for POSTs): from the page (server-injected, loopback demo), from the
// URL fragment #token=... (then removed from the address bar), from sessionStorage, or typed
// into the token form when a POST is refused. It is kept for this tab only.
"use strict";

(() => {
  const API = "api/v1";
  const TOKEN_KEY = "swarmgcs-token";
  const VIRIDIS = [
    [68, 1, 84], [72, 24, 106], [71, 45, 123], [66, 64, 134],
    [59, 82, 139], [51, 99, 141], [44, 114, 142], [38, 130, 142],
    [33, 145, 140], [31, 160, 136], [40, 174, 128], [63, 188, 115],
    [94, 201, 98], [132, 212, 75], [173, 220, 48], [216, 226, 25],
    [253, 231, 37],
  ]; // same anchors as gcs/views/colormap.py
  const COLORS = {
    uav: "#2878ff", ugv: "#ff8c00", other: "#b0b0b0", lost: "#969696", leader: "#e600b4",
    centre: "#ffffff", det: "#ff3b3b", truth: "#3ddc84",
    threat: { mountain: "140,100,60", no_fly: "220,40,40", bad_weather: "90,110,160" },
  };
  const PLOTS = [
    {
      canvas: "plot1",
      a: { names: ["coverage_fraction"], label: "coverage", color: "#3ddc84", min: 0, max: 1 },
      b: {
        names: ["targets_found", "detections"], label: "targets found", color: "#ffc857", min: 0,
      },
    },
    {
      canvas: "plot2",
      a: {
        names: ["neighbor_error_mean_m", "mean_neighbor_distance_error_m"],
        label: "distance error m", color: "#ff8c00", min: 0,
      },
      b: { names: ["velocity_mismatch_m_s"], label: "velocity mismatch m/s", color: "#7fb2ff", min: 0 },
    },
  ];
  const POLL_MS = 2000;
  const TABLE_MS = 250;
  const LIVE_TRAIL_POINTS = 400;
  const FLOW_WINDOW = 2;

  const $ = (id) => document.getElementById(id);

  const state = {
    token: null,
    connected: false,
    vehicles: new Map(),
    missions: new Map(),
    scenarios: [],
    selectedId: null,
    userSelected: false,
    loadedId: null,
    metrics: new Map(),
    overlays: new Map(),
    streamOverlays: new Map(),
    layer: null,
    tracks: new Map(),
    tracksUntil: null,
    liveTrails: new Map(),
    detections: [],
    truth: [],
    truthAvailable: false,
    viserPort: null,
    events: [],
    simTime: null,
    view: null,
    busy: new Set(),
    stats: {
      messages: 0, lastSeq: 0, lagMs: 0, lagMaxMs: 0, coalesced: 0, ratePerS: 0,
      windowStart: performance.now(), windowCount: 0, frames: 0, tableUpdates: 0,
      reconnects: 0, handleMsMax: 0,
    },
    dirty: { map: true, table: true, plots: true, mission: true },
  };
  window.swarmgcs = { state };

  // -- token ---------------------------------------------------------------------------------
  function initToken() {
    const meta = document.querySelector('meta[name="swarmgcs-token"]');
    if (meta && meta.content) {
      state.token = meta.content;
      return;
    }
    const m = location.hash.match(/(?:^#|&)token=([^&]+)/);
    if (m) {
      state.token = decodeURIComponent(m[1]);
      sessionStorage.setItem(TOKEN_KEY, state.token);
      history.replaceState(null, "", location.pathname + location.search);
      return;
    }
    state.token = sessionStorage.getItem(TOKEN_KEY);
  }

  function showTokenForm() {
    $("token-form").hidden = false;
    $("token-input").focus();
  }

  $("token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    const t = $("token-input").value.trim();
    if (t) {
      state.token = t;
      sessionStorage.setItem(TOKEN_KEY, t);
      $("token-input").value = "";
      $("token-form").hidden = true;
      say("token saved for this tab");
    }
  });
  $("token-button").addEventListener("click", () => {
    $("token-form").hidden = !$("token-form").hidden;
  });

  // -- REST ----------------------------------------------------------------------------------
  class ApiError extends Error {
    constructor(status, message) {
      super(message);
      this.status = status;
    }
  }

  function describeError(status, data) {
    const d = data && data.detail;
    if (Array.isArray(d)) {
      return d.map((e) => `${(e.loc || []).filter((p) => p !== "body").join(".")}: ${e.msg}`).join("; ");
    }
    return d ? String(d) : `HTTP ${status}`;
  }

  async function api(method, path, body) {
    const headers = { Accept: "application/json" };
    if (body !== undefined) headers["Content-Type"] = "application/json";
    if (method !== "GET" && state.token) headers.Authorization = `Bearer ${state.token}`;
    const r = await fetch(`${API}/${path}`, {
      method, headers, cache: "no-store",
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    let data = null;
    try {
      data = await r.json();
    } catch (_) {
      data = null;
    }
    if (r.status === 401) {
      showTokenForm();
      throw new ApiError(401, "the API token is missing or wrong: paste it in the token form");
    }
    if (!r.ok) throw new ApiError(r.status, describeError(r.status, data));
    return data;
  }

  // run an async job once at a time per key (a slow answer never piles up requests)
  async function once(key, job) {
    if (state.busy.has(key)) return;
    state.busy.add(key);
    try {
      await job();
    } catch (err) {
      if (!(err instanceof ApiError && err.status === 404)) console.warn(key, err);
    } finally {
      state.busy.delete(key);
    }
  }

  function say(text, isError = false) {
    const el = $("message");
    el.textContent = text;
    el.classList.toggle("error", isError);
  }

  // -- stream --------------------------------------------------------------------------------
  let backoffMs = 500;
  let socket = null;

  function connect() {
    const proto = location.protocol === "https:" ? "wss:" : "ws:";
    socket = new WebSocket(`${proto}//${location.host}/${API}/stream`);
    socket.onopen = () => {
      backoffMs = 500;
      resetCaches();
      setConnected(true);
      refreshAll();
    };
    socket.onmessage = (ev) => {
      const t0 = performance.now();
      let msg;
      try {
        msg = JSON.parse(ev.data);
      } catch (_) {
        return;
      }
      handleMessage(msg);
      // credit-based flow control: the server sends the next update only after this ack, so
      // a slow tab gets the newest state instead of a queue (FLOW_WINDOW updates in flight)
      if (msg.type === "hello") socket.send(JSON.stringify({ type: "flow", window: FLOW_WINDOW }));
      else if (msg.type === "update") socket.send(JSON.stringify({ type: "ack", seq: msg.seq }));
      state.stats.handleMsMax = Math.max(state.stats.handleMsMax, performance.now() - t0);
    };
    socket.onclose = () => {
      setConnected(false);
      state.stats.reconnects += 1;
      setTimeout(connect, backoffMs);
      backoffMs = Math.min(backoffMs * 2, 5000);
    };
    socket.onerror = () => socket.close();
  }

  function setConnected(up) {
    state.connected = up;
    const el = $("conn");
    el.textContent = up ? "live" : "reconnecting…";
    el.classList.toggle("up", up);
    el.classList.toggle("down", !up);
  }

  function resetCaches() {
    state.vehicles.clear();
    state.missions.clear();
    state.metrics.clear();
    state.overlays.clear();
    state.streamOverlays.clear();
    state.tracks.clear();
    state.liveTrails.clear();
    state.tracksUntil = null;
    state.loadedId = null;
    state.layer = null;
    state.detections = [];
    state.truth = [];
    state.view = null;
    markAllDirty();
  }

  function markAllDirty() {
    for (const k of Object.keys(state.dirty)) state.dirty[k] = true;
  }

  function handleMessage(msg) {
    if (msg.type === "hello") {
      state.truthAvailable = !!msg.truth_available;
      setViserPort(msg.viser_port);
      $("show-truth").disabled = !state.truthAvailable;
      return;
    }
    if (msg.type !== "update") return;
    const s = state.stats;
    s.messages += 1;
    s.lastSeq = msg.seq;
    s.coalesced = msg.coalesced || 0;
    s.lagMs = Math.max(0, Date.now() - msg.sent_unix_ms);
    s.lagMaxMs = Math.max(s.lagMaxMs, s.lagMs);
    s.windowCount += 1;
    state.simTime = msg.t_s;
    for (const [key, value] of Object.entries(msg.items || {})) {
      const i = key.indexOf(":");
      const kind = i < 0 ? key : key.slice(0, i);
      const id = i < 0 ? "" : key.slice(i + 1);
      if (kind === "vehicle") onVehicle(id, value, msg.t_s);
      else if (kind === "mission") onMission(id, value);
      else if (kind === "metrics") onMetrics(id, value);
      else if (kind === "overlay") {
        state.streamOverlays.set(id, value);
        state.dirty.map = true;
      } else if (kind === "events") state.events = value || [];
    }
    state.dirty.map = true;
  }

  function onVehicle(id, v, t) {
    if (v === null) {
      state.vehicles.delete(id);
    } else {
      state.vehicles.set(id, v);
      if (v.pos_ned_m && v.pos_ned_m[0] !== null) {
        let trail = state.liveTrails.get(id);
        if (!trail) state.liveTrails.set(id, (trail = []));
        const last = trail[trail.length - 1];
        if (!last || t - last[0] >= 1.0) {
          trail.push([t, v.pos_ned_m[0], v.pos_ned_m[1], v.pos_ned_m[2]]);
          if (trail.length > LIVE_TRAIL_POINTS) trail.splice(0, trail.length - LIVE_TRAIL_POINTS);
        }
      }
    }
    state.dirty.table = true;
  }

  function onMission(id, m) {
    if (m === null) state.missions.delete(id);
    else state.missions.set(id, m);
    state.dirty.mission = true;
  }

  function onMetrics(id, m) {
    let cur = state.metrics.get(id);
    if (!cur) state.metrics.set(id, (cur = { summary: {}, series: {} }));
    cur.summary = m.summary || {};
    for (const [name, point] of Object.entries(m.latest || {})) {
      const arr = cur.series[name] || (cur.series[name] = []);
      const last = arr[arr.length - 1];
      if (!last || point[0] > last[0]) arr.push(point);
    }
    state.dirty.plots = true;
    state.dirty.mission = true;
  }

  function setViserPort(port) {
    state.viserPort = port;
    const a = $("viser-link");
    if (port) {
      a.href = `${location.protocol}//${location.hostname}:${port}/`;
      a.hidden = false;
    } else {
      a.hidden = true;
    }
  }

  // -- missions ------------------------------------------------------------------------------
  function missionList() {
    return [...state.missions.values()];
  }

  function activeMission() {
    return missionList().find((m) => m.state === "running" || m.state === "paused") || null;
  }

  function selectedMission() {
    if (state.userSelected && state.missions.has(state.selectedId)) {
      return state.missions.get(state.selectedId);
    }
    const list = missionList();
    return activeMission() || list[list.length - 1] || null;
  }

  async function refreshAll() {
    await once("health", async () => {
      const h = await api("GET", "health");
      $("scenario-name").textContent = `scenario ${h.scenario} · ×${h.time_scale}`;
      state.truthAvailable = h.truth_available;
      $("show-truth").disabled = !h.truth_available;
      setViserPort(h.viser_port);
    });
    await once("scenarios", async () => {
      const d = await api("GET", "scenarios");
      state.scenarios = d.scenarios.filter((s) => !s.error);
      const sel = $("scenario-select");
      const keep = sel.value;
      sel.replaceChildren(
        ...state.scenarios.map((s) => {
          const o = document.createElement("option");
          o.value = s.name;
          o.textContent = `${s.name} (${s.mission})`;
          o.title = s.description;
          return o;
        }),
      );
      if (keep) sel.value = keep;
    });
    await once("missions", async () => {
      const d = await api("GET", "missions");
      for (const m of d.missions) state.missions.set(m.id, m);
      state.dirty.mission = true;
    });
  }

  async function loadMission(m) {
    state.loadedId = m ? m.id : null;
    state.tracks.clear();
    state.tracksUntil = null;
    state.layer = null;
    state.detections = [];
    state.view = null;
    markAllDirty();
    if (!m) return;
    await Promise.all([
      once(`metrics:${m.id}`, async () => {
        const d = await api("GET", `missions/${m.id}/metrics`);
        state.metrics.set(m.id, { summary: d.summary, series: d.series });
        state.dirty.plots = true;
      }),
      once(`overlay:${m.id}`, async () => {
        state.overlays.set(m.id, await api("GET", `missions/${m.id}/overlay`));
        state.dirty.map = true;
      }),
    ]);
    poll();
  }

  function overlayOf(id) {
    const rest = state.overlays.get(id) || {};
    const live = state.streamOverlays.get(id) || {};
    const merged = { ...rest, ...live };
    if (!Array.isArray(live.threats)) merged.threats = rest.threats || [];
    if (!live.area && rest.area) merged.area = rest.area;
    return merged;
  }

  async function act(action) {
    const m = selectedMission();
    if (!m) return;
    try {
      const out = await api("POST", `missions/${m.id}/${action}`);
      state.missions.set(out.id, out);
      state.dirty.mission = true;
      say(`mission ${out.id}: ${action} → ${out.state}`);
      if (action === "start") poll();
    } catch (err) {
      say(`${action} failed: ${err.message}`, true);
    }
  }

  async function createMission() {
    const name = $("scenario-select").value;
    if (!name) return;
    try {
      const m = await api("POST", "missions", { scenario: name });
      state.missions.set(m.id, m);
      state.selectedId = m.id;
      state.userSelected = true;
      state.dirty.mission = true;
      say(`mission ${m.id} created from ${name}`);
    } catch (err) {
      say(`create failed: ${err.message}`, true);
    }
  }

  async function fleetCommand(command) {
    try {
      const r = await api("POST", "fleet/commands", { command });
      say(`${command}: ${r.accepted} accepted, ${r.rejected} rejected`, r.rejected > 0);
    } catch (err) {
      say(`${command} failed: ${err.message}`, true);
    }
  }

  $("create-mission").addEventListener("click", createMission);
  for (const b of document.querySelectorAll("button[data-action]")) {
    b.addEventListener("click", () => act(b.dataset.action));
  }
  for (const b of document.querySelectorAll("button[data-fleet]")) {
    b.addEventListener("click", () => fleetCommand(b.dataset.fleet));
  }
  $("mission-select").addEventListener("change", (ev) => {
    state.selectedId = ev.target.value;
    state.userSelected = true;
    state.dirty.mission = true;
  });
  $("layer-select").addEventListener("change", () => {
    state.layer = null;
    state.dirty.map = true;
    poll();
  });
  for (const id of ["show-tracks", "show-planned", "show-detections", "show-truth"]) {
    $(id).addEventListener("change", () => {
      state.dirty.map = true;
      if (id === "show-truth") poll();
    });
  }

  // -- periodic REST polling -----------------------------------------------------------------
  function poll() {
    const m = selectedMission();
    if (m && m.started_s !== null) {
      once("tracks", async () => {
        const since = state.tracksUntil === null ? "" : `&since_s=${state.tracksUntil}`;
        const d = await api("GET", `missions/${m.id}/tracks?max_points=5000${since}`);
        if (state.loadedId !== m.id) return;
        for (const tr of d.tracks) {
          const cur = state.tracks.get(tr.vehicle);
          if (!cur) state.tracks.set(tr.vehicle, { kind: tr.kind, points: tr.points });
          else {
            const last = cur.points.length ? cur.points[cur.points.length - 1][0] : -Infinity;
            for (const p of tr.points) if (p[0] > last) cur.points.push(p);
          }
          const lastT = tr.points.length ? tr.points[tr.points.length - 1][0] : null;
          if (lastT !== null && (state.tracksUntil === null || lastT > state.tracksUntil)) {
            state.tracksUntil = lastT;
          }
        }
        state.dirty.map = true;
      });
      once("detections", async () => {
        const d = await api("GET", `missions/${m.id}/detections`);
        if (state.loadedId === m.id) state.detections = d.detections;
        state.dirty.map = true;
      });
      const layer = $("layer-select").value;
      if (layer && (m.layers || []).includes(layer)) {
        once("layer", async () => {
          const d = await api("GET", `missions/${m.id}/map?layer=${layer}`);
          if (state.loadedId === m.id && $("layer-select").value === layer) setLayer(d);
        });
      } else if (state.layer) {
        state.layer = null;
        state.dirty.map = true;
      }
      if (m.state !== "running" && m.state !== "paused") {
        once(`metrics:${m.id}`, async () => {
          const d = await api("GET", `missions/${m.id}/metrics`);
          state.metrics.set(m.id, { summary: d.summary, series: d.series });
          state.dirty.plots = true;
        });
      }
    }
    if ($("show-truth").checked && state.truthAvailable) {
      once("truth", async () => {
        state.truth = (await api("GET", "truth")).targets;
        state.dirty.map = true;
      });
    }
  }

  // -- heat map layer ------------------------------------------------------------------------
  const LUT = (() => {
    const lut = new Uint8ClampedArray(256 * 3);
    for (let k = 0; k < 256; k++) {
      const x = (k / 255) * (VIRIDIS.length - 1);
      const i = Math.min(Math.floor(x), VIRIDIS.length - 2);
      const f = x - i;
      for (let c = 0; c < 3; c++) lut[k * 3 + c] = VIRIDIS[i][c] * (1 - f) + VIRIDIS[i + 1][c] * f;
    }
    return lut;
  })();

  function setLayer(d) {
    const cx = d.cells_x;
    const cy = d.cells_y;
    const img = new ImageData(cy, cx);
    const lo = d.min === null ? 0 : d.min;
    const span = d.max === null || d.max <= lo ? 0 : d.max - lo;
    for (let i = 0; i < cx; i++) {
      const row = d.values[i];
      const y = cx - 1 - i; // north up
      for (let j = 0; j < cy; j++) {
        const v = row[j];
        const o = (y * cy + j) * 4;
        if (v === null) {
          img.data[o + 3] = 0;
          continue;
        }
        const k = span > 0 ? Math.round(((v - lo) / span) * 255) : 0;
        img.data[o] = LUT[k * 3];
        img.data[o + 1] = LUT[k * 3 + 1];
        img.data[o + 2] = LUT[k * 3 + 2];
        img.data[o + 3] = 200;
      }
    }
    const canvas = document.createElement("canvas");
    canvas.width = cy;
    canvas.height = cx;
    canvas.getContext("2d").putImageData(img, 0, 0);
    state.layer = { ...d, values: null, canvas };
    $("layer-range").textContent =
      `${d.layer}: ${fmt(d.min)} … ${fmt(d.max)} (${cx}×${cy} cells of ${d.cell_size_m} m)`;
    state.dirty.map = true;
  }

  // -- map drawing ---------------------------------------------------------------------------
  function fitCanvas(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) {
      canvas.width = w;
      canvas.height = h;
    }
    return dpr;
  }

  function worldBounds(m, overlay) {
    if (state.manualView) return state.manualView;
    const mode = $("view-select").value;
    const area = overlay.area || (state.layer && state.layer);
    if (mode === "auto" && area && area.cells_x) {
      return { n0: 0, e0: 0, n1: area.cells_x * area.cell_size_m, e1: area.cells_y * area.cell_size_m };
    }
    const pts = [];
    for (const v of state.vehicles.values()) {
      if (mode !== "auto" && v.kind !== mode) continue;
      if (v.pos_ned_m && v.pos_ned_m[0] !== null) pts.push([v.pos_ned_m[0], v.pos_ned_m[1]]);
    }
    if (mode !== "uav") {
      for (const key of ["leader", "centre"]) {
        const p = overlay[key] && overlay[key].pos_ne_m;
        if (p) pts.push(p);
      }
    }
    if (!pts.length) return state.view || { n0: -100, e0: -100, n1: 100, e1: 100 };
    let n0 = Infinity, e0 = Infinity, n1 = -Infinity, e1 = -Infinity;
    for (const [n, e] of pts) {
      n0 = Math.min(n0, n); n1 = Math.max(n1, n); e0 = Math.min(e0, e); e1 = Math.max(e1, e);
    }
    const span = Math.max(n1 - n0, e1 - e0, 60);
    const pad = span * 0.15;
    const want = { n0: n0 - pad, e0: e0 - pad, n1: n1 + pad, e1: e1 + pad };
    const v = state.view;
    // hysteresis: keep the view while everything fits and it is not far too large
    if (v && v.mode === mode && n0 >= v.n0 && e0 >= v.e0 && n1 <= v.n1 && e1 <= v.e1) {
      const vs = Math.max(v.n1 - v.n0, v.e1 - v.e0);
      if (vs < 3 * (span + 2 * pad)) return v;
    }
    state.view = { ...want, mode };
    return state.view;
  }

  // wheel zooms about the cursor, drag pans, double-click returns to the automatic fit
  function canvasToWorld(ev) {
    const xf = state.xf;
    const rect = $("map").getBoundingClientRect();
    const x = (ev.clientX - rect.left) * xf.dpr;
    const y = (ev.clientY - rect.top) * xf.dpr;
    return { e: xf.b.e0 + (x - xf.ox) / xf.s, n: xf.b.n0 + (xf.H - xf.oy - y) / xf.s };
  }

  function visibleBounds() {
    const xf = state.xf;
    return {
      e0: xf.b.e0 - xf.ox / xf.s, e1: xf.b.e0 + (xf.W - xf.ox) / xf.s,
      n0: xf.b.n0 - xf.oy / xf.s, n1: xf.b.n0 + (xf.H - xf.oy) / xf.s,
    };
  }

  $("map").addEventListener("wheel", (ev) => {
    if (!state.xf) return;
    ev.preventDefault();
    const p = canvasToWorld(ev);
    const b = visibleBounds();
    const k = Math.exp(Math.max(-1, Math.min(1, ev.deltaY * 0.002)));
    state.manualView = {
      n0: p.n - (p.n - b.n0) * k, n1: p.n + (b.n1 - p.n) * k,
      e0: p.e - (p.e - b.e0) * k, e1: p.e + (b.e1 - p.e) * k,
    };
    state.dirty.map = true;
  }, { passive: false });
  let drag = null;
  $("map").addEventListener("mousedown", (ev) => {
    if (state.xf) drag = { x: ev.clientX, y: ev.clientY, b: visibleBounds(), s: state.xf.s / state.xf.dpr };
  });
  window.addEventListener("mousemove", (ev) => {
    if (!drag) return;
    const de = (ev.clientX - drag.x) / drag.s;
    const dn = (ev.clientY - drag.y) / drag.s;
    state.manualView = {
      n0: drag.b.n0 + dn, n1: drag.b.n1 + dn, e0: drag.b.e0 - de, e1: drag.b.e1 - de,
    };
    state.dirty.map = true;
  });
  window.addEventListener("mouseup", () => (drag = null));
  $("map").addEventListener("dblclick", () => {
    state.manualView = null;
    state.dirty.map = true;
  });
  $("view-select").addEventListener("change", () => {
    state.manualView = null;
    state.view = null;
    state.dirty.map = true;
  });

  function drawMap() {
    const canvas = $("map");
    const dpr = fitCanvas(canvas);
    const ctx = canvas.getContext("2d");
    const W = canvas.width;
    const H = canvas.height;
    ctx.fillStyle = "#0c0e11";
    ctx.fillRect(0, 0, W, H);
    const m = selectedMission();
    const overlay = m ? overlayOf(m.id) : {};
    const b = worldBounds(m, overlay);
    const margin = (state.manualView ? 0 : 24) * dpr;
    const s = Math.min((W - 2 * margin) / (b.e1 - b.e0), (H - 2 * margin) / (b.n1 - b.n0));
    const ox = (W - s * (b.e1 - b.e0)) / 2;
    const oy = (H - s * (b.n1 - b.n0)) / 2;
    state.xf = { s, ox, oy, b, W, H, dpr };
    const X = (e) => ox + (e - b.e0) * s;
    const Y = (n) => H - oy - (n - b.n0) * s;

    // area and heat map
    if (state.layer && state.layer.canvas) {
      const L = state.layer;
      ctx.imageSmoothingEnabled = false;
      const e1 = L.cells_y * L.cell_size_m;
      const n1 = L.cells_x * L.cell_size_m;
      ctx.drawImage(L.canvas, X(0), Y(n1), X(e1) - X(0), Y(0) - Y(n1));
    }
    if (overlay.area) {
      ctx.strokeStyle = "#3a4250";
      ctx.lineWidth = 1 * dpr;
      const a = overlay.area;
      ctx.strokeRect(X(0), Y(a.cells_x * a.cell_size_m), a.cells_y * a.cell_size_m * s,
        a.cells_x * a.cell_size_m * s);
    }
    // threat zones
    for (const z of overlay.threats || []) {
      const poly = z.polygon_ne_m || [];
      if (poly.length < 3) continue;
      const rgb = COLORS.threat[z.kind] || "200,200,200";
      ctx.beginPath();
      poly.forEach(([n, e], k) => (k ? ctx.lineTo(X(e), Y(n)) : ctx.moveTo(X(e), Y(n))));
      ctx.closePath();
      ctx.fillStyle = `rgba(${rgb},0.28)`;
      ctx.fill();
      ctx.strokeStyle = `rgba(${rgb},0.95)`;
      ctx.lineWidth = 1.5 * dpr;
      ctx.stroke();
      const cn = poly.reduce((acc, p) => acc + p[0], 0) / poly.length;
      const ce = poly.reduce((acc, p) => acc + p[1], 0) / poly.length;
      ctx.fillStyle = "#e6e6e6";
      ctx.font = `${11 * dpr}px system-ui`;
      ctx.fillText(`${z.id} (${z.kind.replace("_", " ")})`, X(ce) + 3, Y(cn));
    }
    // tracks: the mission's (REST) when it has started, else live trails from the stream
    if ($("show-tracks").checked) {
      const useMission = m && m.started_s !== null && state.tracks.size > 0;
      const source = useMission ? state.tracks : state.liveTrails;
      ctx.lineWidth = 1.2 * dpr;
      for (const [id, tr] of source) {
        const pts = useMission ? tr.points : tr;
        if (pts.length < 2) continue;
        const v = state.vehicles.get(id);
        const kind = useMission ? tr.kind : v ? v.kind : "other";
        ctx.strokeStyle = COLORS[kind] || COLORS.other;
        ctx.globalAlpha = 0.6;
        ctx.beginPath();
        pts.forEach((p, k) => (k ? ctx.lineTo(X(p[2]), Y(p[1])) : ctx.moveTo(X(p[2]), Y(p[1]))));
        if (v && v.link_state === "connected" && v.pos_ned_m && v.pos_ned_m[0] !== null) {
          ctx.lineTo(X(v.pos_ned_m[1]), Y(v.pos_ned_m[0])); // recorded track, then live position
        }
        ctx.stroke();
        ctx.globalAlpha = 1;
      }
    }
    // planned tracks
    if ($("show-planned").checked && overlay.planned) {
      ctx.setLineDash([4 * dpr, 4 * dpr]);
      ctx.lineWidth = 1 * dpr;
      ctx.strokeStyle = "#c8c8c8";
      for (const path of Object.values(overlay.planned)) {
        if (!Array.isArray(path) || path.length < 2) continue;
        ctx.beginPath();
        path.forEach(([n, e], k) => (k ? ctx.lineTo(X(e), Y(n)) : ctx.moveTo(X(e), Y(n))));
        ctx.stroke();
      }
      ctx.setLineDash([]);
    }
    // detections and truth
    if ($("show-detections").checked) {
      ctx.strokeStyle = COLORS.det;
      ctx.lineWidth = 2 * dpr;
      for (const d of state.detections) {
        const [n, e] = d.pos_ne_m;
        const r = 6 * dpr;
        ctx.beginPath();
        ctx.arc(X(e), Y(n), r, 0, 2 * Math.PI);
        ctx.moveTo(X(e) - r, Y(n) - r); ctx.lineTo(X(e) + r, Y(n) + r);
        ctx.moveTo(X(e) + r, Y(n) - r); ctx.lineTo(X(e) - r, Y(n) + r);
        ctx.stroke();
      }
    }
    if ($("show-truth").checked && state.truthAvailable) {
      ctx.strokeStyle = COLORS.truth;
      ctx.lineWidth = 2 * dpr;
      for (const t of state.truth) {
        const [n, e] = t.pos_ne_m;
        const r = 7 * dpr;
        ctx.strokeRect(X(e) - r, Y(n) - r, 2 * r, 2 * r);
        if (t.id) {
          ctx.fillStyle = COLORS.truth;
          ctx.fillText(t.id, X(e) + r + 2, Y(n) - r);
        }
      }
    }
    // leader and group centre
    const centre = overlay.centre && overlay.centre.pos_ne_m;
    if (centre) {
      const r = 6 * dpr;
      ctx.strokeStyle = COLORS.centre;
      ctx.lineWidth = 1.5 * dpr;
      ctx.beginPath();
      ctx.moveTo(X(centre[1]) - r, Y(centre[0])); ctx.lineTo(X(centre[1]) + r, Y(centre[0]));
      ctx.moveTo(X(centre[1]), Y(centre[0]) - r); ctx.lineTo(X(centre[1]), Y(centre[0]) + r);
      ctx.stroke();
    }
    const leader = overlay.leader && overlay.leader.pos_ne_m;
    if (leader) {
      const r = 7 * dpr;
      const x = X(leader[1]);
      const y = Y(leader[0]);
      ctx.fillStyle = COLORS.leader;
      ctx.beginPath();
      ctx.moveTo(x, y - r); ctx.lineTo(x + r, y); ctx.lineTo(x, y + r); ctx.lineTo(x - r, y);
      ctx.closePath();
      ctx.fill();
      const vel = overlay.leader.vel_ne_m_s;
      if (vel) {
        ctx.strokeStyle = COLORS.leader;
        ctx.beginPath();
        ctx.moveTo(x, y);
        const sp = Math.hypot(vel[0], vel[1]) || 1;
        ctx.lineTo(x + (vel[1] / sp) * 3 * r, y - (vel[0] / sp) * 3 * r);
        ctx.stroke();
      }
    }
    // vehicles
    ctx.font = `${10 * dpr}px system-ui`;
    for (const v of state.vehicles.values()) {
      if (!v.pos_ned_m || v.pos_ned_m[0] === null) continue;
      const x = X(v.pos_ned_m[1]);
      const y = Y(v.pos_ned_m[0]);
      const h = ((v.heading_deg || 0) * Math.PI) / 180;
      const size = (v.kind === "uav" ? 9 : 7) * dpr;
      ctx.save();
      ctx.translate(x, y);
      ctx.rotate(h);
      ctx.beginPath();
      ctx.moveTo(0, -size);
      ctx.lineTo(size * 0.65, size * 0.8);
      ctx.lineTo(0, size * 0.35);
      ctx.lineTo(-size * 0.65, size * 0.8);
      ctx.closePath();
      ctx.fillStyle = v.link_state === "connected" ? COLORS[v.kind] || COLORS.other : COLORS.lost;
      ctx.fill();
      ctx.strokeStyle = "#000";
      ctx.lineWidth = 1;
      ctx.stroke();
      ctx.restore();
      ctx.fillStyle = "#c8ced8";
      ctx.fillText(v.id, x + size, y - size * 0.4);
    }
    drawScaleBar(ctx, s, W, H, dpr);
    state.stats.frames += 1;
  }

  function drawScaleBar(ctx, s, W, H, dpr) {
    const target = 120 * dpr;
    const raw = target / s;
    const exp = Math.pow(10, Math.floor(Math.log10(raw)));
    const nice = [1, 2, 5, 10].map((k) => k * exp).filter((k) => k <= raw).pop() || exp;
    const px = nice * s;
    const x0 = 14 * dpr;
    const y0 = H - 12 * dpr;
    ctx.strokeStyle = "#d8dde6";
    ctx.lineWidth = 2 * dpr;
    ctx.beginPath();
    ctx.moveTo(x0, y0); ctx.lineTo(x0 + px, y0);
    ctx.stroke();
    ctx.fillStyle = "#d8dde6";
    ctx.font = `${11 * dpr}px system-ui`;
    ctx.fillText(nice >= 1000 ? `${nice / 1000} km` : `${nice} m`, x0, y0 - 5 * dpr);
    ctx.fillText("N↑", W - 28 * dpr, 18 * dpr);
  }

  // -- plots ---------------------------------------------------------------------------------
  function pickSeries(series, names) {
    for (const n of names) if (series[n] && series[n].length) return { name: n, points: series[n] };
    return null;
  }

  function drawPlot(cfg, metrics) {
    const canvas = $(cfg.canvas);
    const dpr = fitCanvas(canvas);
    const ctx = canvas.getContext("2d");
    const W = canvas.width;
    const H = canvas.height;
    ctx.fillStyle = "#0f1216";
    ctx.fillRect(0, 0, W, H);
    const series = (metrics && metrics.series) || {};
    const A = pickSeries(series, cfg.a.names);
    const B = pickSeries(series, cfg.b.names);
    ctx.font = `${10 * dpr}px system-ui`;
    if (!A && !B) {
      ctx.fillStyle = "#8a93a3";
      ctx.fillText("no data for this mission", 10 * dpr, H / 2);
      return;
    }
    const L = 44 * dpr, R = 44 * dpr, T = 16 * dpr, Bm = 18 * dpr;
    let t0 = Infinity, t1 = -Infinity;
    for (const S of [A, B]) {
      if (!S) continue;
      t0 = Math.min(t0, S.points[0][0]);
      t1 = Math.max(t1, S.points[S.points.length - 1][0]);
    }
    if (!(t1 > t0)) t1 = t0 + 1;
    const X = (t) => L + ((t - t0) / (t1 - t0)) * (W - L - R);
    ctx.strokeStyle = "#2c323c";
    ctx.lineWidth = 1;
    ctx.strokeRect(L, T, W - L - R, H - T - Bm);
    ctx.fillStyle = "#8a93a3";
    ctx.fillText(`${fmt(t0)} s`, L, H - 4 * dpr);
    const t1Label = `${fmt(t1)} s`;
    ctx.fillText(t1Label, W - R - ctx.measureText(t1Label).width, H - 4 * dpr);
    [[A, cfg.a, "left"], [B, cfg.b, "right"]].forEach(([S, c, side]) => {
      if (!S) return;
      let lo = c.min !== undefined ? c.min : Infinity;
      let hi = c.max !== undefined ? c.max : -Infinity;
      for (const p of S.points) {
        if (p[1] === null) continue;
        if (c.min === undefined) lo = Math.min(lo, p[1]);
        if (c.max === undefined) hi = Math.max(hi, p[1]);
      }
      if (!(hi > lo)) hi = lo + 1;
      const Y = (v) => H - Bm - ((v - lo) / (hi - lo)) * (H - T - Bm);
      ctx.strokeStyle = c.color;
      ctx.lineWidth = 1.5 * dpr;
      ctx.beginPath();
      let pen = false;
      for (const p of S.points) {
        if (p[1] === null) {
          pen = false;
          continue;
        }
        if (pen) ctx.lineTo(X(p[0]), Y(p[1]));
        else ctx.moveTo(X(p[0]), Y(p[1]));
        pen = true;
      }
      ctx.stroke();
      ctx.fillStyle = c.color;
      const x = side === "left" ? 2 * dpr : W - R + 3 * dpr;
      ctx.fillText(fmt(hi), x, T + 8 * dpr);
      ctx.fillText(fmt(lo), x, H - Bm);
      const last = S.points[S.points.length - 1][1];
      const label = `${c.label}: ${fmt(last)}`;
      ctx.fillText(label, side === "left" ? L + 4 * dpr : W - R - ctx.measureText(label).width - 4 * dpr, T - 4 * dpr);
    });
  }

  function drawPlots() {
    const m = selectedMission();
    const metrics = m ? state.metrics.get(m.id) : null;
    for (const cfg of PLOTS) {
      // show the plot of the mission's kind (both when there is no mission or kind "none")
      const box = $(cfg.canvas).parentElement;
      const kinds = ["search", "flocking"];
      box.hidden = !!(m && kinds.includes(m.kind) && box.dataset.kind !== m.kind);
      if (!box.hidden) drawPlot(cfg, metrics);
    }
  }

  // -- mission panel -------------------------------------------------------------------------
  function renderMissionPanel() {
    const m = selectedMission();
    if ((m ? m.id : null) !== state.loadedId) loadMission(m);
    const sel = $("mission-select");
    const list = missionList();
    const want = list.map((x) => `${x.id}|${x.state}`).join(",");
    if (sel.dataset.sig !== want) {
      sel.replaceChildren(
        ...list.map((x) => {
          const o = document.createElement("option");
          o.value = x.id;
          o.textContent = `${x.id} · ${x.scenario} (${x.kind}) · ${x.state}`;
          return o;
        }),
      );
      sel.dataset.sig = want;
    }
    if (m) sel.value = m.id;
    const layers = (m && m.layers) || [];
    for (const o of $("layer-select").options) {
      o.disabled = o.value !== "" && !layers.includes(o.value);
    }
    if (!layers.length) $("layer-range").textContent = m ? "no map layers in this mission" : "";
    const st = $("mission-state");
    st.textContent = m ? m.state : "no mission";
    st.className = `state ${m ? m.state : ""}`;
    for (const b of document.querySelectorAll("button[data-action]")) {
      b.disabled = !m || !(m.allowed_actions || []).includes(b.dataset.action);
    }
    const dl = $("summary");
    const metrics = m ? state.metrics.get(m.id) : null;
    const rows = [];
    if (m) {
      rows.push(["started", m.started_s === null ? "–" : `${fmt(m.started_s)} s`]);
      if (m.reason) rows.push(["reason", m.reason]);
    }
    for (const [k, v] of Object.entries((metrics && metrics.summary) || {})) {
      rows.push([k, typeof v === "object" && v !== null ? shortJson(v) : fmt(v)]);
    }
    dl.replaceChildren(
      ...rows.flatMap(([k, v]) => {
        const dt = document.createElement("dt");
        dt.textContent = k;
        dt.title = k;
        const dd = document.createElement("dd");
        dd.textContent = v;
        return [dt, dd];
      }),
    );
  }

  // -- vehicle table -------------------------------------------------------------------------
  const rowCache = new Map();

  function vehicleOrder(a, b) {
    return a.link - b.link || a.sysid - b.sysid;
  }

  function renderTable() {
    const body = $("vehicle-table").querySelector("tbody");
    const list = [...state.vehicles.values()].sort(vehicleOrder);
    let connected = 0;
    list.forEach((v, idx) => {
      if (v.link_state === "connected") connected += 1;
      let tr = rowCache.get(v.id);
      if (!tr) {
        tr = document.createElement("tr");
        tr.dataset.vehicle = v.id;
        for (let k = 0; k < 10; k++) tr.appendChild(document.createElement("td"));
        rowCache.set(v.id, tr);
      }
      const alt = v.pos_ned_m && v.pos_ned_m[2] !== null ? -v.pos_ned_m[2] : null;
      const cells = [
        v.id, v.kind, v.mode, v.armed ? "yes" : "no",
        v.battery_remaining_pct === null ? "–" : `${v.battery_remaining_pct}%`,
        v.link_state + (v.duplicate ? " (dup!)" : ""), `${fmt(v.last_seen_age_s)} s ago`,
        fmt(alt), fmt(v.speed_m_s), v.heading_deg === null ? "–" : `${Math.round(v.heading_deg)}°`,
      ];
      cells.forEach((text, k) => {
        if (tr.children[k].textContent !== text) tr.children[k].textContent = text;
      });
      tr.children[1].className = `kind-${v.kind}`;
      tr.children[5].className = `link-${v.link_state}`;
      tr.className = v.link_state === "lost" ? "lost" : "";
      if (body.children[idx] !== tr) body.insertBefore(tr, body.children[idx] || null);
    });
    while (body.children.length > list.length) body.lastChild.remove();
    for (const id of [...rowCache.keys()]) if (!state.vehicles.has(id)) rowCache.delete(id);
    $("fleet-count").textContent = `${connected} connected / ${list.length} known`;
    state.stats.tableUpdates += 1;
  }

  function renderFooter() {
    const s = state.stats;
    $("stream-stats").textContent =
      `stream: ${s.ratePerS.toFixed(1)} msg/s, lag ${s.lagMs.toFixed(0)} ms` +
      ` (max ${s.lagMaxMs.toFixed(0)}), coalesced ${s.coalesced}, reconnects ${s.reconnects}`;
    $("clock").textContent = state.simTime === null ? "t = –" : `t = ${state.simTime.toFixed(1)} s`;
    const ul = $("events");
    const sig = state.events.length ? JSON.stringify(state.events[state.events.length - 1]) : "";
    if (ul.dataset.sig !== sig) {
      ul.replaceChildren(
        ...state.events.slice(-8).reverse().map((e) => {
          const li = document.createElement("li");
          li.textContent = `${fmt(e.t_s)} s  ${e.kind}  ${e.vehicle || ""}  ${e.detail || ""}`;
          return li;
        }),
      );
      ul.dataset.sig = sig;
    }
  }

  // -- formatting ----------------------------------------------------------------------------
  function fmt(v) {
    if (v === null || v === undefined || Number.isNaN(v)) return "–";
    if (typeof v === "boolean") return v ? "yes" : "no";
    if (typeof v !== "number") return String(v);
    const a = Math.abs(v);
    if (a !== 0 && (a < 0.01 || a >= 1e5)) return v.toExponential(2);
    if (Number.isInteger(v)) return String(v);
    return v.toFixed(a < 10 ? 2 : 1);
  }

  function shortJson(v) {
    const s = Object.entries(v).map(([k, x]) => `${k}:${fmt(x)}`).join(" ");
    return s.length > 60 ? `${s.slice(0, 57)}…` : s;
  }

  // -- main loop -----------------------------------------------------------------------------
  let lastTable = 0;

  function frame(now) {
    const s = state.stats;
    if (now - s.windowStart >= 1000) {
      s.ratePerS = (s.windowCount * 1000) / (now - s.windowStart);
      s.windowStart = now;
      s.windowCount = 0;
      renderFooter();
    }
    if (state.dirty.mission) {
      state.dirty.mission = false;
      renderMissionPanel();
    }
    if (state.dirty.map) {
      state.dirty.map = false;
      drawMap();
    }
    if (state.dirty.plots) {
      state.dirty.plots = false;
      drawPlots();
    }
    if (state.dirty.table && now - lastTable >= TABLE_MS) {
      state.dirty.table = false;
      lastTable = now;
      renderTable();
    }
    requestAnimationFrame(frame);
  }

  window.addEventListener("resize", markAllDirty);
  initToken();
  connect();
  setInterval(poll, POLL_MS);
  requestAnimationFrame(frame);
})();
