"""Randomized scenarios for comparisons: search targets drawn from the prior, UAV spawns.

informative: every target comes with prior information (a Gaussian blob over its initial
position, plus its speed, or its velocity) and its true start is drawn from that blob; the
motion mix follows Table 6.2 (2 static, 2 random tours, 1 deterministic per 5 targets).
uniform: the same motion mix, true starts uniform over the free area, and the control
center's prior is uniform (prior_p = targets / free cells, no blobs; certainty decays since
targets may move). Everything is drawn from one seed; threats, fleet and sensor are the base
scenario's.

Misspecified informative priors (robustness): prior_offset_sigma = k hands the control
center a blob centred exactly k sigma from the target's true start (random direction); the
first wrong_motion targets get the wrong motion model (static <-> random tour at 2 m/s,
deterministic with the heading reversed); the last unannounced targets get no blob at all.

A scenario asks for this with [world.randomize] (prior, targets, ...) and, for the UAVs'
initial states, [uav.randomize] (gcs.config.vehicles.UavRandomize: drawn into an explicit
spawn). apply_randomization draws from scenario.seed, so the simulator (truth) and the control
center (prior), each loading the same file and overrides, agree on the world, and every seed
of a sweep is a new world.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from gcs.config.scenario import Scenario
from gcs.config.search import PriorBlob
from gcs.config.vehicles import ExplicitSpawn, ExplicitState, GridSpawn, RandomSpawn
from gcs.config.world import TargetConfig

_MOTIONS = ("static", "static", "random_tour", "deterministic", "random_tour")
WRONG_TOUR_SPEED_M_S = 2.0


def _free_cells(scenario: Scenario) -> np.ndarray:
    assert scenario.world is not None
    area = scenario.world.area
    centers = area.cell_centers_ne_m()
    free = np.ones(area.n_cells, dtype=bool)
    for zone in scenario.world.threats:
        if zone.kind in ("no_fly", "mountain"):
            free &= ~zone.contains(centers)
    return free


def _blocked(scenario: Scenario, pos: np.ndarray) -> bool:
    assert scenario.world is not None
    area = scenario.world.area
    size = np.asarray(area.size_ned_m)
    if np.any(pos < 0.0) or np.any(pos >= size):
        return True
    return any(
        bool(z.contains(pos[None])[0])
        for z in scenario.world.threats
        if z.kind in ("no_fly", "mountain")
    )


def randomized_search_scenario(
    base: Scenario,
    prior: Literal["informative", "uniform"],
    seed: int,
    n_targets: int = 5,
    rename: bool = True,
    offset_sigma: float | None = None,
    wrong_motion: int = 0,
    unannounced: int = 0,
) -> Scenario:
    """A copy of base with n_targets random targets and the matching (or misspecified) prior."""
    if base.world is None or base.search is None:
        raise ValueError(f"scenario {base.name!r} needs [search] and [world] sections")
    if prior not in ("informative", "uniform"):
        raise ValueError(f"prior: expected 'informative' or 'uniform', got {prior!r}")
    rng = np.random.default_rng([seed, 6033])
    miss_rng = np.random.default_rng([seed, 6034])  # its own stream: the truth never changes
    area = base.world.area
    free = np.flatnonzero(_free_cells(base))
    centers = area.cell_centers_ne_m(free)
    targets: list[TargetConfig] = []
    blobs: list[PriorBlob] = []
    for k in range(n_targets):
        motion = _MOTIONS[k % len(_MOTIONS)]
        speed = float(rng.uniform(1.0, 3.0)) if motion != "static" else 0.0
        heading = float(rng.uniform(0.0, 360.0))
        leg = float(rng.uniform(600.0, 1200.0))
        centre = centers[rng.integers(len(centers))] + rng.uniform(-250.0, 250.0, 2)
        # what the truth and its prior share (the prior knows the motion model and speed)
        shared: dict[str, Any] = {
            "id": f"T{k + 1}",
            "motion": motion,
            "speed_m_s": speed,
            "mean_leg_s": leg,
        }
        if prior == "informative":
            sigma = float(
                rng.uniform(300.0, 1500.0) if motion == "static" else rng.uniform(500, 2000)
            )
            for _ in range(1000):
                pos = rng.normal(centre, sigma)
                if not _blocked(base, pos):
                    break
            else:
                pos = centre
            given = (
                centre
                if offset_sigma is None
                else _offset(base, pos, offset_sigma * sigma, miss_rng)
            )
            belief = dict(shared)
            belief_heading = heading if motion == "deterministic" else None
            if k < wrong_motion:
                belief, belief_heading = _wrong_motion(shared, heading)
            if k < n_targets - unannounced:
                blobs.append(
                    PriorBlob(
                        center_ne_m=(float(given[0]), float(given[1])),
                        sigma_m=sigma,
                        heading_deg=belief_heading,
                        **belief,
                    )
                )
        else:
            pos = centre
        targets.append(
            TargetConfig(pos_ne_m=(float(pos[0]), float(pos[1])), heading_deg=heading, **shared)
        )
    if prior == "informative":
        search = base.search.model_copy(
            update={"prior": blobs, "prior_p": 1e-5, "certainty_decay_s": None}
        )
    else:
        search = base.search.model_copy(
            update={"prior": [], "prior_p": n_targets / len(free), "certainty_decay_s": 3600.0}
        )
    world = base.world.model_copy(update={"targets": targets})
    name = f"{base.name}-{prior}-{seed}" if rename else base.name
    return base.model_copy(update={"world": world, "search": search, "name": name})


def _offset(base: Scenario, pos: np.ndarray, dist_m: float, rng: np.random.Generator) -> np.ndarray:
    """A point dist_m from pos in a random direction, inside the area if any direction is."""
    assert base.world is not None
    size = np.asarray(base.world.area.size_ned_m)
    cand = pos
    for _ in range(100):
        a = rng.uniform(0.0, 2.0 * np.pi)
        cand = pos + dist_m * np.array([np.cos(a), np.sin(a)])
        if np.all(cand >= 0.0) and np.all(cand < size):
            break
    return cand


def _wrong_motion(
    shared: dict[str, Any], heading_deg: float
) -> tuple[dict[str, Any], float | None]:
    """The prior's motion model for a target whose true one is shared["motion"]: wrong."""
    out = dict(shared)
    if shared["motion"] == "static":
        out.update(motion="random_tour", speed_m_s=WRONG_TOUR_SPEED_M_S)
        return out, None
    if shared["motion"] == "random_tour":
        out.update(motion="static", speed_m_s=0.0)
        return out, None
    return out, (heading_deg + 180.0) % 360.0


