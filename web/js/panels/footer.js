// The footer line: stream statistics and the sim clock, refreshed once per rate window (about
// 1 Hz), which is as often as an operator can read them.
import { $ } from "../dom.js";
import { clockText, streamStatsText } from "../format.js";

export const footerPanel = {
  id: "footer",
  key: "footer",
  render({ state }) {
    $("stream-stats").textContent = streamStatsText(state.stats);
    $("clock").textContent = clockText(state.simTime);
  },
};
