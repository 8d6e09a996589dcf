"""Control-step cost of every flocking optimizer at N = 10, 30, 100 UGVs, and pyswarms.

A realistic sequence of planning problems is recorded once per N: the heterogeneous scenario's
UGVs (random spawn at the scenario's density) flocking under the default optimizer in
lockstep, one problem per control period from the start (forming) into steady flight. Every
optimizer then solves the same problems in order, warm-starting from its own previous plan, as
it would in the loop. Printed per optimizer and N: median and p99 wall time per control step,
median CPU time, and the cost J it reaches (median over problems, and median ratio to the
default optimizer's J on the same problem; APF's plan is scored with the same J).

pyswarms (GlobalBestPSO, same 20 particles x 80 iterations, c1 = c2 = 0.5, w 1.2 -> 0.1,
velocity clamp 4, clipping at the bounds) minimizes the same objective on a subset of problems;
"ratio" is its wall time over the default optimizer's on those problems.

    python bench/flocking.py [--sizes 10 30 100] [--steps 40] [--pso-steps 8]
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from gcs.config import Scenario, load_scenario
from gcs.swarm.flocking.apf import ApfPlanner
from gcs.swarm.flocking.controller import FlockingController
from gcs.swarm.flocking.delay_buffers import UgvStatus
from gcs.swarm.flocking.leader import LeaderPath
from gcs.swarm.flocking.rhc import RhcPlanner, shift_plan
from vehicles_sim.dynamics import step_ugv

OPTIMIZERS = ("gradient", "memetic", "pso", "apf")


@dataclass(frozen=True)
class Problem:
    """One planning instant: UGV states and the time (the leader follows from the scenario)."""

    t_s: float
    pos: np.ndarray
    vel: np.ndarray


def scenario_for(n: int, base: Scenario) -> Scenario:
    """The base scenario with n UGVs spread at the same density, no UAVs."""
    spawn = base.ugv.spawn
    radius = getattr(spawn, "radius_m", 40.0) * math.sqrt(n / max(base.ugv.count, 1))
    data = base.model_dump()
    data["ugv"]["count"] = n
    data["ugv"]["spawn"]["radius_m"] = radius
    data["uav"]["count"] = 0
    data["uav"]["spawn"] = {"kind": "random"}
    return Scenario.model_validate(data)


def collect_problems(sc: Scenario, steps: int, seed: int) -> list[Problem]:
    """States at each control instant of a lockstep run under the default optimizer."""
    from gcs.engines.direct_flocking import initial_states

    cfg = sc.flocking
    assert cfg is not None
    ctl = FlockingController(cfg, sc.ugv, sc.uav, seed)
    pos, vel, _ = initial_states(sc, seed)
    ids = np.arange(len(pos))
    dt = 1.0 / sc.sim.physics_hz
    per = round(cfg.period_s / dt)
    out = []
    for k in range(steps):
        t = k * cfg.period_s
        out.append(Problem(t, pos.copy(), vel.copy()))
        plan = ctl.plan_ugvs(t, UgvStatus(ids, pos, vel, np.full(len(ids), t)))
        for _ in range(per):
            acc = plan.acc_ne_m_s2[:, 0]
            pos, vel = step_ugv(pos, vel, acc, dt, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s)
    return out


def run_optimizer(
    sc: Scenario, problems: list[Problem], optimizer: str, seed: int
) -> tuple[list[float], list[float], list[float]]:
    """Wall times (s), CPU times (s) and costs J for each problem, solved in sequence."""
    cfg = sc.flocking
    assert cfg is not None
    leader = LeaderPath.from_config(cfg.leader)
    scorer = RhcPlanner(cfg, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s, seed, "gradient")
    planner: RhcPlanner | ApfPlanner
    if optimizer == "apf":
        planner = ApfPlanner(cfg, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s)
    else:
        planner = RhcPlanner(cfg, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s, seed, optimizer)
    walls, cpus, costs = [], [], []
    prev = None
    for p in problems:

        def lead(t_rel: np.ndarray, t0: float = p.t_s) -> tuple[np.ndarray, np.ndarray]:
            return leader.state(t0 + np.asarray(t_rel))

        w0, c0 = time.perf_counter(), time.process_time()
        if isinstance(planner, ApfPlanner):
            res = planner.plan(p.pos, p.vel, lead)
        else:
            warm = None if prev is None else shift_plan(prev, 1)
            res = planner.plan(p.pos, p.vel, lead, warm_start=warm)
            prev = res.acc_ne_m_s2
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        cost = scorer.build_cost(p.pos, p.vel, lead)
        costs.append(float(cost.value(res.acc_ne_m_s2)))
    return walls, cpus, costs


def run_pyswarms(
    sc: Scenario, problems: list[Problem], seed: int
) -> tuple[list[float], list[float]]:
    """pyswarms GlobalBestPSO on the same objective: wall times and costs."""
    import pyswarms
    from pyswarms.backend.handlers import OptionsHandler

    logging.getLogger("pyswarms").setLevel(logging.ERROR)
    cfg = sc.flocking
    assert cfg is not None
    pcfg = cfg.pso

    class _ChapterInertia(OptionsHandler):
        def chapter_w(self, start_opts: dict, opt: str, **kwargs: int) -> float:
            frac = kwargs["iternow"] / max(kwargs["itermax"] - 1, 1)
            return pcfg.w_max - (pcfg.w_max - pcfg.w_min) * frac

    leader = LeaderPath.from_config(cfg.leader)
    planner = RhcPlanner(cfg, sc.ugv.accel_max_m_s2, sc.ugv.speed_max_m_s, seed, "gradient")
    np.random.seed(seed)  # pyswarms draws from numpy's global generator
    walls, costs = [], []
    for p in problems:

        def lead(t_rel: np.ndarray, t0: float = p.t_s) -> tuple[np.ndarray, np.ndarray]:
            return leader.state(t0 + np.asarray(t_rel))

        cost = planner.build_cost(p.pos, p.vel, lead)
        shape = cost.shape
        dim = int(np.prod(shape))
        a = sc.ugv.accel_max_m_s2
        w0 = time.perf_counter()
        opt = pyswarms.single.GlobalBestPSO(
            n_particles=pcfg.particles,
            dimensions=dim,
            options={"c1": pcfg.c1, "c2": pcfg.c2, "w": pcfg.w_max},
            bounds=(np.full(dim, -a), np.full(dim, a)),
            velocity_clamp=(-pcfg.velocity_max, pcfg.velocity_max),
            bh_strategy="nearest",
        )
        opt.oh = _ChapterInertia(strategy={"w": "chapter_w"})
        best, _ = opt.optimize(
            lambda x, c=cost, s=shape: c.value(x.reshape(-1, *s)),
            iters=pcfg.iterations + 1,
            verbose=False,
        )
        walls.append(time.perf_counter() - w0)
        costs.append(float(best))
    return walls, costs


def main() -> None:
    """Print the Markdown table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--scenario", default="heterogeneous")
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 30, 100])
    ap.add_argument("--steps", type=int, default=40, help="control steps recorded per N")
    ap.add_argument("--pso-steps", type=int, default=8, help="problems for pso/pyswarms")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    base = load_scenario(args.scenario)
    assert base.flocking is not None
    default = base.flocking.optimizer
    from bench.flocking_speed import cpu_model

    print(f"CPU: {cpu_model()}")
    print(
        f"default optimizer: {default}; {args.steps} control steps per N "
        f"(pso and pyswarms on every {max(1, args.steps // args.pso_steps)}th)\n"
    )
    print("| N | optimizer | median ms | p99 ms | CPU median ms | median J | J / J_default |")
    print("|---|---|---|---|---|---|---|")
    pyswarms_rows = []
    for n in args.sizes:
        sc = scenario_for(n, base)
        problems = collect_problems(sc, args.steps, args.seed)
        stride = max(1, args.steps // args.pso_steps)
        results = {}
        for name in OPTIMIZERS:
            subset = problems[::stride] if name == "pso" else problems
            results[name] = (subset, *run_optimizer(sc, subset, name, args.seed))
        _, dw, _, dcost = results[default]
        for name in OPTIMIZERS:
            subset, walls, cpus, costs = results[name]
            ref = dcost[::stride] if name == "pso" else dcost
            ratio = np.median(np.asarray(costs) / np.maximum(np.asarray(ref), 1e-12))
            print(
                f"| {n} | {name} | {1e3 * np.median(walls):.1f} | "
                f"{1e3 * np.percentile(walls, 99):.1f} | {1e3 * np.median(cpus):.1f} | "
                f"{np.median(costs):.4g} | {ratio:.3f} |"
            )
        sub = problems[::stride]
        ps_w, ps_c = run_pyswarms(sc, sub, args.seed)
        d_w = np.asarray(dw[::stride])
        d_c = np.asarray(dcost[::stride])
        pyswarms_rows.append(
            (
                n,
                np.median(ps_w),
                np.median(d_w),
                np.median(np.asarray(ps_w) / d_w),
                np.median(ps_c),
                np.median(d_c),
                np.mean(d_c <= ps_c),
            )
        )
    print(
        "\n| N | pyswarms median ms | default median ms | speed ratio | pyswarms median J | "
        "default median J | default J <= pyswarms J |"
    )
    print("|---|---|---|---|---|---|---|")
    for n, pw, dw_, r, pc, dc, frac in pyswarms_rows:
        print(
            f"| {n} | {1e3 * pw:.1f} | {1e3 * dw_:.1f} | {r:.0f}x | {pc:.4g} | {dc:.4g} | "
            f"{100 * frac:.0f}% |"
        )


if __name__ == "__main__":
    main()
