// The safety banner: shown while any pair of vehicles is inside a separation threshold,
// naming each pair and its distance (the map draws them too); hidden otherwise.
import { $, el, replaceIfChanged } from "../dom.js";

export function bannerText(alerts) {
  if (!alerts.length) return "";
  const n = alerts.length;
  return `${n} pair${n === 1 ? "" : "s"} too close`;
}

export const safetyPanel = {
  id: "safety",
  key: "safety",
  render({ state }) {
    const alerts = state.safetyAlerts;
    const box = $("safety-banner");
    box.hidden = alerts.length === 0;
    $("safety-title").textContent = bannerText(alerts);
    replaceIfChanged($("safety-list"), JSON.stringify(alerts), () =>
      alerts.map((a) => el("li", a.text)));
  },
};
