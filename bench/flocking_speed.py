"""How the flocking control step grows with N, and what the safety terms and the compiled
cost cost, measured side by side on the same planning problems in one process.

Problems: as bench/flocking.py (the paper scenario's density, one problem per control period
of a lockstep run under the default optimizer, from the spawn into steady flight). Printed:
1. step time vs N (default optimizer, compiled cost): median / p90 wall, median CPU, pairs in
   the cost, and the log-log slope of the median between successive N;
2. the compiled cost against the numpy reference (same plans to rounding): median wall each
   and the ratio, for N up to --reference-max;
3. the safety variants of the cost at each N (continuous barrier off, 2 and 5 samples per
   period): median step CPU time relative to the default;
4. the whole control step in the direct engine (controller bookkeeping, delay buffers and
   the plan) at --engine-sizes UGVs over --engine-duration s from the feasible spawn: median
   and p90 wall and CPU time.
Wall times on a shared machine are noisy; CPU times and the ratios (same problems, same
process, one after the other) are the numbers to compare.

    python bench/flocking_speed.py [--sizes 10 30 100 300 500] [--steps 30] [--plot out.png]
"""

from __future__ import annotations

import argparse
import math
import subprocess
import time

import numpy as np

from bench.flocking import Problem, collect_problems, scenario_for
from gcs.config import Scenario, load_scenario
from gcs.engines.direct_flocking import run_direct_flocking
from gcs.swarm.flocking.leader import LeaderPath
from gcs.swarm.flocking.rhc import RhcPlanner, shift_plan

VARIANTS: dict[str, dict[str, object]] = {
    "default": {},
    "sampled barrier (continuous off)": {"continuous_barrier": False},
    "2 samples / period": {"samples_per_step": 2},
    "5 samples / period": {"samples_per_step": 5},
}


