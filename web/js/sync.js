// What the dashboard fetches over REST and when: everything at (re)connect, a mission's
// history when it is first shown, then every POLL_MS what the stream does not carry (tracks
// since the last page, detections, the chosen map layer, truth when asked). Each request runs
// once at a time per key, and answers for a mission no longer shown are dropped.
import { layerFromResponse } from "./map/raster.js";
import { selectedMission } from "./selectors.js";
import {
  addTracks, clearMissionView, setHealth, setMapData, setMetrics, setMission, setOverlay,
  setScenarios,
} from "./state.js";

function fetchMetrics({ state, api, once }, id) {
  return once(`metrics:${id}`, async () => {
    setMetrics(state, id, await api("GET", `missions/${id}/metrics`));
  });
}

async function refreshAll({ state, api, once }) {
  await once("health", async () => setHealth(state, await api("GET", "health")));
  await once("scenarios", async () => {
    setScenarios(state, (await api("GET", "scenarios")).scenarios);
  });
  await once("missions", async () => {
    for (const m of (await api("GET", "missions")).missions) setMission(state, m.id, m);
  });
}

// the chosen layer of mission m, or none when m does not have it
function pollLayer({ state, api, once }, m) {
  const layer = state.ui.layer;
  if (layer && (m.layers || []).includes(layer)) {
    once("layer", async () => {
      const d = await api("GET", `missions/${m.id}/map?layer=${layer}`);
      if (state.loadedId === m.id && state.ui.layer === layer) {
        setMapData(state, "layer", layerFromResponse(d));
      }
    });
  } else if (state.layer) {
    setMapData(state, "layer", null);
  }
}

function pollMission(deps, m) {
  const { state, api, once } = deps;
  const shown = () => state.loadedId === m.id;
  once("tracks", async () => {
    const since = state.tracksUntil === null ? "" : `&since_s=${state.tracksUntil}`;
    const d = await api("GET", `missions/${m.id}/tracks?max_points=5000${since}`);
    if (shown()) addTracks(state, d.tracks);
  });
  once("detections", async () => {
    const d = await api("GET", `missions/${m.id}/detections`);
    if (shown()) setMapData(state, "detections", d.detections);
  });
  pollLayer(deps, m);
  // a finished mission's metrics no longer stream: refresh them over REST
  if (m.state !== "running" && m.state !== "paused") fetchMetrics(deps, m.id);
}

function poll(deps) {
  const { state, api, once } = deps;
  const m = selectedMission(state);
  if (m && m.started_s !== null) pollMission(deps, m);
  if (state.ui.truth && state.truthAvailable) {
    once("truth", async () => setMapData(state, "truth", (await api("GET", "truth")).targets));
  }
}

// show mission m (or none): drop the previous mission's view, fetch m's history, then poll
async function loadMission(deps, m) {
  const { state, api, once } = deps;
  clearMissionView(state, m ? m.id : null);
  if (!m) return;
  await Promise.all([
    fetchMetrics(deps, m.id),
    once(`overlay:${m.id}`, async () => {
      setOverlay(state, m.id, await api("GET", `missions/${m.id}/overlay`));
    }),
  ]);
  poll(deps);
}

export function createSync(state, api, once) {
  const deps = { state, api, once };
  return {
    refreshAll: () => refreshAll(deps),
    loadMission: (m) => loadMission(deps, m),
    poll: () => poll(deps),
  };
}
