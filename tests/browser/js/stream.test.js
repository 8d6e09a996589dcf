// The stream client's protocol pieces: backoff, flow control, key decoding.
import { BACKOFF_MAX_MS, BACKOFF_MIN_MS, FLOW_WINDOW } from "../../../web/js/config.js";
import {
  flowReply, nextBackoff, parseMessage, splitKey, streamUrl, updateItems,
} from "../../../web/js/stream.js";
import { deepEq, eq, test } from "./harness.js";

test("backoff doubles from 500 ms and stays at 5 s", () => {
  const seen = [BACKOFF_MIN_MS];
  while (seen.length < 7) seen.push(nextBackoff(seen[seen.length - 1]));
  deepEq(seen, [500, 1000, 2000, 4000, 5000, 5000, 5000]);
  eq(BACKOFF_MAX_MS, 5000);
});

test("flow control: hello opens the window, every update is acked by its seq", () => {
  deepEq(flowReply({ type: "hello" }), { type: "flow", window: FLOW_WINDOW });
  deepEq(flowReply({ type: "update", seq: 42 }), { type: "ack", seq: 42 });
  eq(flowReply({ type: "other" }), null);
});

test("splitKey splits at the first colon only", () => {
  deepEq(splitKey("vehicle:0-101"), ["vehicle", "0-101"]);
  deepEq(splitKey("overlay:m1:extra"), ["overlay", "m1:extra"]);
  deepEq(splitKey("events"), ["events", ""]);
});

test("updateItems keeps the server's order and null payloads (deletions)", () => {
  const msg = { items: { "vehicle:0-1": { id: "0-1" }, "mission:m1": null, events: [] } };
  deepEq(updateItems(msg), [["vehicle", "0-1", { id: "0-1" }], ["mission", "m1", null], ["events", "", []]]);
  deepEq(updateItems({}), []);
});

test("parseMessage: JSON or null", () => {
  deepEq(parseMessage('{"type":"hello"}'), { type: "hello" });
  eq(parseMessage("{not json"), null);
});

test("streamUrl follows the page's scheme and host", () => {
  eq(streamUrl({ protocol: "http:", host: "127.0.0.1:8000" }, "api/v1"), "ws://127.0.0.1:8000/api/v1/stream");
  eq(streamUrl({ protocol: "https:", host: "gcs.example:443" }, "api/v1"), "wss://gcs.example:443/api/v1/stream");
});
