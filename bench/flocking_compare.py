"""Side-by-side flocking comparisons in the direct engine, as Markdown tables for the README.

1. Controllers (paper scenario, UGVs only, straight leader): RHC with the default optimizer,
   the chapter's literal PSO, memetic PSO, and the APF baseline at a 0.1 s and at the RHC's
   1 s control period (gains as configured / given below).
2. Network delays 0, 1T, 2T, 3T (every direction), delay compensation on and off.
3. Safety ablations of the default RHC: cost samples per period 1/2/5, the continuous-time
   barrier off (sampled barrier), the centroid pull off, the previous barrier/penalty weights.

Seeds: the knobs were tuned on TUNING_SEEDS only; the README reports EVALUATION_SEEDS
(`--seed-set`, default evaluation; `--seeds N` takes the first N of the set).

Per row: runs that converged; the median convergence time over ALL runs with a run that never
converged counted at the horizon (censored), with a 95% bootstrap interval; the median over
the converged runs; the closest UGV pair over the whole run (simulated truth at every
physics step, the separation monitor) as its minimum over runs and the number of runs that
went inside 0.5 d; means with 95% t-intervals over all runs of the steady-state (last 30 s)
leader-following error (centroid to leader), neighbour-distance error, velocity mismatch;
the minimum pair distance after convergence (last 30 s where a run never converged) and the
control-step time.

    python bench/flocking_compare.py [--seeds 20] [--duration 80] [--jobs 1] [--only safety]
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from bench.flocking_speed import cpu_model

T_975 = {
    1: 12.706,
    2: 4.303,
    3: 3.182,
    4: 2.776,
    5: 2.571,
    6: 2.447,
    7: 2.365,
    8: 2.306,
    9: 2.262,
    10: 2.228,
    12: 2.179,
    15: 2.131,
    19: 2.093,
    20: 2.086,
    24: 2.064,
    29: 2.045,
    39: 2.023,
}
BASE = ["uav.count=0", 'uav.spawn={ kind = "random" }', "flocking.leader.legs=[]"]
APF_FAST = [
    "flocking.optimizer=apf",
    "flocking.period_s=0.1",
    "flocking.horizon_s=0.3",
    "flocking.control_horizon_s=0.1",
]
# The best APF gains found at the RHC's own 1 s period (none converged; README).
APF_SLOW = [
    "flocking.optimizer=apf",
    "flocking.apf.potential_gain=0.01",
    "flocking.apf.c1=1.0",
    "flocking.apf.c2=0.5",
    "flocking.apf.consensus_gain=0.1",
    "flocking.apf.barrier_gain=10.0",
]
# The split: knobs (weights, spawn rule, barrier) were chosen on TUNING_SEEDS; the README's
# numbers are over EVALUATION_SEEDS, which no choice looked at.
TUNING_SEEDS = tuple(range(0, 20))
EVALUATION_SEEDS = tuple(range(100, 120))
SAFETY = {
    "default (1 sample / period, continuous barrier)": [],
    "2 samples / period": ["flocking.samples_per_step=2"],
    "5 samples / period": ["flocking.samples_per_step=5"],
    "continuous barrier off (sampled)": ["flocking.continuous_barrier=false"],
    "centroid pull off": ["flocking.follow_centroid_weight=0"],
    "previous weights (barrier 1e3, accel penalty 10)": [
        "flocking.barrier_weight=1000",
        "flocking.accel_penalty_weight=10",
    ],
}
CONTROLLERS = {
    "RHC, default optimizer": [],
    "RHC, literal PSO (20 x 80)": ["flocking.optimizer=pso"],
    "RHC, memetic PSO": ["flocking.optimizer=memetic"],
    "APF, 0.1 s period": APF_FAST,
    "APF, 1 s period": APF_SLOW,
}


@dataclass(frozen=True)
class Outcome:
    """The numbers of one run."""

    converged_s: float | None
    horizon_s: float
    min_pair_all_m: float
    follow_m: float
    neighbor_m: float
    mismatch_m_s: float
    min_pair_m: float
    step_ms: float


def run_one(args: tuple[str, list[str], int, float]) -> Outcome:
    """One direct-engine run (module-level so worker processes can run it)."""
    from gcs.config import load_scenario
    from gcs.engines.direct_flocking import run_direct_flocking

    scenario, overrides, seed, duration = args
    sc = load_scenario(scenario, [*BASE, *overrides])
    run = run_direct_flocking(sc, seed=seed, duration_s=duration)
    s, ser = run.summary, run.series
    t = np.asarray(ser["t_s"])
    dmin = np.asarray(ser["min_ugv_pair_distance_m"], dtype=float)
    ct = s["convergence_time_s"]
    after = t >= (ct if ct is not None else t[-1] - 30.0)
    return Outcome(
        converged_s=ct,
        horizon_s=float(t[-1]),
        min_pair_all_m=_num(s.get("safety_ugv_min_distance_m")),
        follow_m=_num(s["leader_following_error_m"]),
        neighbor_m=_num(s["mean_neighbor_distance_error_m"]),
        mismatch_m_s=_num(s["velocity_mismatch_m_s"]),
        min_pair_m=float(np.min(dmin[after])),
        step_ms=_num(s["control_step_ms_median"]),
    )


def _num(v: float | None) -> float:
    return float("nan") if v is None else float(v)


def mean_ci(x: list[float]) -> str:
    """mean +- half-width of a 95% t-interval."""
    a = np.asarray([v for v in x if np.isfinite(v)], dtype=float)
    if len(a) == 0:
        return "n/a"
    if len(a) == 1:
        return f"{a[0]:.2f}"
    dof = len(a) - 1
    t = T_975.get(dof) or T_975[max(k for k in T_975 if k <= dof)]
    return f"{a.mean():.2f} ± {t * a.std(ddof=1) / math.sqrt(len(a)):.2f}"


def median_ci(x: list[float], seed: int = 0) -> str:
    """median [95% bootstrap percentile interval]."""
    a = np.asarray(x, dtype=float)
    if len(a) == 0:
        return "never"
    rng = np.random.default_rng(seed)
    boots = np.median(rng.choice(a, size=(4000, len(a)), replace=True), axis=1)
    lo, hi = np.percentile(boots, [2.5, 97.5])
    return f"{np.median(a):.1f} [{lo:.1f}, {hi:.1f}]"


def table(rows: dict[str, list[Outcome]], first_col: str, d_m: float = 15.0) -> str:
    """Markdown for one comparison."""
    head = (
        f"| {first_col} | converged | convergence s, all runs (censored) | converged runs s | "
        "closest pair, whole run m | runs inside 0.5 d | following error m | "
        "neighbour error m | velocity mismatch m/s | min pair after convergence m | step ms |"
    )
    out = [head, "|" + "---|" * 11]
    for name, res in rows.items():
        conv = [r.converged_s for r in res if r.converged_s is not None]
        censored = [r.horizon_s if r.converged_s is None else r.converged_s for r in res]
        inside = sum(r.min_pair_all_m < 0.5 * d_m for r in res)
        out.append(
            f"| {name} | {len(conv)}/{len(res)} | {median_ci(censored)} | {median_ci(conv)} | "
            f"{min(r.min_pair_all_m for r in res):.2f} | {inside} | "
            f"{mean_ci([r.follow_m for r in res])} | {mean_ci([r.neighbor_m for r in res])} | "
            f"{mean_ci([r.mismatch_m_s for r in res])} | "
            f"{min(r.min_pair_m for r in res):.2f} | {mean_ci([r.step_ms for r in res])} |"
        )
    return "\n".join(out)


def sweep(configs: dict[str, list[str]], args: argparse.Namespace) -> dict[str, list[Outcome]]:
    """Run every config over every seed."""
    seeds = (TUNING_SEEDS if args.seed_set == "tuning" else EVALUATION_SEEDS)[: args.seeds]
    jobs = [
        (name, (args.scenario, ov, seed, args.duration))
        for name, ov in configs.items()
        for seed in seeds
    ]
    if args.jobs > 1:
        with ProcessPoolExecutor(args.jobs) as pool:
            results = list(pool.map(run_one, [j[1] for j in jobs]))
    else:
        results = [run_one(j[1]) for j in jobs]
    out: dict[str, list[Outcome]] = {name: [] for name in configs}
    for (name, _), res in zip(jobs, results, strict=True):
        out[name].append(res)
    return out


def main() -> None:
    """Print both tables."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--scenario", default="heterogeneous")
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--duration", type=float, default=80.0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--only", choices=["controllers", "delays", "safety"], default=None)
    ap.add_argument("--seed-set", choices=["tuning", "evaluation"], default="evaluation")
    args = ap.parse_args()
    seeds = TUNING_SEEDS if args.seed_set == "tuning" else EVALUATION_SEEDS
    print(f"CPU: {cpu_model()}")
    print(
        f"{min(args.seeds, len(seeds))} {args.seed_set} seeds from {seeds[0]}, "
        f"{args.duration:.0f} s runs, UGVs only, straight leader\n"
    )
    if args.only in (None, "safety"):
        print("### Safety ablations of the default RHC\n")
        print(table(sweep(SAFETY, args), "cost"))
        print()
    if args.only == "safety":
        return
    if args.only != "delays":
        print("### RHC vs APF\n")
        print(table(sweep(CONTROLLERS, args), "controller"))
        print()
    if args.only != "controllers":
        delays = {}
        for d in (0, 1, 2, 3):
            for comp in (True, False):
                name = f"{d}T, compensation {'on' if comp else 'off'}"
                delays[name] = [
                    f"network.delay_s={float(d)}",
                    f"flocking.delay_compensation={'true' if comp else 'false'}",
                ]
        print("### Network delay (every direction) and compensation\n")
        print(table(sweep(delays, args), "delay"))


if __name__ == "__main__":
    main()
