"""DE-RHC against the baselines on randomized search scenarios, with 95% intervals.

For each prior (informative: every target has a prior blob it is drawn from; uniform: no prior
information) and each of --runs seeds (from --first-seed), one random world
(gcs.config.randomize) is searched by every planner in the direct engine. Prints Markdown
tables (mean and 95% t-interval per planner; paired differences of the first planner minus
each other one on the same worlds).

A planner is a name (de-guided, de-rhc, lawnmower, greedy, random; see gcs/config/search.py)
optionally followed by options, `NAME:option=value,option=value`, e.g.
`de-guided:optimizer=none` or `de-rhc:guidance=sweep,coverage_reward=true`.

    python bench/search_compare.py [--runs 20] [--first-seed 0] [--duration 4800]
        [--workers 2] [--flight kinematic|3dof] [--planners de-guided de-rhc lawnmower ...]
        [--priors informative uniform] [--out FILE] [--set search.KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from gcs.config import load_scenario
from gcs.config.randomize import randomized_search_scenario
from gcs.engines.direct_search import run_direct_search

PLANNERS = ("de-guided", "de-rhc", "lawnmower", "greedy", "random")
METRICS = (
    ("found_30", "targets found at 30 min"),
    ("found_60", "targets found at 60 min"),
    ("found_end", "targets found at the end"),
    ("cov_30", "coverage at 30 min"),
    ("cov_60", "coverage at 60 min"),
    ("t95_min", "95% coverage (min)"),
    ("false", "false detections"),
    ("violations", "threat violations"),
    ("decision_ms", "decision ms (median)"),
)


def planner_sets(label: str) -> list[str]:
    """`NAME[:opt=val,...]` -> the --set overrides that select it."""
    name, _, opts = label.partition(":")
    return [f"search.planner={name}"] + [f"search.{o}" for o in opts.split(",") if o]


def one_run(job: tuple[str, int, str, float, str, tuple[str, ...]]) -> dict[str, Any]:
    """Run one planner on one randomized world; returns its metrics."""
    prior, seed, planner, duration, flight, sets = job
    base = load_scenario("search", [*sets, *planner_sets(planner)])
    sc = randomized_search_scenario(base, prior, seed)  # type: ignore[arg-type]
    t0 = time.perf_counter()
    run = run_direct_search(sc, seed=seed, duration_s=duration, flight=flight)  # type: ignore[arg-type]
    s = run.series
    ts = np.asarray(s["t_s"])

    def at(key: str, t: float) -> float:
        k = int(np.searchsorted(ts, t + 1e-9, side="right")) - 1
        return float(s[key][max(k, 0)])

    t95 = run.extra["t_95_coverage_s"]
    return {
        "prior": prior,
        "seed": seed,
        "planner": planner,
        "found_30": at("targets_found", 1800.0),
        "found_60": at("targets_found", 3600.0),
        "found_end": float(run.summary["targets_found"]),
        "cov_30": at("coverage_fraction", 1800.0),
        "cov_60": at("coverage_fraction", 3600.0),
        "t95_min": (t95 / 60.0) if t95 is not None else math.nan,
        "false": float(run.summary["false_detections"]),
        "violations": float(run.summary["threat_violations"]),
        "decision_ms": float(run.summary["decision_ms_median"]),
        "wall_s": time.perf_counter() - t0,
    }


def ci95(x: np.ndarray) -> tuple[float, float, int]:
    """Mean and half-width of a 95% t-interval over the finite values; and their count."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return math.nan, math.nan, 0
    if len(x) == 1:
        return float(x[0]), math.nan, 1
    half = float(stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / math.sqrt(len(x)))
    return float(x.mean()), half, len(x)


def _fmt(mean: float, half: float, n: int, total: int) -> str:
    if not math.isfinite(mean):
        return "never"
    txt = f"{mean:.2f} ± {half:.2f}" if math.isfinite(half) else f"{mean:.2f}"
    return txt if n == total else f"{txt} ({n}/{total})"


def tables(rows: list[dict[str, Any]], planners: list[str]) -> str:
    """Markdown: per prior, a metric x planner table and DE-RHC's paired differences."""
    out = []
    for prior in ("informative", "uniform"):
        sub = [r for r in rows if r["prior"] == prior]
        if not sub:
            continue
        seeds = sorted({r["seed"] for r in sub})
        out.append(f"\n**{prior} prior** ({len(seeds)} random worlds, mean ± 95% CI)\n")
        out.append("| metric | " + " | ".join(planners) + " |")
        out.append("|---" * (len(planners) + 1) + "|")
        for key, label in METRICS:
            cells = []
            for p in planners:
                vals = np.array([r[key] for r in sub if r["planner"] == p])
                cells.append(_fmt(*ci95(vals), len(vals)))
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        if len(planners) > 1:
            first = planners[0]
            out.append(f"\nPaired differences, {first} minus each other planner ({prior} prior):\n")
            others = planners[1:]
            out.append("| metric | " + " | ".join(f"{first} - {p}" for p in others) + " |")
            out.append("|---" * (len(others) + 1) + "|")
            for key, label in METRICS[:6]:
                cells = []
                for p in others:
                    d = []
                    for sd in seeds:
                        a = [r[key] for r in sub if r["planner"] == first and r["seed"] == sd]
                        b = [r[key] for r in sub if r["planner"] == p and r["seed"] == sd]
                        if a and b:
                            d.append(a[0] - b[0])
                    cells.append(_fmt(*ci95(np.array(d)), len(d)))
                out.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--duration", type=float, default=4800.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--flight", choices=("kinematic", "3dof"), default="kinematic")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--planners", nargs="+", default=list(PLANNERS))
    ap.add_argument("--priors", nargs="+", default=["informative", "uniform"])
    ap.add_argument("--out", type=Path, default=None, help="also write the rows as JSON here")
    ap.add_argument(
        "--set", action="append", default=[], help="scenario override, e.g. search.w1=2"
    )
    args = ap.parse_args()
    for label in args.planners:  # fail now, not in a worker: a bad name or option
        load_scenario("search", [*args.set, *planner_sets(label)])
    jobs = [
        (prior, seed, planner, args.duration, args.flight, tuple(args.set))
        for prior in args.priors
        for seed in range(args.first_seed, args.first_seed + args.runs)
        for planner in args.planners
    ]
    t0 = time.perf_counter()
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        for k, row in enumerate(pool.map(one_run, jobs), 1):
            rows.append(row)
            if k % 10 == 0 or k == len(jobs):
                print(f"  {k}/{len(jobs)} runs, {time.perf_counter() - t0:.0f} s", flush=True)
    if args.out:
        args.out.write_text(json.dumps(rows, indent=1), encoding="utf-8")
    print(
        f"\nsearch comparison: {args.runs} worlds per prior, {args.duration:.0f} s missions, "
        f"flight={args.flight}, wall {time.perf_counter() - t0:.0f} s"
    )
    print(tables(rows, args.planners))


if __name__ == "__main__":
    main()
