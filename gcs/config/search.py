"""Section 6.3 mission parameters: extended search map, hormones, DE-based RHC, baselines."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from gcs.config.base import StrictModel


class PriorBlob(StrictModel):
    """Prior target information: a Gaussian bump of probability mass around a point."""

    center_ne_m: tuple[float, float]
    sigma_m: float = Field(gt=0.0)
    weight: float = Field(1.0, gt=0.0)


class DeConfig(StrictModel):
    """Differential evolution (DE/rand/1/bin) budget."""

    population: int = Field(30, ge=4)
    generations: int = Field(40, ge=1)
    f: float = Field(0.6, gt=0.0, le=2.0)
    cr: float = Field(0.9, ge=0.0, le=1.0)


class HormoneConfig(StrictModel):
    """Digital hormones (6.39, 6.40); sigma < rho for Turing stability."""

    a_activator: float = 1.0
    a_inhibitor: float = 1.2
    sigma_cells: float = Field(1.5, gt=0.0)
    rho_cells: float = Field(3.0, gt=0.0)
    tau_h: float = Field(0.9, ge=0.0, le=1.0)


class SearchConfig(StrictModel):
    """DE-RHC search (6.41-6.49) and the baselines that run on the same world."""

    planner: Literal["de", "lawnmower", "greedy", "random"] = "de"
    decision_period_s: float = Field(20.0, gt=0.0)
    horizon_points: int = Field(5, ge=1)
    w1: float = 1.0
    w2: float = 1.0
    w3: float = 0.5
    w4: float = 0.1
    alpha_c: float = 1.0
    r0: float = Field(1.0, gt=0.0)
    prior_p: float = Field(0.0005, ge=0.0, lt=1.0)
    prior: list[PriorBlob] = []
    de: DeConfig = DeConfig()
    hormone: HormoneConfig = HormoneConfig()
