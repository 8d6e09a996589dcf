"""Search (6.3) speed: DE-RHC decision time, compiled vs numpy objective, DE vs scipy, mission.

1. Median DE-RHC decision time (SearchController.decide: map ageing, guidance, DE over all 4
   UAVs x p = 5 turns, plans) on the paper scenario's 100 x 100 map, wall and CPU time, for the
   compiled objective and the numpy reference side by side: two controllers in lockstep on the
   same mission (the compiled one flies; the numpy one gets the same observations and poses),
   taking turns at who decides first, so machine load hits both alike.
2. Plans on the decisions recorded in 1: the same DE (same seed) with each objective; how many
   plans are identical, and where not, the difference in J (scored by the numpy reference).
3. The same decision problems solved by our block DE and by
   scipy.optimize.differential_evolution (vectorized, same -J + penalty objective, same seeded
   initial individuals); scipy's budget is raised until its mean objective is at least as good
   as ours, and the CPU-time ratio printed.
4. Wall time of the whole 2-hour paper mission in the direct engine (3-DOF flight).

    python bench/search.py [--decisions-s 1200] [--problems 12] [--skip-scipy] [--skip-mission]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import time
from dataclasses import replace
from typing import Any

import numba
import numpy as np
from scipy.optimize import differential_evolution

import gcs.engines.direct_search as direct_mod
import gcs.swarm.search.de_rhc as de_rhc_mod
from gcs.config import load_scenario
from gcs.engines.direct_search import run_direct_search
from gcs.swarm.search.controller import SearchController
from gcs.swarm.search.de_rhc import DeRhcPlanner, repair, shift_plan
from gcs.swarm.search.objective import SearchProblem, evaluate, penalized


def cpu_model() -> str:
    """The CPU model as lscpu names it, with the family/model numbers (which tell apart
    generations a bare "AMD EPYC" does not)."""
    name = platform.processor() or "unknown"
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                name = line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    ids = {}
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                key, _, val = line.partition(":")
                if key.strip() in ("cpu family", "model") and key.strip() not in ids:
                    ids[key.strip()] = val.strip()
                if len(ids) == 2:
                    break
    except OSError:
        pass
    if ids:
        name += f" (family {ids.get('cpu family', '?')}, model {ids.get('model', '?')})"
    return name


class _Twin:
    """Two controllers fed alike; the first one's plans are flown. Times every decide()."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        scfg = args[0]
        self.ctrls = {
            b: SearchController(
                scfg.model_copy(update={"objective_backend": b}), *args[1:], **kwargs
            )
            for b in ("compiled", "numpy")
        }
        self.wall: dict[str, list[float]] = {b: [] for b in self.ctrls}
        self.cpu: dict[str, list[float]] = {b: [] for b in self.ctrls}
        self._turn = 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self.ctrls["compiled"], name)

    def ingest(self, *args: Any) -> Any:
        self.ctrls["numpy"].ingest(*args)
        return self.ctrls["compiled"].ingest(*args)

    def decide(self, now_s: float, states: Any) -> Any:
        order = ["compiled", "numpy"] if self._turn % 2 == 0 else ["numpy", "compiled"]
        self._turn += 1
        out = {}
        for b in order:
            t, c = time.perf_counter(), time.process_time()
            out[b] = self.ctrls[b].decide(now_s, states)
            self.cpu[b].append(1e3 * (time.process_time() - c))
            self.wall[b].append(1e3 * (time.perf_counter() - t))
        return out["compiled"]


def side_by_side(duration_s: float) -> list[tuple]:
    """Section 1; returns the compiled planner's decision problems (problem, u_prev, guide)."""
    problems: list[tuple] = []
    orig_plan = de_rhc_mod.DeRhcPlanner.plan

    def plan(
        self: DeRhcPlanner,
        problem: SearchProblem,
        u_prev: np.ndarray | None = None,
        guide: np.ndarray | None = None,
    ) -> Any:
        if problem.backend == "compiled":
            problems.append((problem, u_prev, guide))
        return orig_plan(self, problem, u_prev, guide)

    de_rhc_mod.DeRhcPlanner.plan = plan  # type: ignore[method-assign]
    direct_mod.SearchController = _Twin  # type: ignore[misc, assignment]
    try:
        run = run_direct_search(load_scenario("search"), duration_s=duration_s, flight="kinematic")
    finally:
        de_rhc_mod.DeRhcPlanner.plan = orig_plan  # type: ignore[method-assign]
        direct_mod.SearchController = SearchController  # type: ignore[misc]
    twin = run.controller
    assert isinstance(twin, _Twin)
    n = len(twin.wall["compiled"])
    print(f"1. DE-RHC decision, 4 UAVs, p = 5, 100 x 100 map, {n} decisions each, side by side:")
    for b in ("numpy", "compiled"):
        w, c = np.asarray(twin.wall[b]), np.asarray(twin.cpu[b])
        print(
            f"   {b:8s} objective: median {np.median(w):5.1f} ms wall, {np.median(c):5.1f} ms CPU "
            f"(p90 {np.percentile(w, 90):5.1f} ms wall)"
        )
    ratio = np.median(np.asarray(twin.cpu["numpy"]) / np.asarray(twin.cpu["compiled"]))
    print(f"   => compiled is {ratio:.1f}x faster per decision (median of paired CPU ratios)")
    print("   target: <= 10 ms median")
    return problems


