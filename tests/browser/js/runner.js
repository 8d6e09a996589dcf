// Runs the test files named in ?files=a.test.js,b.test.js (the pytest side lists them): each
// file is imported on its own, so one that fails to load is reported as a failing test and the
// others still run. Results go to window.jsTests.done (a promise the pytest side awaits) and
// onto the page for a person looking at it.
import { registered, setCurrentFile } from "./harness.js";

const TIMEOUT_MS = 10000;

function withTimeout(promise, ms) {
  let timer;
  const limit = new Promise((_resolve, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms} ms`)), ms);
  });
  return Promise.race([promise, limit]).finally(() => clearTimeout(timer));
}

async function importAll(files, results) {
  for (const file of files) {
    setCurrentFile(file);
    try {
      await import(`./${file}`);
    } catch (err) {
      results.push({ file, name: "(import)", ok: false, error: String(err && err.stack || err) });
    }
  }
}

async function runAll() {
  const files = (new URL(location.href).searchParams.get("files") || "").split(",").filter(Boolean);
  const results = [];
  await importAll(files, results);
  for (const t of registered()) {
    const t0 = performance.now();
    try {
      await withTimeout(Promise.resolve().then(t.fn), TIMEOUT_MS);
      results.push({ file: t.file, name: t.name, ok: true, ms: performance.now() - t0 });
    } catch (err) {
      results.push({ file: t.file, name: t.name, ok: false, error: String(err && err.stack || err) });
    }
  }
  show(results);
  return results;
}

function show(results) {
  const ul = document.getElementById("results");
  for (const r of results) {
    const li = document.createElement("li");
    li.className = r.ok ? "pass" : "fail";
    li.textContent = `${r.ok ? "ok  " : "FAIL"} ${r.file} :: ${r.name}${r.ok ? "" : `\n${r.error}`}`;
    ul.appendChild(li);
  }
  const failed = results.filter((r) => !r.ok).length;
  document.getElementById("summary").textContent = `${results.length - failed} passed, ${failed} failed`;
}

window.jsTests = { done: runAll() };
