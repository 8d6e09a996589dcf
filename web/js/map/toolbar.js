// The map toolbar: layer choice, what to overlay, the view mode, and the layer's value range.
// Changes go into state.ui (what the painters and the REST poller read); the range line and
// the layer options follow the shown mission (only its own layers can be picked).
import { $ } from "../dom.js";
import { layerRangeText } from "../format.js";
import { selectedMission } from "../selectors.js";
import { setMapData, setUi, setViewMode } from "../state.js";

const TOGGLES = { "show-tracks": "tracks", "show-planned": "planned",
  "show-detections": "detections", "show-truth": "truth" };

// the toolbar's current values (the browser may have restored them on reload)
export function readToolbar() {
  const ui = { layer: $("layer-select").value, viewMode: $("view-select").value };
  for (const [id, key] of Object.entries(TOGGLES)) ui[key] = $(id).checked;
  return ui;
}

export function mountToolbar(state, poll) {
  Object.assign(state.ui, readToolbar());
  $("layer-select").addEventListener("change", (ev) => {
    setUi(state, "layer", ev.target.value);
    setMapData(state, "layer", null);
    poll();
  });
  for (const [id, key] of Object.entries(TOGGLES)) {
    $(id).addEventListener("change", (ev) => {
      setUi(state, key, ev.target.checked);
      if (key === "truth") poll();
    });
  }
  $("view-select").addEventListener("change", (ev) => setViewMode(state, ev.target.value));
}

// the range line: the loaded layer's, or why there is none (kept while a new one loads)
export function layerRangeLine(mission, layer) {
  const layers = (mission && mission.layers) || [];
  if (!layers.length) return mission ? "no map layers in this mission" : "";
  return layer ? layerRangeText(layer) : null;
}

export function renderToolbar(state) {
  const m = selectedMission(state);
  const layers = (m && m.layers) || [];
  for (const o of $("layer-select").options) o.disabled = o.value !== "" && !layers.includes(o.value);
  const text = layerRangeLine(m, state.layer);
  const range = $("layer-range");
  if (text !== null && range.textContent !== text) range.textContent = text;
  // truth exists only in a simulation (hello / health say so)
  $("show-truth").disabled = !state.truthAvailable;
}
