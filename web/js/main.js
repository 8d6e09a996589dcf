// Wiring: one state, the REST client, the stream, the views in render order, the frame loop
// and the poll timer. Nothing here decides *how* anything is drawn or merged; a new panel is
// imported and added to VIEWS.
import { createApi, createOnce, readPageToken } from "./api.js";
import { API, POLL_MS, TOKEN_KEY } from "./config.js";
import { mapPanel } from "./map/panel.js";
import { eventsPanel } from "./panels/events.js";
import { footerPanel } from "./panels/footer.js";
import { headerPanel } from "./panels/header.js";
import { missionPanel } from "./panels/missions.js";
import { safetyPanel } from "./panels/safety.js";
import { showTokenForm, tokenPanel } from "./panels/token.js";
import { vehiclePanel } from "./panels/vehicles.js";
import { plotsPanel } from "./plots.js";
import { startFrameLoop } from "./scheduler.js";
import {
  applyMessage, createState, markAllDirty, markDirty, noteHandled, resetCaches, rollRate,
  setConnected, setToken,
} from "./state.js";
import { connectStream, streamUrl } from "./stream.js";
import { createSync } from "./sync.js";

// Every view: {id, key?, minMs?, mount?(ctx), render?(ctx)} (see scheduler.js). Render order:
// the mission panel may switch the shown mission (clearing its view), so it runs before the
// map and plots of the same frame.
const VIEWS = [
  footerPanel, eventsPanel, headerPanel, tokenPanel, safetyPanel, missionPanel, mapPanel, plotsPanel,
  vehiclePanel,
];

export function start() {
  const state = createState(performance.now());
  window.swarmgcs = { state }; // read by the browser tests and handy in the console
  setToken(state, readPageToken(TOKEN_KEY));
  const api = createApi({ base: API, getToken: () => state.token, onUnauthorized: showTokenForm });
  const once = createOnce();
  const ctx = { state, api, once, sync: createSync(state, api, once) };
  for (const view of VIEWS) if (view.mount) view.mount(ctx);
  window.addEventListener("resize", () => markAllDirty(state));

  connectStream(streamUrl(location, API), {
    // every cache is rebuilt on (re)connect: a restarted GCS has new mission ids
    onOpen: () => {
      resetCaches(state);
      setConnected(state, true);
      ctx.sync.refreshAll();
    },
    onMessage: (msg) => applyMessage(state, msg, Date.now()),
    onClose: () => setConnected(state, false),
    onHandled: (ms) => noteHandled(state, ms),
  });
  setInterval(() => ctx.sync.poll(), POLL_MS);
  startFrameLoop(VIEWS, ctx, (now) => {
    if (rollRate(state.stats, now)) markDirty(state, "footer");
  });
}
