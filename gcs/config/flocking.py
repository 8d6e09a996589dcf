"""Section 6.2 mission parameters: UGV flocking by RHC, the virtual leader, UAV guidance.

Defaults are section 6.2.4's values, except where the README's errata record a deviation
(epsilon > 0 instead of the degenerate xi = 0). Fields the chapter does not give (cost weights,
smoothing scales, APF gains, guidance gains) were chosen by measurement with the direct engine;
`bench/flocking_compare.py` reproduces the numbers behind each choice.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from gcs.config.base import StrictModel
from gcs.domain.protocol import MAX_SEQUENCE_ELEMENTS


class PsoConfig(StrictModel):
    """Inertia-weight PSO (6.5 read with the section 6.2.4 parameters)."""

    particles: int = Field(20, ge=2)
    iterations: int = Field(80, ge=1)
    w_max: float = 1.2
    w_min: float = 0.1
    velocity_max: float = Field(4.0, gt=0.0)
    c1: float = Field(0.5, ge=0.0)
    c2: float = Field(0.5, ge=0.0)


class GradientConfig(StrictModel):
    """L-BFGS-B on the analytic gradient of the RHC cost (warm-started from the last plan)."""

    max_iterations: int = Field(40, ge=1)
    tolerance: float = Field(1e-6, gt=0.0)


class MemeticConfig(StrictModel):
    """PSO seeded with the shifted previous plan and the gradient solution, gbest polished.

    `particles`/`iterations` default to fewer than the literal PSO because the swarm starts
    around two good points; `polish_iterations` L-BFGS-B steps refine the final gbest.
    """

    particles: int = Field(12, ge=3)
    iterations: int = Field(15, ge=1)
    spread: float = Field(0.5, gt=0.0)
    polish_iterations: int = Field(15, ge=0)


class ApfConfig(StrictModel):
    """Olfati-Saber algorithm 2 gains (the chapter gives none; README errata).

    u_i = potential_gain sum phi_alpha n_ij + consensus_gain sum a_ij (v_j - v_i)
          - c1 sigma_1(r_i - r_vl) - c2 (v_i - v_vl) - barrier_gain grad(barrier).
    The law is applied as a zero-order hold at the control period. Defaults are tuned for a
    0.1 s period (`period_s = 0.1, horizon_s = 0.3`): at the RHC's 1 s no gains we tried
    both kept the sampled loop stable and resisted collapse onto the leader (README).
    """

    c1: float = Field(15.0, ge=0.0)
    c2: float = Field(3.0, ge=0.0)
    consensus_gain: float = Field(1.0, ge=0.0)
    potential_gain: float = Field(1.0, ge=0.0)
    barrier_gain: float = Field(100.0, ge=0.0)


class LeaderLeg(StrictModel):
    """One leg of the virtual leader's planned path: hold a turn rate for a duration."""

    duration_s: float = Field(gt=0.0)
    turn_rate_deg_s: float = 0.0
    speed_m_s: float | None = Field(None, ge=0.0)


class LeaderConfig(StrictModel):
    """The virtual leader: the control center's instruction to the flock.

    The path is `legs` in order, then straight on at the last heading and speed.
    """

    start_ned_m: tuple[float, float] = (1020.0, 1020.0)
    speed_m_s: float = Field(25.0, ge=0.0)
    heading_deg: float = 45.0
    legs: list[LeaderLeg] = []


