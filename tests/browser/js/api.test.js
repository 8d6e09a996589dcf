// REST client and token handling, against a fake fetch.
import { ApiError, createApi, createOnce, describeError, pickToken, tokenFromHash } from "../../../web/js/api.js";
import { deepEq, eq, ok, rejects, test } from "./harness.js";

test("describeError: validation lists, plain details, bare status", () => {
  const d = { detail: [{ loc: ["body", "scenario"], msg: "Field required" }, { loc: ["query", "n"], msg: "bad" }] };
  eq(describeError(422, d), "scenario: Field required; query.n: bad");
  eq(describeError(409, { detail: "mission is running" }), "mission is running");
  eq(describeError(500, null), "HTTP 500");
});

test("tokenFromHash reads #token=... alone or among other parameters", () => {
  eq(tokenFromHash("#token=abc"), "abc");
  eq(tokenFromHash("#view=1&token=a%20b"), "a b");
  eq(tokenFromHash("#xtoken=1"), null);
  eq(tokenFromHash(""), null);
});

test("pickToken: page meta tag, then URL fragment, then this tab's storage", () => {
  deepEq(pickToken({ meta: "M", hash: "#token=H", stored: "S" }), { token: "M", fromHash: false });
  deepEq(pickToken({ meta: "", hash: "#token=H", stored: "S" }), { token: "H", fromHash: true });
  deepEq(pickToken({ meta: "", hash: "", stored: "S" }), { token: "S", fromHash: false });
  deepEq(pickToken({ meta: "", hash: "", stored: null }), { token: null, fromHash: false });
});

function fakeFetch(status, body) {
  const calls = [];
  const impl = async (url, init) => {
    calls.push({ url, ...init });
    return { status, ok: status >= 200 && status < 300, json: async () => (body === undefined ? JSON.parse("") : body) };
  };
  return { calls, impl };
}

test("requests: JSON in and out, the bearer token only on writes", async () => {
  const f = fakeFetch(200, { id: "m1" });
  const api = createApi({ base: "api/v1", getToken: () => "T", onUnauthorized: () => {}, fetchImpl: f.impl });
  deepEq(await api("GET", "missions"), { id: "m1" });
  await api("POST", "missions", { scenario: "search" });
  eq(f.calls[0].url, "api/v1/missions");
  eq(f.calls[0].headers.Authorization, undefined);
  eq(f.calls[0].cache, "no-store");
  eq(f.calls[1].headers.Authorization, "Bearer T");
  eq(f.calls[1].headers["Content-Type"], "application/json");
  eq(f.calls[1].body, '{"scenario":"search"}');
});

test("a 401 opens the token form and rejects with ApiError 401", async () => {
  let asked = 0;
  const f = fakeFetch(401, { detail: "no" });
  const api = createApi({ base: "b", getToken: () => null, onUnauthorized: () => (asked += 1), fetchImpl: f.impl });
  const err = await rejects(api("POST", "missions", {}), (e) => e instanceof ApiError && e.status === 401);
  ok(err.message.includes("token"));
  eq(asked, 1);
});

test("other errors carry the server's detail; a body that is not JSON gives the status", async () => {
  const api422 = createApi({ base: "b", getToken: () => null, onUnauthorized: () => {},
    fetchImpl: fakeFetch(422, { detail: [{ loc: ["body", "command"], msg: "bad" }] }).impl });
  await rejects(api422("POST", "fleet/commands", {}), (e) => e.status === 422 && e.message === "command: bad");
  const api500 = createApi({ base: "b", getToken: () => null, onUnauthorized: () => {},
    fetchImpl: fakeFetch(500, undefined).impl });
  await rejects(api500("GET", "health"), (e) => e.message === "HTTP 500");
});

test("once: one job per key at a time; 404s are quiet, other failures logged", async () => {
  const warned = [];
  const once = createOnce((key) => warned.push(key));
  let runs = 0;
  let release;
  const gate = new Promise((r) => (release = r));
  const job = async () => {
    runs += 1;
    await gate;
  };
  const first = once("tracks", job);
  await once("tracks", job); // returns at once: the first is still running
  eq(runs, 1);
  release();
  await first;
  await once("tracks", job);
  eq(runs, 2);
  await once("gone", async () => { throw new ApiError(404, "no mission"); });
  await once("broken", async () => { throw new Error("boom"); });
  deepEq(warned, ["broken"]);
});