def _ugv_centre(scenario: Scenario) -> tuple[float, float]:
    spawn = scenario.ugv.spawn
    if isinstance(spawn, (RandomSpawn, GridSpawn)):
        return spawn.center_ned_m
    if isinstance(spawn, ExplicitSpawn) and spawn.states:
        pos = np.array([s.pos_ned_m[:2] for s in spawn.states], dtype=float)
        return float(pos[:, 0].mean()), float(pos[:, 1].mean())
    return 0.0, 0.0


def _separated(angles_deg: list[float], a: float, min_deg: float) -> bool:
    return all(abs((a - b + 180.0) % 360.0 - 180.0) >= min_deg for b in angles_deg)


def randomized_uav_spawn(scenario: Scenario) -> Scenario:
    """The scenario with its UAV initial states drawn from its seed ([uav.randomize])."""
    r = scenario.uav.randomize
    if r is None or scenario.uav.count == 0 or scenario.seed == r.paper_seed:
        return scenario
    rng = np.random.default_rng([scenario.seed, 7211])
    centre = np.asarray(r.center_ned_m or _ugv_centre(scenario), dtype=float)
    states: list[ExplicitState] = []
    placed: list[np.ndarray] = []
    alts: list[float] = []
    headings: list[float] = []
    for k in range(scenario.uav.count):
        for _ in range(10_000):
            dist = float(rng.uniform(*r.distance_m))
            bearing = float(rng.uniform(0.0, 2.0 * np.pi))
            ne = centre + dist * np.array([np.cos(bearing), np.sin(bearing)])
            alt = float(rng.uniform(*r.altitude_m))
            heading = float(rng.uniform(0.0, 360.0))
            if (
                all(np.hypot(*(ne - q)) >= r.min_separation_m for q in placed)
                and all(abs(alt - b) >= r.min_altitude_separation_m for b in alts)
                and _separated(headings, heading, r.min_heading_separation_deg)
            ):
                break
        else:
            raise ValueError(
                f"uav.randomize: cannot place UAV {k} with the separations asked for "
                f"({r.min_separation_m} m, {r.min_altitude_separation_m} m, "
                f"{r.min_heading_separation_deg} deg)"
            )
        placed.append(ne)
        alts.append(alt)
        headings.append(heading)
        states.append(
            ExplicitState(
                pos_ned_m=(float(ne[0]), float(ne[1]), -alt),
                speed_m_s=float(rng.uniform(*r.speed_m_s)),
                heading_deg=heading,
            )
        )
    uav = scenario.uav.model_copy(update={"spawn": ExplicitSpawn(states=states)})
    return scenario.model_copy(update={"uav": uav})


def apply_randomization(scenario: Scenario) -> Scenario:
    """The scenario with its [world.randomize] and [uav.randomize] drawn from its seed
    (unchanged without them).

    Idempotent: the draw depends only on the seed, the threats and the UGV spawn centre,
    never on earlier targets or UAV states.
    """
    scenario = randomized_uav_spawn(scenario)
    spec = scenario.world.randomize if scenario.world is not None else None
    if spec is None:
        return scenario
    return randomized_search_scenario(
        scenario,
        spec.prior,
        scenario.seed,
        spec.targets,
        rename=False,
        offset_sigma=spec.prior_offset_sigma,
        wrong_motion=spec.wrong_motion,
        unannounced=spec.unannounced,
    )
