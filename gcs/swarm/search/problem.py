"""One decision's search problem and the evaluation of candidate plans (shared by both backends).

A candidate is, per UAV, p heading changes u in [-1, 1] scaled by dpsi_max = L / R_min. The
objective J and its errata are described in gcs/swarm/search/objective.py; the numpy reference
is objective_numpy.py, the compiled kernel objective_compiled.py.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from gcs.config.world import AreaConfig
from gcs.swarm.search.geometry import ForbiddenRaster, SwathStencil

Array = NDArray[np.float64]
Backend = Literal["compiled", "numpy"]

VIOLATION_PENALTY = 1.0e6


@dataclass(frozen=True)
class ObjectiveWeights:
    """The scalar weights of J (see SearchConfig for meanings and defaults)."""

    w3: float
    w4: float
    alpha_c: float
    r0: float
    turn_cost_s_per_rad: float
    footprint_diameter_m: float
    w_track: float = 0.0
    footprint_union: bool = True  # False: each UAV's own union, summed (6.43/6.44 as printed)


@dataclass(frozen=True)
class SearchProblem:
    """Everything one decision needs; built by the controller from the map, no ground truth.

    cell_value: (n_cells,) reward for a cell entering the union of footprints.
    hormone: (n_cells,) the H layer. terminal: (N, n_cells) value of ending a plan in a cell.
    Poses: (N, 2) positions, (N,) headings/speeds; step_m (N,) track-point spacing.
    ref_ne_m (N, p, 2) and ref_weight (N,): sweep reference points per UAV (guidance.py); a
    UAV with weight 0 has none. backend: which implementation of J scores candidates (the
    compiled kernel, or the numpy reference it is tested against).
    """

    area: AreaConfig
    cell_value: Array
    hormone: Array
    terminal: Array
    raster: ForbiddenRaster
    swath: SwathStencil
    pos_ne_m: Array
    heading_rad: Array
    speed_m_s: Array
    step_m: Array
    turn_radius_m: float
    horizon: int
    samples_per_step: int
    weights: ObjectiveWeights
    ref_ne_m: Array | None = None
    ref_weight: Array | None = None
    backend: Backend = "compiled"

    @property
    def n_uav(self) -> int:
        """Number of UAVs planned for."""
        return len(self.pos_ne_m)

    @property
    def dpsi_max_rad(self) -> Array:
        """Largest heading change per step for each UAV (L / R_min)."""
        return self.step_m / self.turn_radius_m


@dataclass(frozen=True)
class Evaluation:
    """J and its parts for a batch of candidates, shape (B,) each."""

    j: Array
    violations: Array
    reward: Array
    jc1: Array
    jc2: Array
    cost: Array
    terminal: Array
    tracking: Array
    j_uav: Array
    violations_uav: Array

    def row(self, k: int) -> Evaluation:
        """Candidate k alone, as a batch of one."""
        return Evaluation(**{f.name: getattr(self, f.name)[k : k + 1] for f in fields(self)})

    def penalized_cost(self) -> Array:
        """What the optimizers minimize: -J, plus a large penalty per violation."""
        return -self.j + VIOLATION_PENALTY * self.violations

    def penalized_cost_uav(self) -> Array:
        """The same split per UAV, (B, N): rows sum to penalized_cost()."""
        return -self.j_uav + VIOLATION_PENALTY * self.violations_uav


class UnionScratch:
    """Reusable tables for footprint unions (one per planner; not thread-shared).

    The numpy backend uses an owner table and cached index arrays; the compiled one a stamp per
    cell (a cell is in the current candidate's union when its stamp is the candidate's), so no
    table is ever cleared.
    """

    def __init__(self) -> None:
        self._owner = np.zeros(0, dtype=np.int32)
        self._index: dict[tuple[int, int, int], tuple[NDArray[np.int64], NDArray[np.int32]]] = {}
        self.stamps = np.zeros(0, dtype=np.int64)
        self.next_stamp = 1

    def stamp_table(self, size: int) -> NDArray[np.int64]:
        """An int64 stamp table of at least `size` entries, none holding a future stamp."""
        if self.stamps.size < size:
            self.stamps = np.zeros(size, dtype=np.int64)
            self.next_stamp = 1
        return self.stamps

    def table(self, size: int) -> NDArray[np.int32]:
        """An int32 table of at least `size` entries (contents arbitrary)."""
        if self._owner.size < size:
            self._owner = np.zeros(size, dtype=np.int32)
        return self._owner

    def index(self, b: int, m: int, n_keys: int) -> tuple[NDArray[np.int64], NDArray[np.int32]]:
        """Row offsets (b, 1) into the table and entry ids (b * m,), cached per shape."""
        key = (b, m, n_keys)
        out = self._index.get(key)
        if out is None:
            if len(self._index) > 64:  # shapes vary little; keep the cache bounded anyway
                self._index.clear()
            out = (np.arange(b, dtype=np.int64)[:, None] * n_keys, np.arange(b * m, dtype=np.int32))
            self._index[key] = out
        return out
