// The footer: stream statistics, the sim clock and the newest fleet events, refreshed once per
// rate window (about 1 Hz), which is as often as an operator can read them.
import { $, el, replaceIfChanged } from "../dom.js";
import { clockText, eventText, streamStatsText } from "../format.js";

const EVENTS_SHOWN = 8;

export const footerPanel = {
  id: "footer",
  key: "footer",
  render({ state }) {
    $("stream-stats").textContent = streamStatsText(state.stats);
    $("clock").textContent = clockText(state.simTime);
    const ev = state.events;
    const sig = ev.length ? JSON.stringify(ev[ev.length - 1]) : "";
    replaceIfChanged($("events"), sig, () =>
      ev.slice(-EVENTS_SHOWN).reverse().map((e) => el("li", eventText(e))));
  },
};
