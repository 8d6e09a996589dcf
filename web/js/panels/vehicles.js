// The vehicle table, at most 4 times a second. Rows are kept per vehicle and only cells whose
// text changed are written, so a large fleet at 10 Hz costs a few text updates, not a
// re-layout. Order: by link, then MAVLink system id.
import { TABLE_MS } from "../config.js";
import { $, el } from "../dom.js";
import { fleetCountText, vehicleCells } from "../format.js";
import { noteTableRender } from "../state.js";

export function sortVehicles(list) {
  return [...list].sort((a, b) => a.link - b.link || a.sysid - b.sysid);
}

const rows = new Map(); // vehicle id -> <tr>

function rowFor(v) {
  let tr = rows.get(v.id);
  if (!tr) {
    tr = el("tr");
    tr.dataset.vehicle = v.id;
    for (let k = 0; k < 10; k++) tr.appendChild(el("td"));
    rows.set(v.id, tr);
  }
  return tr;
}

function fillRow(tr, v) {
  vehicleCells(v).forEach((text, k) => {
    if (tr.children[k].textContent !== text) tr.children[k].textContent = text;
  });
  tr.children[1].className = `kind-${v.kind}`;
  tr.children[5].className = `link-${v.link_state}`;
  tr.className = v.link_state === "lost" ? "lost" : "";
}

export const vehiclePanel = {
  id: "vehicles",
  key: "table",
  minMs: TABLE_MS,
  render({ state }) {
    const body = $("vehicle-table").querySelector("tbody");
    const list = sortVehicles(state.vehicles.values());
    list.forEach((v, idx) => {
      const tr = rowFor(v);
      fillRow(tr, v);
      if (body.children[idx] !== tr) body.insertBefore(tr, body.children[idx] || null);
    });
    while (body.children.length > list.length) body.lastChild.remove();
    for (const id of [...rows.keys()]) if (!state.vehicles.has(id)) rows.delete(id);
    $("fleet-count").textContent = fleetCountText(list);
    noteTableRender(state);
  },
};
