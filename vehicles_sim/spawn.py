"""Initial vehicle states from the scenario's spawn models (explicit, random disc, grid), seeded.

Both engines should start from these so a scenario means the same fleet everywhere.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.config.vehicles import ExplicitSpawn, GridSpawn, RandomSpawn

Spawn = ExplicitSpawn | RandomSpawn | GridSpawn


@dataclass(frozen=True, slots=True)
class SpawnStates:
    """(N, 3) NED positions, speeds (m/s), compass headings and flight-path angles (rad)."""

    pos_ned_m: np.ndarray
    speed_m_s: np.ndarray
    heading_rad: np.ndarray
    flight_path_rad: np.ndarray

    def velocity_ne_m_s(self) -> np.ndarray:
        """Horizontal velocity (rovers)."""
        return np.column_stack(
            [self.speed_m_s * np.cos(self.heading_rad), self.speed_m_s * np.sin(self.heading_rad)]
        )

    def uav_state(self) -> np.ndarray:
        """(N, 6) [v, gamma, chi, north, east, down] for the UAV model."""
        return np.column_stack(
            [self.speed_m_s, self.flight_path_rad, self.heading_rad, self.pos_ned_m]
        )


def _disc(spawn: RandomSpawn, count: int, rng: np.random.Generator) -> np.ndarray:
    centre = np.asarray(spawn.center_ned_m, dtype=float)
    pts: list[np.ndarray] = []
    for k in range(count):
        for _ in range(10_000):
            r = spawn.radius_m * math.sqrt(rng.random())
            a = rng.uniform(0.0, 2.0 * math.pi)
            p = centre + r * np.array([math.cos(a), math.sin(a)])
            if all(np.hypot(*(p - q)) >= spawn.min_separation_m for q in pts):
                pts.append(p)
                break
        else:
            raise ValueError(
                f"spawn: cannot place vehicle {k} with min_separation_m="
                f"{spawn.min_separation_m} in radius_m={spawn.radius_m}"
            )
    return np.array(pts).reshape(count, 2)


def spawn_seed(spawn_seed_value: int, run_seed: int) -> int:
    """The seed a random spawn is drawn with in a run: (spawn.seed, run seed) mixed.

    So Monte Carlo run seeds vary the start as well as the run's other streams; the simulator
    and the direct engine apply the same mix, so both engines start the same fleet.
    """
    ss = np.random.SeedSequence([int(spawn_seed_value) % 2**32, int(run_seed) % 2**32])
    return int(ss.generate_state(1)[0] & 0x7FFFFFFF)


def seeded(spawn: Spawn, run_seed: int) -> Spawn:
    """The spawn model a run with run_seed draws (random spawns get the mixed seed)."""
    if isinstance(spawn, RandomSpawn):
        return spawn.model_copy(update={"seed": spawn_seed(spawn.seed, run_seed)})
    return spawn


def initial_states(spawn: Spawn, count: int) -> SpawnStates:
    """The initial states of `count` vehicles under a spawn model."""
    if isinstance(spawn, ExplicitSpawn):
        states = spawn.states[:count]
        return SpawnStates(
            np.array([s.pos_ned_m for s in states], dtype=float).reshape(count, 3),
            np.array([s.speed_m_s for s in states], dtype=float),
            np.radians([s.heading_deg for s in states]).astype(float),
            np.radians([s.flight_path_deg for s in states]).astype(float),
        )
    if isinstance(spawn, RandomSpawn):
        rng = np.random.default_rng(spawn.seed)
        ne = _disc(spawn, count, rng)
        heading = rng.uniform(-math.pi, math.pi, count)
        speed = rng.uniform(
            spawn.speed_min_m_s, max(spawn.speed_max_m_s, spawn.speed_min_m_s), count
        )
        down = np.full((count, 1), -spawn.altitude_m)
        return SpawnStates(np.hstack([ne, down]), speed, heading, np.zeros(count))
    cols = max(1, math.ceil(math.sqrt(count)))
    rows = max(1, math.ceil(count / cols))
    k = np.arange(count)
    r, c = k // cols, k % cols
    north = spawn.center_ned_m[0] + (r - (rows - 1) / 2.0) * spawn.spacing_m
    east = spawn.center_ned_m[1] + (c - (cols - 1) / 2.0) * spawn.spacing_m
    pos = np.column_stack([north, east, np.full(count, -spawn.altitude_m)])
    return SpawnStates(
        pos,
        np.full(count, spawn.speed_m_s),
        np.full(count, math.radians(spawn.heading_deg)),
        np.zeros(count),
    )
