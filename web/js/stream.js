// The WebSocket /api/v1/stream: connect, reconnect with exponential backoff, and the
// credit-based flow control that makes the *server* coalesce. The server keeps the newest
// payload per key and sends the next update only after this tab acks one, with FLOW_WINDOW
// updates in flight; a slow tab therefore receives the newest state, never a queue of stale
// ones. Each message is handed to the caller's handler (which only updates state) before it is
// acked. Wire format: see gcs/api/stream.py.
import { BACKOFF_MAX_MS, BACKOFF_MIN_MS, FLOW_WINDOW } from "./config.js";

export function nextBackoff(ms) {
  return Math.min(ms * 2, BACKOFF_MAX_MS);
}

// the reply a message needs: open the window on hello, ack each update by its seq
export function flowReply(msg, window = FLOW_WINDOW) {
  if (msg.type === "hello") return { type: "flow", window };
  if (msg.type === "update") return { type: "ack", seq: msg.seq };
  return null;
}

// "vehicle:0-101" -> ["vehicle", "0-101"]; "events" -> ["events", ""] (ids may hold colons)
export function splitKey(key) {
  const i = key.indexOf(":");
  return i < 0 ? [key, ""] : [key.slice(0, i), key.slice(i + 1)];
}

// an update's items as [kind, id, payload] in the order the server sent them
export function updateItems(msg) {
  return Object.entries(msg.items || {}).map(([key, value]) => [...splitKey(key), value]);
}

export function parseMessage(text) {
  try {
    return JSON.parse(text);
  } catch {
    return null;
  }
}

export function streamUrl(loc, api) {
  const proto = loc.protocol === "https:" ? "wss:" : "ws:";
  return `${proto}//${loc.host}/${api}/stream`;
}

// open(), then reconnect forever; handlers: onOpen(), onMessage(msg), onClose(), and
// onHandled(ms) with the time one message took to handle and ack (the stream's cost per tab)
export function connectStream(url, { onOpen, onMessage, onClose, onHandled }) {
  let backoffMs = BACKOFF_MIN_MS;
  const open = () => {
    const socket = new WebSocket(url);
    socket.onopen = () => {
      backoffMs = BACKOFF_MIN_MS;
      onOpen();
    };
    socket.onmessage = (ev) => {
      const t0 = performance.now();
      const msg = parseMessage(ev.data);
      if (msg === null) return;
      onMessage(msg);
      const reply = flowReply(msg);
      if (reply) socket.send(JSON.stringify(reply));
      onHandled(performance.now() - t0);
    };
    socket.onclose = () => {
      onClose();
      setTimeout(open, backoffMs);
      backoffMs = nextBackoff(backoffMs);
    };
    socket.onerror = () => socket.close();
  };
  open();
}