def compare_plans(problems: list[tuple]) -> None:
    """Section 2: the same seeded DE with the compiled objective and with the numpy one."""
    cfg = load_scenario("search").search.de  # type: ignore[union-attr]
    same, dj = 0, []
    for k, (pr, u_prev, guide) in enumerate(problems):
        res = {}
        for b in ("compiled", "numpy"):
            p = replace(pr, backend=b)
            res[b] = DeRhcPlanner(cfg, np.random.default_rng(k)).plan(p, u_prev, guide).u
        if np.array_equal(res["compiled"], res["numpy"]):
            same += 1
        else:
            ref = replace(pr, backend="numpy")
            j = [float(evaluate(ref, res[b].reshape(1, -1)).penalized_cost()[0]) for b in res]
            dj.append(j[1] - j[0])  # > 0: the compiled objective's plan scores better
    print(
        f"2. plans with the compiled vs the numpy objective, same seeds: "
        f"{same}/{len(problems)} identical"
    )
    if dj:
        d = np.asarray(dj)
        print(
            f"   differing plans: {len(d)}; -J(numpy plan) - -J(compiled plan), scored by the "
            f"numpy reference: mean {d.mean():+.2e}, min {d.min():+.2e}, max {d.max():+.2e}"
        )


def _seeds(
    problem: SearchProblem, u_prev: np.ndarray | None, guide: np.ndarray | None
) -> np.ndarray:
    n, p = problem.n_uav, problem.horizon
    rows = []
    if guide is not None:
        rows.append(repair(problem, guide))
    if u_prev is not None:
        rows.append(repair(problem, shift_plan(u_prev)))
    rows += [np.zeros((n, p)), np.ones((n, p)), -np.ones((n, p))]
    return np.stack([r.reshape(-1) for r in rows])


def compare_scipy(problems: list[tuple], budgets: list[int]) -> None:
    """Section 3: our DE vs scipy's on the same objectives and seeds, CPU time at equal quality."""
    cfg = load_scenario("search").search.de  # type: ignore[union-attr]
    ours_f, ours_t = [], []
    for k, (pr, u_prev, guide) in enumerate(problems):
        t = time.process_time()
        res = DeRhcPlanner(cfg, np.random.default_rng(k)).plan(pr, u_prev, guide)
        ours_t.append(time.process_time() - t)
        ours_f.append(float(penalized(pr)(res.u.reshape(1, -1))[0]))
    print(
        f"3. ours (block DE, {cfg.population} x {cfg.generations}, {cfg.strategy}): "
        f"mean objective {np.mean(ours_f):.4f}, median {1e3 * np.median(ours_t):.1f} ms CPU"
    )
    for maxiter in budgets:
        sp_f, sp_t = [], []
        for k, (pr, u_prev, guide) in enumerate(problems):
            n = pr.n_uav * pr.horizon
            fn = penalized(pr)
            rng = np.random.default_rng(1000 + k)
            init = np.concatenate([_seeds(pr, u_prev, guide), rng.uniform(-1, 1, (40, n))])[:40]
            t = time.process_time()
            res = differential_evolution(
                lambda x, fn=fn: fn(np.atleast_2d(x.T)),
                [(-1.0, 1.0)] * n,
                strategy="best1bin",
                maxiter=maxiter,
                popsize=2,
                init=init,
                tol=0.0,
                mutation=(0.4, 0.8),
                recombination=0.9,
                seed=k,
                polish=False,
                vectorized=True,
                updating="deferred",
            )
            sp_t.append(time.process_time() - t)
            sp_f.append(float(res.fun))
        ratio = np.median(sp_t) / np.median(ours_t)
        better = np.mean(sp_f) <= np.mean(ours_f) + 1e-9
        print(
            f"   scipy DE (40 x {maxiter}): mean objective {np.mean(sp_f):.4f}, "
            f"median {1e3 * np.median(sp_t):.1f} ms CPU ({ratio:.1f}x ours)"
            + ("  <- equal quality reached" if better else "")
        )
        if better:
            print(f"   => at equal quality our DE is {ratio:.1f}x faster than scipy's")
            return
    print("   => scipy did not reach our quality within the budgets tried")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--decisions-s", type=float, default=1200.0)
    ap.add_argument("--problems", type=int, default=12)
    ap.add_argument("--skip-scipy", action="store_true")
    ap.add_argument("--skip-mission", action="store_true")
    args = ap.parse_args()
    print(f"CPU: {cpu_model()}; {os.cpu_count()} cores; load average {os.getloadavg()[0]:.2f}")
    print(f"numpy {np.__version__}, numba {numba.__version__}")
    problems = side_by_side(args.decisions_s)
    compare_plans(problems)
    step = max(1, len(problems) // args.problems)
    if not args.skip_scipy:
        compare_scipy(problems[::step][: args.problems], [10, 20, 40, 80, 160])
    if not args.skip_mission:
        t = time.perf_counter()
        c = time.process_time()
        run = run_direct_search(load_scenario("search"), flight="3dof")
        print(
            f"4. whole 2-hour paper mission, direct engine, 3-DOF flight: "
            f"{time.perf_counter() - t:.1f} s wall, {time.process_time() - c:.1f} s CPU "
            f"(target <= 30 s); targets found {run.summary['targets_found']}, "
            f"violations {run.summary['threat_violations']}, "
            f"decision median {run.summary['decision_ms_median']:.1f} ms"
        )
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
