"""Randomized search scenarios for comparisons: targets drawn from the prior.

informative: every target comes with prior information (a Gaussian blob over its initial
position, plus its speed, or its velocity) and its true start is drawn from that blob; the
motion mix follows Table 6.2 (2 static, 2 random tours, 1 deterministic per 5 targets).
uniform: the same motion mix, true starts uniform over the free area, and the control
center's prior is uniform (prior_p = targets / free cells, no blobs; certainty decays since
targets may move). Everything is drawn from one seed; threats, fleet and sensor are the base
scenario's.

A scenario asks for this with [world.randomize] (prior, targets); apply_randomization draws
from scenario.seed, so the simulator (truth) and the control center (prior), each loading the
same file and overrides, agree on the world, and every seed of a sweep is a new world.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from gcs.config.scenario import Scenario
from gcs.config.search import PriorBlob
from gcs.config.world import TargetConfig

_MOTIONS = ("static", "static", "random_tour", "deterministic", "random_tour")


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
) -> Scenario:
    """A copy of base with n_targets random targets and the matching prior."""
    if base.world is None or base.search is None:
        raise ValueError(f"scenario {base.name!r} needs [search] and [world] sections")
    if prior not in ("informative", "uniform"):
        raise ValueError(f"prior: expected 'informative' or 'uniform', got {prior!r}")
    rng = np.random.default_rng([seed, 6033])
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
            blobs.append(
                PriorBlob(
                    center_ne_m=(float(centre[0]), float(centre[1])),
                    sigma_m=sigma,
                    heading_deg=heading if motion == "deterministic" else None,
                    **shared,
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


def apply_randomization(scenario: Scenario) -> Scenario:
    """The scenario with its [world.randomize] drawn from its seed (unchanged without one).

    Idempotent: the draw depends only on the seed and the threats, never on earlier targets.
    """
    spec = scenario.world.randomize if scenario.world is not None else None
    if spec is None:
        return scenario
    return randomized_search_scenario(
        scenario, spec.prior, scenario.seed, spec.targets, rename=False
    )
