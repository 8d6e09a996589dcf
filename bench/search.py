"""Search (6.3) speed: DE-RHC decision time, DE against scipy at equal quality, whole mission.

1. Median DE-RHC decision time (SearchController.decide: map aging, problem, DE over all 4
   UAVs x p = 5 turns, plans) on the paper scenario's 100 x 100 map, wall and CPU time.
2. The same decision problems (recorded from that run) solved by our DE and by
   scipy.optimize.differential_evolution (vectorized=True, updating="deferred", the same
   -J + penalty objective, the same seeded initial individuals); scipy's budget is raised
   until its mean objective is at least as good as ours, and the CPU-time ratio printed.
3. Wall time of the whole 2-hour paper mission in the direct engine (3-DOF flight).

    python bench/search.py [--decisions-s 1200] [--problems 12] [--skip-mission]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.optimize import differential_evolution

import gcs.swarm.search.de_rhc as search_planner
from gcs.config import load_scenario
from gcs.engines.direct_search import run_direct_search
from gcs.swarm.search.de_rhc import DeRhcPlanner, repair, shift_plan
from gcs.swarm.search.objective import SearchProblem, penalized


def _record(duration_s: float) -> tuple[list[float], list[float], list[tuple]]:
    """Run the paper mission; per-decision wall/CPU ms and the decision problems seen."""
    problems: list[tuple] = []
    cpu_ms: list[float] = []
    orig = search_planner.DeRhcPlanner.plan

    def plan(self: DeRhcPlanner, problem: SearchProblem, u_prev=None, guide=None):  # type: ignore[no-untyped-def]
        problems.append((problem, u_prev, guide))
        return orig(self, problem, u_prev, guide)

    import gcs.swarm.search.controller as sc_mod

    orig_decide = sc_mod.SearchController.decide

    def decide(self, now_s, states):  # type: ignore[no-untyped-def]
        t = time.process_time()
        out = orig_decide(self, now_s, states)
        cpu_ms.append(1e3 * (time.process_time() - t))
        return out

    search_planner.DeRhcPlanner.plan = plan  # type: ignore[method-assign]
    sc_mod.SearchController.decide = decide  # type: ignore[method-assign]
    try:
        run = run_direct_search(load_scenario("search"), duration_s=duration_s, flight="kinematic")
    finally:
        search_planner.DeRhcPlanner.plan = orig  # type: ignore[method-assign]
        sc_mod.SearchController.decide = orig_decide  # type: ignore[method-assign]
    assert run.controller is not None
    return list(run.controller.decision_ms), cpu_ms, problems


def _seeds(problem: SearchProblem, u_prev, guide) -> np.ndarray:  # type: ignore[no-untyped-def]
    n, p = problem.n_uav, problem.horizon
    rows = []
    if guide is not None:
        rows.append(repair(problem, guide))
    if u_prev is not None:
        rows.append(repair(problem, shift_plan(u_prev)))
    rows += [np.zeros((n, p)), np.ones((n, p)), -np.ones((n, p))]
    return np.stack([r.reshape(-1) for r in rows])


def compare_scipy(problems: list[tuple], budgets: list[int]) -> None:
    """Our DE vs scipy's on the same objectives and seeds, CPU time at equal quality."""
    cfg = load_scenario("search").search.de  # type: ignore[union-attr]
    ours_f, ours_t = [], []
    for k, (pr, u_prev, guide) in enumerate(problems):
        t = time.process_time()
        res = DeRhcPlanner(cfg, np.random.default_rng(k)).plan(pr, u_prev, guide)
        ours_t.append(time.process_time() - t)
        ours_f.append(float(penalized(pr)(res.u.reshape(1, -1))[0]))
    print(
        f"  ours (block DE, {cfg.population} x {cfg.generations}, {cfg.strategy}): "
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
            f"  scipy DE (40 x {maxiter}): mean objective {np.mean(sp_f):.4f}, "
            f"median {1e3 * np.median(sp_t):.1f} ms CPU ({ratio:.1f}x ours)"
            + ("  <- equal quality reached" if better else "")
        )
        if better:
            print(f"  => at equal quality our DE is {ratio:.1f}x faster than scipy's")
            return
    print("  => scipy did not reach our quality within the budgets tried")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--decisions-s", type=float, default=1200.0)
    ap.add_argument("--problems", type=int, default=12)
    ap.add_argument("--skip-mission", action="store_true")
    args = ap.parse_args()
    print(f"load average: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    wall_ms, cpu_ms, problems = _record(args.decisions_s)
    print(
        f"1. DE-RHC decision, 4 UAVs, p = 5, 100 x 100 map ({len(wall_ms)} decisions): "
        f"median {np.median(wall_ms):.1f} ms wall, {np.median(cpu_ms):.1f} ms CPU "
        f"(p90 {np.percentile(wall_ms, 90):.1f} ms wall); target <= 20 ms"
    )
    step = max(1, len(problems) // args.problems)
    print(f"2. DE vs scipy.optimize.differential_evolution on {len(problems[::step])} decisions:")
    compare_scipy(problems[::step][: args.problems], [10, 20, 40, 80, 160])
    if not args.skip_mission:
        t = time.perf_counter()
        c = time.process_time()
        run = run_direct_search(load_scenario("search"), flight="3dof")
        print(
            f"3. whole 2-hour paper mission, direct engine, 3-DOF flight: "
            f"{time.perf_counter() - t:.1f} s wall, {time.process_time() - c:.1f} s CPU "
            f"(target <= 30 s); targets found {run.summary['targets_found']}, "
            f"violations {run.summary['threat_violations']}, "
            f"decision median {run.summary['decision_ms_median']:.1f} ms"
        )


if __name__ == "__main__":
    main()
