// The mission card: create a mission from a scenario, pick the mission shown, run its actions
// (only those the server allows now), fleet-wide commands, and the mission's summary. Showing
// another mission starts loading its history (sync.loadMission).
import { $, el, replaceIfChanged } from "../dom.js";
import { missionOptionText, scenarioOptionText, summaryRows } from "../format.js";
import { metricsOf, missionList, selectedMission } from "../selectors.js";
import { selectMission, setMission } from "../state.js";
import { say } from "./message.js";

async function act({ state, api, sync }, action) {
  const m = selectedMission(state);
  if (!m) return;
  try {
    const out = await api("POST", `missions/${m.id}/${action}`);
    setMission(state, out.id, out);
    say(`mission ${out.id}: ${action} → ${out.state}`);
    if (action === "start") sync.poll();
  } catch (err) {
    say(`${action} failed: ${err.message}`, true);
  }
}

async function createMission({ state, api }) {
  const name = $("scenario-select").value;
  if (!name) return;
  try {
    const m = await api("POST", "missions", { scenario: name });
    setMission(state, m.id, m);
    selectMission(state, m.id);
    say(`mission ${m.id} created from ${name}`);
  } catch (err) {
    say(`create failed: ${err.message}`, true);
  }
}

async function fleetCommand({ api }, command) {
  try {
    const r = await api("POST", "fleet/commands", { command });
    say(`${command}: ${r.accepted} accepted, ${r.rejected} rejected`, r.rejected > 0);
  } catch (err) {
    say(`${command} failed: ${err.message}`, true);
  }
}

function renderScenarios(scenarios) {
  const sel = $("scenario-select");
  const keep = sel.value;
  const sig = scenarios.map((s) => `${s.name}|${s.mission}|${s.description}`).join(",");
  const changed = replaceIfChanged(sel, sig, () => scenarios.map((s) =>
    el("option", scenarioOptionText(s), { value: s.name, title: s.description })));
  if (changed && keep) sel.value = keep;
}

function renderMissionSelect(list, m) {
  const sel = $("mission-select");
  replaceIfChanged(sel, list.map((x) => `${x.id}|${x.state}`).join(","), () =>
    list.map((x) => el("option", missionOptionText(x), { value: x.id })));
  if (m) sel.value = m.id;
}

function renderSummary(m, metrics) {
  $("summary").replaceChildren(...summaryRows(m, metrics).flatMap(([k, v]) =>
    [el("dt", k, { title: k }), el("dd", v)]));
}

export const missionPanel = {
  id: "missions",
  key: "mission",
  mount(ctx) {
    $("create-mission").addEventListener("click", () => createMission(ctx));
    for (const b of document.querySelectorAll("button[data-action]")) {
      b.addEventListener("click", () => act(ctx, b.dataset.action));
    }
    for (const b of document.querySelectorAll("button[data-fleet]")) {
      b.addEventListener("click", () => fleetCommand(ctx, b.dataset.fleet));
    }
    $("mission-select").addEventListener("change", (ev) => selectMission(ctx.state, ev.target.value));
  },
  render({ state, sync }) {
    const m = selectedMission(state);
    if ((m ? m.id : null) !== state.loadedId) sync.loadMission(m);
    renderScenarios(state.scenarios);
    renderMissionSelect(missionList(state), m);
    const st = $("mission-state");
    st.textContent = m ? m.state : "no mission";
    st.className = `state ${m ? m.state : ""}`;
    for (const b of document.querySelectorAll("button[data-action]")) {
      b.disabled = !m || !(m.allowed_actions || []).includes(b.dataset.action);
    }
    renderSummary(m, metricsOf(state, m));
  },
};