class UavGuidanceConfig(StrictModel):
    """Velocity-vector guidance of the UAVs over the UGV centre (6.28, 6.29).

    Erratum (6.29): c_a = c_a_max exp(-max(0, d_cpa - d_avoid) / sigma_a) in (0, 1), with
    d_cpa the predicted closest-approach distance within `lookahead_s`, so the weight grows
    as the distance falls toward d_avoid and reacts seconds ahead at 100-200 m/s.
    """

    omega_circle_rad_s: float = Field(math.pi / 12, gt=0.0)
    d_avoid_m: float = Field(30.0, gt=0.0)
    sigma_a_m: float = Field(10.0, gt=0.0)
    altitude_base_m: float = Field(1000.0, ge=0.0)
    altitude_layer_m: float = Field(100.0, ge=0.0)
    rate_hz: float = Field(10.0, gt=0.0)
    lookahead_s: float = Field(10.0, ge=0.0)
    c_a_max: float = Field(0.9, gt=0.0, lt=1.0)
    circle_speed_m_s: float | None = Field(None, gt=0.0)
    goto_speed_increase_m_s: float = Field(10.0, ge=0.0)
    radial_gain: float = Field(1.5, gt=0.0)
    altitude_time_constant_s: float = Field(10.0, gt=0.0)
    # over a network: carry each UAV's telemetry state from its stamp to when the new command
    # acts (Smith predictor, gcs/swarm/uav_prediction); the downlink delay is the UAV's measured
    # telemetry latency (symmetric links) unless downlink_delay_s sets it
    predict_states: bool = True
    downlink_delay_s: float | None = Field(None, ge=0.0)


