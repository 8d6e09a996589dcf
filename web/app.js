// swarmgcs dashboard entry point: native ES modules, no build step, no external resources.
//
// Data flow: the WebSocket stream (js/stream.js) pushes the newest state per key and the REST
// poller (js/sync.js) fetches what is bigger or slower; both only update the one state
// (js/state.js), marking views dirty. The frame loop (js/scheduler.js) redraws each dirty view
// at most once per animation frame, the vehicle table at most 4 times a second.
//
// Modules: js/main.js wiring; api, stream, sync (I/O); state, selectors, merge (data);
// scheduler (when to draw); map/ (view.js geometry, render.js, one painter per layer in
// map/layers/, toolbar and pointer input); plots.js + series.js; panels/ (header, token form,
// missions, vehicle table, events, footer); format.js and colormap.js (pure helpers).
import { start } from "./js/main.js";

start();
