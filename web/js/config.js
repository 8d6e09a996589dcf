// Constants more than one module reads: where the API lives, how often things refresh and the
// map's palette. Kept in one place so a policy (e.g. the table's rate) is changed once.

export const API = "api/v1";
export const TOKEN_KEY = "swarmgcs-token";
// REST polling of what the stream does not carry (tracks, detections, layers, truth)
export const POLL_MS = 2000;
// the vehicle table is re-rendered at most this often (a 10 Hz fleet must not re-layout it)
export const TABLE_MS = 250;
// stream-sampled trails shown before a mission has recorded tracks
export const LIVE_TRAIL_POINTS = 400;
export const LIVE_TRAIL_STEP_S = 1.0;
// credit-based flow control: updates in flight before the server waits for an ack
export const FLOW_WINDOW = 2;
export const BACKOFF_MIN_MS = 500;
export const BACKOFF_MAX_MS = 5000;

// the same colours as style.css's legend swatches
export const COLORS = {
  uav: "#2878ff", ugv: "#ff8c00", other: "#b0b0b0", lost: "#969696", leader: "#e600b4",
  centre: "#ffffff", det: "#ff3b3b", truth: "#3ddc84", alert: "#ff2d55",
  threat: { mountain: "140,100,60", no_fly: "220,40,40", bad_weather: "90,110,160" },
};