class FlockingConfig(StrictModel):
    """UGV flocking RHC (6.6, 6.17-6.21) and its optimizer choice.

    The chapter's values: d_m, range_factor (R = 1.2 d), a, b, h, c1, c2, horizon_s (T_p),
    period_s (delta = T, the replanning period), control_horizon_s (t_c: the part of each plan
    executed before the next replaces it; plans are made every period, t_c = delta as in
    6.2.4), pso. Erratum: epsilon > 0 replaces xi = 0.
    Measured choices the chapter leaves open (README, bench/flocking_compare.py):
    - `consensus_weight` and the smoothing scales of the norm terms (None = |e|^2 / 2; a value
      s = pseudo-Huber: quadratic below s, s|e| beyond, i.e. the chapter's plain norm with a
      bounded pull);
    - `follow_centroid_weight`: N w |centroid - leader|^2 / 2 moves the flock as a whole, closing
      the centroid offset a bounded per-agent pull leaves without squeezing the lattice;
    - `effort_weight`, penalties for the bounds of 6.6, the barrier below `safety_distance_m`
      (11 m: a healthy lattice sits at 14-15 m; a lower barrier let agents stack in pairs).
      The barrier (10^4) and the acceleration-norm penalty (10^3) are stiff so that the
      transient keeps 0.5 d: at 10^3 / 10 the plans traded spacing for catching the leader
      and used the box's corners (|a| up to 14 m/s^2) that the rovers clip to 10, so the
      executed paths came closer than planned (tuning seeds, README);
    - `samples_per_step` (cost quadrature points per period), `pair_margin_m` (pruning);
    - `continuous_barrier`: the barrier acts on each pair's exact closest approach within
      every plan block, not only at the samples (sampled once per period, two rovers could
      plan to pass through each other between samples);
    - delay compensation (6.2.5): `n_tau` periods of delay covered; the downlink delay is
      measured from the rovers' executed-plan reports; before the first measurement the
      controller assumes `assumed_downlink_delay_s` (None: n_tau * T when the reports carry
      plan ids, 0 when they never do).
    """

    optimizer: Literal["pso", "gradient", "memetic", "apf"] = "gradient"
    d_m: float = Field(15.0, gt=0.0)
    range_factor: float = Field(1.2, gt=1.0)
    epsilon: float = Field(0.1, gt=0.0)
    a: float = Field(5.0, gt=0.0)
    b: float = Field(5.0, gt=0.0)
    h: float = Field(0.9, gt=0.0, lt=1.0)
    c1: float = Field(1.0, gt=0.0)
    c2: float = Field(1.0, gt=0.0)
    horizon_s: float = Field(3.0, gt=0.0)
    period_s: float = Field(1.0, gt=0.0)
    control_horizon_s: float = Field(1.0, gt=0.0)
    safety_distance_m: float = Field(11.0, ge=0.0)
    n_tau: int = Field(3, ge=1)
    delay_compensation: bool = True
    # each plan (and group centre) is sent this many times back to back: a plan goes out once
    # per control period, so one lost datagram costs a rover a whole period of plan; with
    # independent loss p the chance a plan never arrives is p^copies (the rover drops repeats)
    plan_copies: int = Field(2, ge=1, le=5)
    samples_per_step: int = Field(1, ge=1, le=20)
    continuous_barrier: bool = True
    # the compiled cost (gcs/swarm/flocking/kernels.py) or the numpy reference it is tested
    # against; same numbers to rounding
    cost_kernel: Literal["numba", "numpy"] = "numba"
    consensus_weight: float = Field(1.0, ge=0.0)
    consensus_scale_m_s: float | None = Field(None, gt=0.0)
    follow_position_scale_m: float | None = Field(5.0, gt=0.0)
    follow_velocity_scale_m_s: float | None = Field(None, gt=0.0)
    follow_centroid_weight: float = Field(0.5, ge=0.0)
    effort_weight: float = Field(0.01, ge=0.0)
    speed_penalty_weight: float = Field(10.0, ge=0.0)
    accel_penalty_weight: float = Field(1000.0, ge=0.0)
    barrier_weight: float = Field(10000.0, ge=0.0)
    pair_margin_m: float = Field(10.0, ge=0.0)
    assumed_downlink_delay_s: float | None = Field(None, ge=0.0)
    # Equal-compute comparisons of the optimizers: at most this many cost evaluations per
    # control step (None: each optimizer's own iteration counts). A value-and-gradient
    # evaluation counts as `gradient_evaluation_cost` value evaluations (1: under the
    # compiled cost kernel the gradient comes at about the price of the value).
    evaluation_budget: int | None = Field(None, ge=10)
    gradient_evaluation_cost: float = Field(1.0, gt=0.0)
    pso: PsoConfig = PsoConfig()
    gradient: GradientConfig = GradientConfig()
    memetic: MemeticConfig = MemeticConfig()
    apf: ApfConfig = ApfConfig()
    leader: LeaderConfig = LeaderConfig()
    uav: UavGuidanceConfig = UavGuidanceConfig()

    @model_validator(mode="after")
    def _horizons(self) -> FlockingConfig:
        if self.safety_distance_m >= self.d_m:
            raise ValueError(
                f"safety_distance_m ({self.safety_distance_m}) must be below d_m ({self.d_m})"
            )
        if self.control_horizon_s > self.horizon_s:
            raise ValueError(
                f"control_horizon_s ({self.control_horizon_s}) must not exceed "
                f"horizon_s ({self.horizon_s})"
            )
        steps = self.horizon_s / self.period_s
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise ValueError(
                f"horizon_s ({self.horizon_s}) must be a whole number of period_s ({self.period_s})"
            )
        return self

    @property
    def initial_downlink_delay_s(self) -> float:
        """Delay to plan for before the rovers' reports measure it: the design maximum
        n_tau * T unless `assumed_downlink_delay_s` says otherwise."""
        if self.assumed_downlink_delay_s is not None:
            return self.assumed_downlink_delay_s
        return self.n_tau * self.period_s

    @property
    def range_m(self) -> float:
        """R_ugv, the neighbourhood radius."""
        return self.range_factor * self.d_m

    @property
    def horizon_steps(self) -> int:
        """K = Tp / delta: piecewise-constant acceleration blocks the RHC optimizes."""
        return round(self.horizon_s / self.period_s)

    @property
    def max_lead_steps(self) -> int:
        """Most periods a plan may commit ahead: n_tau + 1 (delays up to n_tau T), within one
        SWARM_ACCEL_SEQUENCE; 0 without compensation."""
        if not self.delay_compensation:
            return 0
        return max(0, min(self.n_tau + 1, MAX_SEQUENCE_ELEMENTS - self.horizon_steps))

    @property
    def sequence_length(self) -> int:
        """Elements sent per UGV in every plan: the lead, the horizon, and leader feed-forward
        padding (fixed, so a plan always fits one SWARM_ACCEL_SEQUENCE)."""
        return min(MAX_SEQUENCE_ELEMENTS, self.horizon_steps + self.max_lead_steps)
