"""Initial vehicle states from the scenario's spawn models (explicit, random disc, grid), seeded.

Both engines should start from these so a scenario means the same fleet everywhere.

The feasible random spawn (`braking_accel_m_s2` set, gcs/config/vehicles.py): vehicles are
placed one by one, each from a seeded batch of candidate states (position, heading, speed),
taking the first candidate that keeps every pair with the vehicles already placed at least
`min_separation_m` apart while all of them brake to a stop along their headings, checked
exactly (each pair's relative motion is two quadratic pieces: gcs/swarm/closest_approach.py).
"All brake" is then one collision-free evolution from the start. A request the disc cannot
hold fails at once (random_spawn_capacity), one that sampling cannot satisfy after a bounded
number of candidates fails with the fields to change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gcs.config.vehicles import ExplicitSpawn, GridSpawn, RandomSpawn, random_spawn_capacity
from gcs.swarm.closest_approach import closest_approach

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


_BATCH = 32
_BATCHES_PER_VEHICLE = 32


def _capacity_check(spawn: RandomSpawn, count: int) -> None:
    cap = random_spawn_capacity(spawn.radius_m, spawn.min_separation_m)
    if cap is not None and count > cap:
        raise ValueError(
            f"spawn: count = {count} vehicles do not fit radius_m = {spawn.radius_m} with "
            f"min_separation_m = {spawn.min_separation_m}: random placement holds at most {cap}"
        )


def braking_separation_sq(
    pos: np.ndarray, vel: np.ndarray, other_pos: np.ndarray, other_vel: np.ndarray, a: float
) -> np.ndarray:
    """Squared closest distance of pairs (..., 2) of vehicles while both brake to a stop
    along their headings at a (m/s^2): two quadratic pieces, until the first stops and after."""
    speed = np.hypot(vel[..., 0], vel[..., 1])
    other = np.hypot(other_vel[..., 0], other_vel[..., 1])
    unit = vel / np.maximum(speed, 1e-300)[..., None]
    other_unit = other_vel / np.maximum(other, 1e-300)[..., None]
    t_self, t_other = speed / a, other / a
    t1 = np.minimum(t_self, t_other)
    r0 = pos - other_pos
    v0 = vel - other_vel
    a1 = -a * (unit - other_unit)
    m1, _ = closest_approach(r0, v0, a1, t1)
    r1 = r0 + v0 * t1[..., None] + 0.5 * a1 * (t1 * t1)[..., None]
    v1 = v0 + a1 * t1[..., None]
    a2 = np.where((t_self > t_other)[..., None], -a * unit, a * other_unit)
    m2, _ = closest_approach(r1, v1, a2, np.abs(t_self - t_other))
    return np.minimum(m1, m2)


def _feasible_disc(
    spawn: RandomSpawn, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions (N, 2), headings and speeds satisfying the braking rule (module docstring)."""
    assert spawn.braking_accel_m_s2 is not None
    a = spawn.braking_accel_m_s2
    sep = spawn.min_separation_m
    centre = np.asarray(spawn.center_ned_m, dtype=float)
    lo = spawn.speed_min_m_s
    hi = max(spawn.speed_max_m_s, lo)
    pos = np.zeros((count, 2))
    vel = np.zeros((count, 2))
    heading = np.zeros(count)
    speed = np.zeros(count)
    # placed vehicles by grid cell: beyond `cell` no pair can break the rule
    cell = sep + hi * hi / a + 1e-9
    grid: dict[tuple[int, int], list[int]] = {}
    for k in range(count):
        for _ in range(_BATCHES_PER_VEHICLE):
            r = spawn.radius_m * np.sqrt(rng.random(_BATCH))
            ang = rng.uniform(0.0, 2.0 * math.pi, _BATCH)
            cand = centre + r[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
            hdg = rng.uniform(-math.pi, math.pi, _BATCH)
            spd = rng.uniform(lo, hi, _BATCH)
            cvel = spd[:, None] * np.column_stack([np.cos(hdg), np.sin(hdg)])
            cells = {(int(x), int(y)) for x, y in np.floor(cand / cell).astype(np.int64)}
            near = sorted(
                {
                    q
                    for cx, cy in cells
                    for dx in (-1, 0, 1)
                    for dy in (-1, 0, 1)
                    for q in grid.get((cx + dx, cy + dy), ())
                }
            )
            dist = np.linalg.norm(cand[:, None, :] - pos[None, near], axis=-1)  # (B, K)
            bad = dist < sep
            # each vehicle travels at most v^2 / 2a while braking: farther pairs are fine
            unsure = ~bad & (dist < sep + (spd[:, None] ** 2 + speed[None, near] ** 2) / (2 * a))
            # the first candidate that is safe without the exact check bounds the search
            trivial = np.flatnonzero(~bad.any(axis=1) & ~unsure.any(axis=1))
            last = int(trivial[0]) if len(trivial) else _BATCH - 1
            unsure[last + 1 :] = False
            b_idx, c_idx = np.nonzero(unsure)
            if len(b_idx):
                q_idx = np.asarray(near, dtype=np.int64)[c_idx]
                m = braking_separation_sq(cand[b_idx], cvel[b_idx], pos[q_idx], vel[q_idx], a)
                bad[b_idx, c_idx] = m < sep * sep
            ok = np.flatnonzero(~bad.any(axis=1))
            if len(ok):
                b = int(ok[0])
                pos[k], vel[k], heading[k], speed[k] = cand[b], cvel[b], hdg[b], spd[b]
                key = (math.floor(pos[k, 0] / cell), math.floor(pos[k, 1] / cell))
                grid.setdefault(key, []).append(k)
                break
        else:
            raise ValueError(
                f"spawn: placed {k} of {count} vehicles in radius_m = {spawn.radius_m} with "
                f"min_separation_m = {sep} and speeds up to {hi} m/s braking at "
                f"braking_accel_m_s2 = {a}: enlarge radius_m or lower speed_max_m_s"
            )
    return pos, heading, speed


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
        _capacity_check(spawn, count)
        rng = np.random.default_rng(spawn.seed)
        if spawn.braking_accel_m_s2 is not None:
            ne, hdg, spd = _feasible_disc(spawn, count, rng)
            down = np.full((count, 1), -spawn.altitude_m)
            return SpawnStates(np.hstack([ne, down]), spd, hdg, np.zeros(count))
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
