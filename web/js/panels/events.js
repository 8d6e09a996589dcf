// The newest fleet events (link lost, mode changes...), newest first, on the footer's 1 Hz
// beat; the list is rebuilt only when the newest event changed.
import { $, el, replaceIfChanged } from "../dom.js";
import { eventText } from "../format.js";

const EVENTS_SHOWN = 8;

export const eventsPanel = {
  id: "events",
  key: "footer",
  render({ state }) {
    const ev = state.events;
    const sig = ev.length ? JSON.stringify(ev[ev.length - 1]) : "";
    replaceIfChanged($("events"), sig, () =>
      ev.slice(-EVENTS_SHOWN).reverse().map((e) => el("li", eventText(e))));
  },
};