def cpu_model() -> str:
    """`lscpu | grep 'Model name'`, as every bench prints it."""
    out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
    for line in out.splitlines():
        if line.startswith("Model name"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def with_flocking(sc: Scenario, **update: object) -> Scenario:
    """The scenario with [flocking] fields replaced."""
    assert sc.flocking is not None
    return sc.model_copy(update={"flocking": sc.flocking.model_copy(update=update)})


def solve_all(sc: Scenario, problems: list[Problem], seed: int) -> tuple[list, list, list]:
    """Wall and CPU seconds per problem and the pair count, solved in sequence (warm starts)."""
    cfg = sc.flocking
    assert cfg is not None
    leader = LeaderPath.from_config(cfg.leader)
    planner = RhcPlanner(cfg, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s, seed)
    walls, cpus, pairs = [], [], []
    prev = None
    for p in problems:

        def lead(t_rel: np.ndarray, t0: float = p.t_s) -> tuple[np.ndarray, np.ndarray]:
            return leader.state(t0 + np.asarray(t_rel))

        w0, c0 = time.perf_counter(), time.process_time()
        warm: np.ndarray | None = None if prev is None else shift_plan(prev, 1)
        res = planner.plan(p.pos, p.vel, lead, warm_start=warm)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        prev = res.acc_ne_m_s2
        pairs.append(len(planner.build_cost(p.pos, p.vel, lead).pairs))
    return walls, cpus, pairs


def engine_scenario(base: Scenario, n: int) -> Scenario:
    """The base scenario with n UGVs at the paper's density, no UAVs, in the direct engine."""
    radius = 40.0 * math.sqrt(n / 10)
    return load_scenario(
        base.name,
        ["uav.count=0", 'uav.spawn={ kind = "random" }', f"ugv.count={n}",
         f"ugv.spawn.radius_m={radius}"],
    )  # fmt: skip


def main() -> None:
    """Print the tables (and the log-log plot with --plot)."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--scenario", default="heterogeneous")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 30, 100, 300, 500])
    ap.add_argument("--steps", type=int, default=30, help="control steps recorded per N")
    ap.add_argument("--reference-max", type=int, default=100, help="largest N for numpy")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--plot", default=None, help="save a log-log plot of step time vs N")
    ap.add_argument("--engine-sizes", type=int, nargs="*", default=[500])
    ap.add_argument("--engine-duration", type=float, default=20.0)
    args = ap.parse_args()
    base = load_scenario(args.scenario)
    print(f"CPU: {cpu_model()}; {args.steps} control steps per N, default optimizer\n")
    rows, ref_rows, var_rows = [], [], []
    for n in args.sizes:
        sc = scenario_for(n, base)
        problems = collect_problems(sc, args.steps, args.seed)
        walls, cpus, pairs = solve_all(sc, problems, args.seed)
        rows.append((n, np.median(walls), np.percentile(walls, 90), np.median(cpus), pairs))
        base_cpu = np.median(cpus)
        for name, upd in VARIANTS.items():
            if upd:
                _, c, _ = solve_all(with_flocking(sc, **upd), problems, args.seed)
                var_rows.append((n, name, np.median(c) / base_cpu))
        if n <= args.reference_max:
            w_ref, c_ref, _ = solve_all(with_flocking(sc, cost_kernel="numpy"), problems, args.seed)
            w_fast, c_fast, _ = solve_all(sc, problems, args.seed)
            ref_rows.append((n, np.median(w_fast), np.median(w_ref), np.median(c_fast),
                             np.median(c_ref)))  # fmt: skip
    print("| N | median ms | p90 ms | CPU median ms | pairs (median) | CPU slope vs previous N |")
    print("|---|---|---|---|---|---|")
    for k, (n, med, p90, cpu, pairs) in enumerate(rows):
        slope = ""
        if k:
            slope = f"{math.log(cpu / rows[k - 1][3]) / math.log(n / rows[k - 1][0]):.2f}"
        print(f"| {n} | {1e3 * med:.2f} | {1e3 * p90:.2f} | {1e3 * cpu:.2f} | "
              f"{int(np.median(pairs))} | {slope} |")  # fmt: skip
    if len(rows) >= 2:
        log_n = np.log([r[0] for r in rows])
        fit_cpu = np.polyfit(log_n, np.log([r[3] for r in rows]), 1)[0]
        fit_wall = np.polyfit(log_n, np.log([r[1] for r in rows]), 1)[0]
        print(f"\nlog-log fit over all N: CPU time ~ N^{fit_cpu:.2f}, wall ~ N^{fit_wall:.2f}")
    print("\n| N | compiled median ms | numpy reference median ms | ratio (wall) | ratio (CPU) |")
    print("|---|---|---|---|---|")
    for n, wf, wr, cf, cr in ref_rows:
        print(f"| {n} | {1e3 * wf:.2f} | {1e3 * wr:.2f} | {wr / wf:.1f}x | {cr / cf:.1f}x |")
    print("\n| N | variant | step CPU time / default |")
    print("|---|---|---|")
    for n, name, ratio in var_rows:
        print(f"| {n} | {name} | {ratio:.2f} |")
    if args.engine_sizes:
        print("\n| N (direct engine) | wall median ms | wall p90 ms | CPU median ms | CPU p90 ms |")
        print("|---|---|---|---|---|")
    for n in args.engine_sizes:
        run = run_direct_flocking(engine_scenario(base, n), seed=args.seed,
                                  duration_s=args.engine_duration)  # fmt: skip
        wall = np.asarray(run.series["control_step_ms"])
        cpu = np.asarray(run.series["control_step_cpu_ms"])
        print(f"| {n} | {np.median(wall):.1f} | {np.percentile(wall, 90):.1f} | "
              f"{np.median(cpu):.1f} | {np.percentile(cpu, 90):.1f} |")  # fmt: skip
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 4))
        ns = [r[0] for r in rows]
        ax.loglog(ns, [1e3 * r[1] for r in rows], "o-", label="median wall")
        ax.loglog(ns, [1e3 * r[3] for r in rows], "s--", label="median CPU")
        ax.set_xlabel("UGVs N")
        ax.set_ylabel("control step (ms)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"\nplot: {args.plot}")


if __name__ == "__main__":
    main()
