// The map as a dashboard view: its toolbar and pointer handlers at mount, toolbar state and
// one drawMap per dirty frame.
import { $ } from "../dom.js";
import { mountMapPointer } from "./interact.js";
import { drawMap } from "./render.js";
import { mountToolbar, renderToolbar } from "./toolbar.js";

export const mapPanel = {
  id: "map",
  key: "map",
  mount({ state, sync }) {
    mountToolbar(state, sync.poll);
    mountMapPointer(state, $("map"));
  },
  render({ state }) {
    renderToolbar(state);
    drawMap(state, $("map"));
  },
};
