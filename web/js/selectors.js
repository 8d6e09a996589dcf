// Read-only views of the state that several modules need (which mission is shown, its merged
// overlay). Pure: they derive, never store, so panels and the map cannot disagree.
import { mergeOverlay } from "./merge.js";

export function missionList(state) {
  return [...state.missions.values()];
}

export function activeMission(state) {
  return missionList(state).find((m) => m.state === "running" || m.state === "paused") || null;
}

// the operator's pick while it exists, else the active mission, else the newest one
export function selectedMission(state) {
  if (state.userSelected && state.missions.has(state.selectedId)) {
    return state.missions.get(state.selectedId);
  }
  const list = missionList(state);
  return activeMission(state) || list[list.length - 1] || null;
}

export function overlayOf(state, id) {
  return mergeOverlay(state.overlays.get(id), state.streamOverlays.get(id));
}

export function metricsOf(state, mission) {
  return mission ? state.metrics.get(mission.id) || null : null;
}

export function hasPosition(v) {
  return !!(v && v.pos_ned_m && v.pos_ned_m[0] !== null);
}
