// A tiny in-browser test harness: test files call test(name, fn) at import time and use the
// assertions below; runner.js imports each file and runs what it registered. No framework, no
// build: the tests run in the same Chromium, on the same modules, as the dashboard.

const registry = [];
let currentFile = null;

export function setCurrentFile(file) {
  currentFile = file;
}

export function registered() {
  return registry;
}

export function test(name, fn) {
  registry.push({ file: currentFile, name, fn });
}

export class AssertionError extends Error {}

function show(v) {
  try {
    return JSON.stringify(v, (_k, x) => (ArrayBuffer.isView(x) ? Array.from(x) : x));
  } catch {
    return String(v);
  }
}

export function ok(value, msg = "expected a truthy value") {
  if (!value) throw new AssertionError(`${msg} (got ${show(value)})`);
}

export function eq(actual, expected, msg = "") {
  if (!Object.is(actual, expected)) {
    throw new AssertionError(`${msg ? `${msg}: ` : ""}expected ${show(expected)}, got ${show(actual)}`);
  }
}

// structural equality of plain data (objects, arrays, typed arrays, Maps)
export function deepEq(actual, expected, msg = "") {
  const norm = (v) => (v instanceof Map ? [...v.entries()] : v);
  const a = show(norm(actual));
  const b = show(norm(expected));
  if (a !== b) throw new AssertionError(`${msg ? `${msg}: ` : ""}expected ${b}, got ${a}`);
}

export function close(actual, expected, tol = 1e-9, msg = "") {
  if (!(Math.abs(actual - expected) <= tol)) {
    throw new AssertionError(`${msg ? `${msg}: ` : ""}expected ${expected} ± ${tol}, got ${actual}`);
  }
}

export async function rejects(promise, check = () => true, msg = "expected a rejection") {
  try {
    await promise;
  } catch (err) {
    ok(check(err), `${msg}: wrong error ${err && err.message}`);
    return err;
  }
  throw new AssertionError(msg);
}

// JSON the pytest side generates from the Python code (known answers shared with gcs/)
export async function fixture(name) {
  const r = await fetch(`/fixtures/${name}.json`, { cache: "no-store" });
  if (!r.ok) throw new AssertionError(`fixture ${name}: HTTP ${r.status}`);
  return r.json();
}

// a deterministic pseudo-random sequence (mulberry32) for round-trip tests
export function rng(seed = 1) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
