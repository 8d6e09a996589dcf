"""Section 6.3 mission parameters: extended search map, hormones, DE-based RHC, baselines.

The chapter gives the structure (6.37-6.49) but few numbers; every default below that is ours
says so. Weights are in the units of the objective (see gcs/swarm/search/objective.py): w1 and
w2 multiply target probabilities, w_cov multiplies never-observed cells.

Planners are named presets of composable options (PlannerOptions): `de-rhc` is the chapter's
method with the errata the README lists fixed and nothing else; `de-guided` adds our sweep
guidance and coverage reward. Every addition beyond the chapter is one option of SearchConfig,
settable on its own (`--set search.<option>=...`); an option left unset takes the planner's
preset value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from pydantic import Field, model_validator

from gcs.config.base import StrictModel


class PriorBlob(StrictModel):
    """Prior information on one target: a Gaussian over its position at time t0_s, and its motion.

    Table 6.2 distinguishes targets with a known position (small sigma), targets with a known
    initial position and speed (random tours at speed_m_s, heading unknown) and targets with a
    known velocity (deterministic motion along heading_deg). weight is the probability that the
    target exists at all (1: it is certainly there).
    """

    id: str | None = None
    center_ne_m: tuple[float, float]
    sigma_m: float = Field(gt=0.0)
    weight: float = Field(1.0, gt=0.0, le=1.0)
    motion: Literal["static", "deterministic", "random_tour"] = "static"
    speed_m_s: float = Field(0.0, ge=0.0)
    heading_deg: float | None = None
    mean_leg_s: float = Field(600.0, gt=0.0)
    t0_s: float = 0.0

    @model_validator(mode="after")
    def _motion(self) -> PriorBlob:
        if self.motion == "deterministic" and self.heading_deg is None:
            raise ValueError("a deterministic prior needs heading_deg (its known direction)")
        return self


class DeConfig(StrictModel):
    """Differential evolution budget and strategy (rand/1/bin is the classic DE).

    Defaults chosen by measurement (bench/search.py): with per-UAV block selection and the
    planner's seeds, best/1/bin with dither at 24 x 12 comes within a few percent of a
    48 x 150 reference on recorded decisions, at a fraction of the cost.
    """

    population: int = Field(24, ge=4)
    generations: int = Field(12, ge=1)
    f: float = Field(0.6, gt=0.0, le=2.0)
    f_dither: float = Field(0.2, ge=0.0, le=1.0)
    cr: float = Field(0.9, ge=0.0, le=1.0)
    strategy: Literal["rand1bin", "best1bin", "current_to_best1bin"] = "best1bin"


class HormoneConfig(StrictModel):
    """Digital hormones (6.39, 6.40); sigma < rho for Turing stability.

    With sigma = 1.5 and rho = 3 cells the deposited activator/inhibitor "Mexican hat" is
    lowest about 2 km from a track, one footprint away: the hormone term draws a UAV to the
    lane next to recent tracks. tau_h is the retention per decision period (6.40's tau_H).
    """

    a_activator: float = Field(1.0, ge=0.0)
    a_inhibitor: float = Field(1.2, ge=0.0)
    sigma_cells: float = Field(1.5, gt=0.0)
    rho_cells: float = Field(3.0, gt=0.0)
    tau_h: float = Field(0.9, ge=0.0, le=1.0)
    deposit_period_s: float = Field(5.0, gt=0.0)

    @model_validator(mode="after")
    def _turing(self) -> HormoneConfig:
        if self.sigma_cells >= self.rho_cells:
            raise ValueError(
                f"sigma_cells ({self.sigma_cells}) must be < rho_cells ({self.rho_cells}) "
                "(Turing stability, 6.39)"
            )
        return self


PlannerName = Literal["de-guided", "de-rhc", "lawnmower", "greedy", "random"]
DE_PLANNERS = ("de-guided", "de-rhc")


@dataclass(frozen=True)
class PlannerOptions:
    """The resolved options of one planner (presets overridden by what the scenario sets).

    guidance: what leads each UAV's horizon beyond its p steps (gcs/swarm/search/guidance.py):
        "sweep" (strip sweeps, prior pursuit, value-to-go), "value" (value-to-go only) or
        "none" (the chapter: J over the horizon alone).
    optimizer: "de" (the chapter's DE-based RHC) or "none" (no DE: each UAV flies the best of
        its guidance seed, its previous plan and a fixed manoeuvre library; needs guidance).
    coverage_reward: whether never-observed cells earn w_cov (+ w_edge per observed neighbour)
        in J; our addition, which at a small prior_p outweighs the chapter's p terms.
    footprint: "union" (erratum 6.43/6.44: a cell counts once per candidate plan) or "per_uav"
        (each UAV's own footprint union, summed over UAVs: overlapping UAVs count twice).
    hormones: whether JC1 scores the digital-hormone layer (6.39, 6.40, 6.45).
    prior_model: "particles" (a particle filter per described target, moving under 6.36) or
        "bump" (each prior blob added to p once as a Gaussian bump that never moves).
    target_reward: "p" (6.43: JT sums p) or "pd_p" (JT sums Pd * p, the chance a look detects
        the target: bad weather makes a cell worth less).
    """

    guidance: Literal["sweep", "value", "none"]
    optimizer: Literal["de", "none"]
    coverage_reward: bool
    footprint: Literal["union", "per_uav"]
    hormones: bool
    prior_model: Literal["particles", "bump"]
    target_reward: Literal["p", "pd_p"]


_GUIDED = PlannerOptions("sweep", "de", True, "union", True, "particles", "pd_p")
PRESETS: dict[str, PlannerOptions] = {
    # the chapter's method, errata fixed (README "Where the chapter is wrong or silent")
    "de-rhc": PlannerOptions("none", "de", False, "union", True, "particles", "p"),
    "de-guided": _GUIDED,
    # the baselines score cells as de-guided does; guidance and optimizer do not apply
    "lawnmower": _GUIDED,
    "greedy": _GUIDED,
    "random": _GUIDED,
}
_OPTION_NAMES = tuple(PlannerOptions.__dataclass_fields__)
_DE_ONLY = ("guidance", "optimizer")


class SearchConfig(StrictModel):
    """DE-RHC search (6.41-6.49) and the baselines that run on the same world."""

    planner: PlannerName = "de-guided"
    # composable options (see PlannerOptions); None: the planner's preset
    guidance: Literal["sweep", "value", "none"] | None = None
    optimizer: Literal["de", "none"] | None = None
    coverage_reward: bool | None = None
    footprint: Literal["union", "per_uav"] | None = None
    hormones: bool | None = None
    prior_model: Literal["particles", "bump"] | None = None
    target_reward: Literal["p", "pd_p"] | None = None
    # how J is computed: the compiled kernel, or the numpy reference it is tested against
    objective_backend: Literal["compiled", "numpy"] = "compiled"
    decision_period_s: float = Field(20.0, gt=0.0)
    horizon_points: int = Field(5, ge=1, le=20)
    track_step_s: float | None = Field(None, gt=0.0)
    cruise_speed_m_s: float | None = Field(None, gt=0.0)
    altitude_m: float | None = Field(None, gt=0.0)
    altitude_layer_m: float = Field(50.0, ge=0.0)
    # objective weights (6.42) and our additions: coverage (w_cov, w_edge), value-to-go
    # (w_term), sweep reference (w_track), turn cost; pursue_* tune the guidance

    w1: float = Field(1.0, ge=0.0)
    w2: float = Field(1.0, ge=0.0)
    w3: float = Field(0.02, ge=0.0)
    w4: float = Field(0.002, ge=0.0)
    w_cov: float = Field(0.01, ge=0.0)
    w_edge: float = Field(0.5, ge=0.0)
    w_term: float = Field(1.0, ge=0.0)
    w_track: float = Field(0.5, ge=0.0)
    pursue_range_m: float = Field(20000.0, gt=0.0)
    pursue_min_value: float = Field(0.05, ge=0.0)
    pursue_max_s: float = Field(1200.0, gt=0.0)
    pursue_total_max_s: float = Field(1200.0, gt=0.0)
    pursue_eta_s: float = Field(1800.0, ge=0.0)
    lane_mass_weight: float = Field(1.0, ge=0.0)
    alpha_c: float = Field(1.0, ge=0.0)
    r0: float = Field(1.0, gt=0.0)
    turn_cost_s_per_rad: float = Field(10.0, ge=0.0)
    samples_per_step: int = Field(4, ge=1, le=16)
    forbidden_margin_m: float = Field(300.0, ge=0.0)
    boundary_margin_m: float = Field(4000.0, ge=0.0)
    # search map (6.37, 6.38) and its priors
    prior_p: float = Field(0.0005, gt=0.0, lt=1.0)
    prior: list[PriorBlob] = []
    particles: int = Field(400, ge=10, le=100000)
    declare_threshold: float = Field(0.95, gt=0.5, lt=1.0)
    detection_gate_m: float = Field(1500.0, gt=0.0)
    certainty_decay_s: float | None = Field(None, gt=0.0)
    de: DeConfig = DeConfig()
    hormone: HormoneConfig = HormoneConfig()

    @model_validator(mode="after")
    def _options(self) -> SearchConfig:
        self.options()
        return self

    def options(self) -> PlannerOptions:
        """The planner's preset with every option the scenario sets applied (validated).

        A method, not a stored field, so a copy with another planner resolves afresh.
        """
        if self.planner not in DE_PLANNERS:
            for name in _DE_ONLY:
                if getattr(self, name) is not None:
                    raise ValueError(
                        f"search.{name}: {getattr(self, name)!r} applies to the DE planners "
                        f"{DE_PLANNERS}, not to planner {self.planner!r}"
                    )
        preset = PRESETS[self.planner]
        values = {n: getattr(self, n) for n in _OPTION_NAMES}
        opts = PlannerOptions(
            **{n: getattr(preset, n) if v is None else v for n, v in values.items()}
        )
        if opts.optimizer == "none" and opts.guidance == "none":
            raise ValueError(
                "search.optimizer: 'none' flies the guidance's plans, but search.guidance is "
                "'none' (set search.guidance to 'sweep' or 'value', or search.optimizer to 'de')"
            )
        return opts

    @property
    def uses_de_planner(self) -> bool:
        """Whether the planner is one of the DE-RHC family (guidance and DE or library)."""
        return self.planner in DE_PLANNERS

    @property
    def step_s(self) -> float:
        """Time between consecutive track points (defaults to the decision period)."""
        return self.decision_period_s if self.track_step_s is None else self.track_step_s
