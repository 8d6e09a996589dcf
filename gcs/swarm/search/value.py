"""Cell rewards and value-to-go: what the receding horizon cannot see by itself.

- Coverage value: a never-observed searchable cell is worth 1 (times w_cov), plus w_edge times
  the fraction of its 8 neighbours already observed (or outside the searchable area), so
  eating the uncovered region from its edges is preferred and fewer slivers are left.
- Value-to-go: V(x) = max_b (R[b] - beta * |x - b|) over 4 km blocks b, R[b] the reward left
  in block b that the UAV may claim, beta the reward per metre of travel. Added at each plan's
  end point (guidance.py decides which reward each UAV claims), it points the horizon at
  reward it cannot reach within p steps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from gcs.config.world import AreaConfig

Array = NDArray[np.float64]

_BLOCK_CELLS = 8


def _shift(di: int, dj: int) -> tuple[slice, slice]:
    """The part of a grid that a shift by (di, dj) moves onto the grid."""
    return slice(max(di, 0), min(di, 0) or None), slice(max(dj, 0), min(dj, 0) or None)


def coverage_value(
    observed: NDArray[np.bool_], searchable: NDArray[np.bool_], area: AreaConfig, w_edge: float
) -> Array:
    """Per-cell coverage reward (in units of w_cov): 1 + w_edge * edge fraction if unobserved."""
    todo = (~observed & searchable).reshape(area.cells_x, area.cells_y)
    # neighbours not done, inside the map; outside counts as "done": an edge of the area is an
    # edge to sweep along (counts of 0/1 values: exact in any order)
    open_ = todo.astype(float)
    n_open = np.zeros_like(open_)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                n_open[_shift(di, dj)] += open_[_shift(-di, -dj)]
    edge = (8.0 - n_open) / 8.0
    return np.where(todo, 1.0 + w_edge * edge, 0.0).reshape(-1)


@dataclass(frozen=True)
class BlockGrid:
    """Coarse 8 x 8-cell (4 km) blocks: block sums, block distances, bilinear upsampling."""

    area: AreaConfig
    rows: int
    cols: int
    block_of_cell: NDArray[np.int64]
    centers_ne_m: Array
    dist_blocks_m: Array
    interp_idx: NDArray[np.int64]
    interp_w: Array

    @classmethod
    def build(cls, area: AreaConfig, block_cells: int = _BLOCK_CELLS) -> BlockGrid:
        """Blocks of block_cells x block_cells cells (the last row/column may be partial)."""
        rows = -(-area.cells_x // block_cells)
        cols = -(-area.cells_y // block_cells)
        i, j = np.divmod(np.arange(area.n_cells), area.cells_y)
        block_of_cell = (i // block_cells) * cols + (j // block_cells)
        bi, bj = np.divmod(np.arange(rows * cols), cols)
        size = block_cells * area.cell_size_m
        centers = np.stack([(bi + 0.5) * size, (bj + 0.5) * size], -1)
        dist = np.linalg.norm(centers[:, None, :] - centers[None, :, :], axis=-1)
        # bilinear weights from the 4 surrounding block centres to every cell centre
        fi = np.clip((i + 0.5) / block_cells - 0.5, 0.0, rows - 1.0)
        fj = np.clip((j + 0.5) / block_cells - 0.5, 0.0, cols - 1.0)
        i0 = np.minimum(np.floor(fi).astype(np.int64), max(rows - 2, 0))
        j0 = np.minimum(np.floor(fj).astype(np.int64), max(cols - 2, 0))
        ti, tj = fi - i0, fj - j0
        i1 = np.minimum(i0 + 1, rows - 1)
        j1 = np.minimum(j0 + 1, cols - 1)
        idx = np.stack([i0 * cols + j0, i0 * cols + j1, i1 * cols + j0, i1 * cols + j1], -1)
        wts = np.stack([(1 - ti) * (1 - tj), (1 - ti) * tj, ti * (1 - tj), ti * tj], -1)
        return cls(area, rows, cols, block_of_cell, centers, dist, idx, wts)

    @property
    def n_blocks(self) -> int:
        """Number of blocks."""
        return self.rows * self.cols

    def block_sums(self, values: Array) -> Array:
        """Sum of a per-cell array within each block."""
        out = np.bincount(self.block_of_cell, weights=values, minlength=self.n_blocks)
        return out.astype(float, copy=False)

    def value_to_go(self, block_reward: Array, beta_per_m: float) -> Array:
        """V = max_b (R[b] - beta |x - b|) on block centres, upsampled to cells: (K, n_cells).

        Rows of block_reward (K, n_blocks) are independent (one per UAV). Where a row has no
        reward left, V is 0 everywhere.
        """
        k = block_reward.shape[0]
        out = np.zeros((k, self.area.n_cells))
        for r in range(k):
            live = np.flatnonzero(block_reward[r] > 0.0)
            if len(live) == 0:
                continue
            v_blocks = np.max(
                block_reward[r, live][None, :] - beta_per_m * self.dist_blocks_m[:, live], axis=1
            )
            out[r] = np.sum(v_blocks[self.interp_idx] * self.interp_w, axis=1)
        return out


def assign_target_claims(uav_ne_m: Array, block_centers_ne_m: Array) -> NDArray[np.int64]:
    """Each block's prior-target reward is claimed by the nearest UAV (index per block)."""
    d = np.linalg.norm(block_centers_ne_m[:, None, :] - uav_ne_m[None, :, :], axis=-1)
    return np.argmin(d, axis=1)
