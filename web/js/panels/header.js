// The header line: stream connection, the runtime's scenario and time scale, and the link to
// the 3D view (viser) on the same host when the runtime serves one.
import { $ } from "../dom.js";
import { connText, healthText } from "../format.js";

export function viserHref(loc, port) {
  return port ? `${loc.protocol}//${loc.hostname}:${port}/` : null;
}

export const headerPanel = {
  id: "header",
  key: "header",
  render({ state }) {
    const conn = $("conn");
    conn.textContent = connText(state.connected);
    conn.classList.toggle("up", state.connected);
    conn.classList.toggle("down", !state.connected);
    if (state.health) $("scenario-name").textContent = healthText(state.health);
    const a = $("viser-link");
    const href = viserHref(location, state.viserPort);
    if (href) a.href = href;
    a.hidden = !href;
  },
};
