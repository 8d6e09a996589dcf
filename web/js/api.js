// REST calls and the API token. GETs are open; POSTs carry `Authorization: Bearer <token>`.
// The token comes from the page (server-injected for the loopback demo), from the URL fragment
// #token=... (never sent to the server; removed from the address bar), from sessionStorage, or
// from the token form when a POST is refused. It is kept for this tab only.

export class ApiError extends Error {
  constructor(status, message) {
    super(message);
    this.status = status;
  }
}

// FastAPI's error body as one line: validation errors list "field.path: message"
export function describeError(status, data) {
  const d = data && data.detail;
  if (Array.isArray(d)) {
    return d.map((e) => `${(e.loc || []).filter((p) => p !== "body").join(".")}: ${e.msg}`).join("; ");
  }
  return d ? String(d) : `HTTP ${status}`;
}

export function tokenFromHash(hash) {
  const m = (hash || "").match(/(?:^#|&)token=([^&]+)/);
  return m ? decodeURIComponent(m[1]) : null;
}

// first source wins: page meta tag, then URL fragment, then what this tab stored before
export function pickToken({ meta, hash, stored }) {
  if (meta) return { token: meta, fromHash: false };
  const h = tokenFromHash(hash);
  if (h !== null) return { token: h, fromHash: true };
  return { token: stored || null, fromHash: false };
}

export function storeToken(token, storage, key) {
  storage.setItem(key, token);
}

// the page's token (DOM side of pickToken): a fragment token is stored and scrubbed from the URL
export function readPageToken(key) {
  const tag = document.querySelector('meta[name="swarmgcs-token"]');
  const got = pickToken({
    meta: tag ? tag.content : "", hash: location.hash, stored: sessionStorage.getItem(key),
  });
  if (got.fromHash) {
    storeToken(got.token, sessionStorage, key);
    history.replaceState(null, "", location.pathname + location.search);
  }
  return got.token;
}

// request(method, path, body) -> parsed JSON; a 401 calls onUnauthorized (shows the form)
export function createApi({ base, getToken, onUnauthorized, fetchImpl = (...a) => fetch(...a) }) {
  return async function request(method, path, body) {
    const headers = { Accept: "application/json" };
    if (body !== undefined) headers["Content-Type"] = "application/json";
    const token = getToken();
    if (method !== "GET" && token) headers.Authorization = `Bearer ${token}`;
    const r = await fetchImpl(`${base}/${path}`, {
      method, headers, cache: "no-store",
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const data = await r.json().catch(() => null); // an empty or non-JSON body is no detail
    if (r.status === 401) {
      onUnauthorized();
      throw new ApiError(401, "the API token is missing or wrong: paste it in the token form");
    }
    if (!r.ok) throw new ApiError(r.status, describeError(r.status, data));
    return data;
  };
}

// once(key, job): run an async job at most once at a time per key, so a slow answer never piles
// up requests; failures are logged, except 404 (a mission that went away with a GCS restart)
export function createOnce(warn = (...a) => console.warn(...a)) {
  const busy = new Set();
  return async function once(key, job) {
    if (busy.has(key)) return;
    busy.add(key);
    try {
      await job();
    } catch (err) {
      if (!(err instanceof ApiError && err.status === 404)) warn(key, err);
    } finally {
      busy.delete(key);
    }
  };
}
