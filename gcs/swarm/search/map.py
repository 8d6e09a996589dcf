"""Extended search map (6.37, 6.38): occupancy probability p, certainty chi, detections.

Errata and gaps filled (README, "Where the chapter is wrong or silent"):
- 6.37 says p = 0 means "knows nothing"; for a probability that is wrong. Here p is a posterior
  (prior_p before any look) and chi carries how much is known.
- The chapter gives no update rules. p is updated per look by Bayes with the sensor's Pd/Pf
  (bad weather lowers Pd where the scenario says so); chi grows by Pd per look
  (chi <- 1 - (1 - chi)(1 - Pd)) and, when targets can move (certainty_decay_s), decays as
  exp(-dt / certainty_decay_s) while p relaxes toward prior_p at the same rate.
- Prior information (search.prior, Table 6.2) is not a bump added to p: each described target
  is a TargetBelief (particle filter) moving under its motion model; unknown targets live in
  the cell-independent layer p_static. The map's probability is the chance that some target
  is in the cell: 1 - (1 - p_static) * prod(1 - q_target). search.prior_model = "bump" instead
  adds each blob to p_static once (prior_bump), for comparison.
- Detections are declared when that probability passes declare_threshold; a later declaration
  within detection_gate_m of a known detection updates it instead of adding a new one.

Hormones (the H of 6.38) are in gcs/swarm/search/hormones.py.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from gcs.config.search import PriorBlob, SearchConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.search.targets import TargetBelief, look_likelihood_ratio

Array = NDArray[np.float64]

_P_FLOOR = 1e-7
_PF_FLOOR = 1e-9
_ASSOCIATE_MIN_MASS = 0.2
_ASSOCIATE_PRIOR_SPREADS = 2.0


@dataclass(frozen=True)
class Detection:
    """A cell the map believes holds a target."""

    id: int
    cell: int
    pos_ne_m: tuple[float, float]
    first_s: float
    last_s: float
    probability: float
    prior_id: str | None


def bayes_update(
    p: ArrayLike, detected: ArrayLike, p_detect: ArrayLike, p_false_alarm: ArrayLike
) -> Array:
    """Posterior occupancy after one look: Bayes with P(report|target)=Pd, P(report|empty)=Pf."""
    p = np.asarray(p, dtype=float)
    pd = np.asarray(p_detect, dtype=float)
    pf = np.asarray(p_false_alarm, dtype=float)
    det = np.asarray(detected, dtype=bool)
    like_t = np.where(det, pd, 1.0 - pd)
    like_e = np.where(det, pf, 1.0 - pf)
    num = like_t * p
    den = num + like_e * (1.0 - p)
    return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), p)


def binary_entropy_bits(p: ArrayLike) -> Array:
    """H(p) in bits, elementwise (0 at p in {0, 1})."""
    q = np.clip(np.asarray(p, dtype=float), 1e-15, 1.0 - 1e-15)
    return -(q * np.log2(q) + (1.0 - q) * np.log2(1.0 - q))


def prior_bump(blob: PriorBlob, area: AreaConfig, ground_blocked: NDArray[np.bool_]) -> Array:
    """Per-cell chance that blob's target is there at t0: its weight spread as the Gaussian.

    The density at each free cell's centre, normalized over the free cells (the particle
    prior redraws particles that land outside them, so both put the whole weight in the area).
    Motion is ignored: this is the prior as one static layer of the chapter's map.
    """
    d2 = np.sum((area.cell_centers_ne_m() - np.asarray(blob.center_ne_m)) ** 2, axis=1)
    dens = np.where(ground_blocked, 0.0, np.exp(-d2 / (2.0 * blob.sigma_m**2)))
    total = float(dens.sum())
    if total <= 0.0:
        return np.zeros(area.n_cells)
    return np.minimum(blob.weight * dens / total, 1.0 - 1e-9)


def ground_blocked_cells(area: AreaConfig, threats: list[ThreatZone]) -> NDArray[np.bool_]:
    """Cells a ground target cannot occupy: centre inside a no-fly or mountain polygon.

    Our modelling choice (the chapter is silent): targets avoid those zones, so every target
    can be seen by a UAV that respects them.
    """
    centers = area.cell_centers_ne_m()
    blocked = np.zeros(area.n_cells, dtype=bool)
    for zone in threats:
        if zone.kind in ("no_fly", "mountain"):
            blocked |= zone.contains(centers)
    return blocked


class SearchMap:
    """The control center's belief: what it knows about targets, cell by cell."""

    def __init__(
        self,
        cfg: SearchConfig,
        area: AreaConfig,
        threats: list[ThreatZone],
        sensor: SensorConfig,
        rng: np.random.Generator,
    ) -> None:
        self.cfg = cfg
        self.area = area
        self.sensor = sensor
        self.rng = rng
        n = area.n_cells
        self.p_detect, self.p_false_alarm = sensor.cell_rates(area, threats)
        self.ground_blocked = ground_blocked_cells(area, threats)
        self.p_static = np.full(n, cfg.prior_p)
        self.p_static[self.ground_blocked] = _P_FLOOR
        self.chi = np.zeros(n)
        self.observed = np.zeros(n, dtype=bool)
        self.looks = np.zeros(n, dtype=np.int32)
        self.near_detection = np.zeros(n, dtype=bool)
        self.targets: list[TargetBelief] = []
        self.bump = np.zeros(n)
        if cfg.options().prior_model == "particles":
            self.targets = [
                TargetBelief(b, area, self.ground_blocked, cfg.particles, rng) for b in cfg.prior
            ]
        else:  # the chapter's map alone: each blob raises p once, where it started
            for b in cfg.prior:
                self.bump = 1.0 - (1.0 - self.bump) * (
                    1.0 - prior_bump(b, area, self.ground_blocked)
                )
            self.p_static = 1.0 - (1.0 - self.p_static) * (1.0 - self.bump)
        self.p_prior = self.p_static.copy()  # what p relaxes toward when targets can move
        self.time_s = 0.0
        self._detections: list[Detection] = []
        self._lr = np.ones(n)
        self.rejected_observations = 0

    # -- observations ---------------------------------------------------------------------
    def validate(
        self, cells: ArrayLike, detected: ArrayLike
    ) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """Check one observation's arrays; raise ValueError naming the bad field and value."""
        c = np.asarray(cells)
        d = np.asarray(detected)
        if c.ndim != 1 or d.ndim != 1 or len(c) != len(d):
            raise ValueError(
                f"cells/detected: expected 1-D arrays of equal length, got shapes "
                f"{c.shape} and {d.shape}"
            )
        if len(c) and not np.issubdtype(c.dtype, np.integer):
            raise ValueError(f"cells: expected integers, got dtype {c.dtype}")
        if len(c) and (c.min() < 0 or c.max() >= self.area.n_cells):
            bad = int(c[(c < 0) | (c >= self.area.n_cells)][0])
            raise ValueError(f"cells: index {bad} outside [0, {self.area.n_cells})")
        c = c.astype(np.int64)
        d = d.astype(bool)
        # a cell listed twice in one look counts once (a report anywhere wins)
        if len(c) > 1 and not np.all(np.diff(c) > 0) and len(np.unique(c)) != len(c):
            uniq, inv = np.unique(c, return_inverse=True)
            dd = np.zeros(len(uniq), dtype=bool)
            np.logical_or.at(dd, inv, d)
            c, d = uniq, dd
        return c, d

    def ingest(self, t_s: float, cells: ArrayLike, detected: ArrayLike) -> list[Detection]:
        """Apply one look; return detections declared or updated by it.

        Looks may arrive late or out of order (network delay): they are applied to the
        current belief in arrival order, which for static targets is exact.
        """
        if not math.isfinite(t_s):
            raise ValueError(f"t_s: not finite ({t_s!r})")
        c, d = self.validate(cells, detected)
        if len(c) == 0:
            return []
        pd = self.p_detect[c]
        pf = np.maximum(self.p_false_alarm[c], _PF_FLOOR)
        self.p_static[c] = np.clip(bayes_update(self.p_static[c], d, pd, pf), _P_FLOOR, 1 - 1e-12)
        self.chi[c] = 1.0 - (1.0 - self.chi[c]) * (1.0 - pd)
        self.observed[c] = True
        self.looks[c] += 1
        if self.targets:
            centre = self.area.cell_centers_ne_m(c).mean(axis=0)
            reach = 2.0 * self.sensor.radius_m + self.area.cell_size_m
            near = [tb for tb in self.targets if tb.may_see(centre, reach)]
            if near:
                self._lr[c] = look_likelihood_ratio(d, pd, pf)
                for tb in near:
                    tb.update(self._lr)
                self._lr[c] = 1.0
        return self._declare(t_s, c[d])

    def _probability_at(self, cells: NDArray[np.int64]) -> Array:
        q_none = 1.0 - self.p_static[cells]
        for tb in self.targets:
            pc = tb.cells()
            mass = np.array([tb.weight[pc == c].sum() for c in cells])
            q_none = q_none * (1.0 - mass)
        return 1.0 - q_none

    def _declare(self, t_s: float, cells: NDArray[np.int64]) -> list[Detection]:
        if len(cells) == 0:
            return []
        prob = self._probability_at(cells)
        out: list[Detection] = []
        centers = self.area.cell_centers_ne_m(cells)
        gate2 = self.cfg.detection_gate_m**2
        for cell, pr, center in zip(cells, prob, centers, strict=True):
            if pr < self.cfg.declare_threshold:
                continue
            known = None
            for k, det in enumerate(self._detections):
                dn = det.pos_ne_m[0] - center[0]
                de = det.pos_ne_m[1] - center[1]
                if dn * dn + de * de <= gate2:
                    known = k
                    break
            pos = (float(center[0]), float(center[1]))
            if known is None:
                prior_id = self._associate(center, t_s)
                det = Detection(
                    id=len(self._detections),
                    cell=int(cell),
                    pos_ne_m=pos,
                    first_s=float(t_s),
                    last_s=float(t_s),
                    probability=float(pr),
                    prior_id=prior_id,
                )
                self._detections.append(det)
            else:
                old = self._detections[known]
                det = Detection(
                    id=old.id,
                    cell=int(cell),
                    pos_ne_m=pos,
                    first_s=old.first_s,
                    last_s=max(old.last_s, float(t_s)),
                    probability=float(pr),
                    prior_id=old.prior_id,
                )
                self._detections[known] = det
            self.near_detection[self.area.disc_cells(center, self.cfg.detection_gate_m)] = True
            out.append(det)
        return out

    def _associate(self, center: Array, t_s: float) -> str | None:
        """Mark the prior target this detection most likely is as found.

        First by belief mass near the detection; failing that, by the prior alone: the
        unresolved target whose prior (moved by its motion model) puts the detection within
        _ASSOCIATE_PRIOR_SPREADS spreads, nearest first. Without the fallback a moving target
        whose particles were wrongly ruled out near it stays "unfound" after it is detected,
        and UAVs pursue its belief for the rest of the mission.
        """
        best, best_mass = None, _ASSOCIATE_MIN_MASS
        for tb in self.targets:
            if tb.resolved:
                continue
            m = tb.mass_near(center, self.cfg.detection_gate_m)
            if m >= best_mass:
                best, best_mass = tb, m
        if best is None:
            best_d = _ASSOCIATE_PRIOR_SPREADS
            for tb in self.targets:
                if tb.resolved:
                    continue
                d = tb.prior_distance(center, t_s)
                if d <= best_d:
                    best, best_d = tb, d
        if best is None:
            return None
        best.resolved = True
        return best.label

    # -- time -----------------------------------------------------------------------------
    def advance(self, now_s: float) -> None:
        """Age the belief to now_s: certainty decay, relaxation, target motion, resampling."""
        dt = now_s - self.time_s
        if dt <= 0.0:
            return
        self.time_s = now_s
        tau = self.cfg.certainty_decay_s
        if tau is not None:
            keep = math.exp(-dt / tau)
            self.chi *= keep
            free = ~self.ground_blocked
            p0 = self.p_prior[free]
            self.p_static[free] = p0 + (self.p_static[free] - p0) * keep
        jitter = 0.25 * self.area.cell_size_m
        for tb in self.targets:
            tb.predict(now_s)
            tb.resample_if_degenerate(jitter)
        self._reassociate()

    def _reassociate(self) -> None:
        """A prior target whose belief has gathered on a known detection is that detection.

        Catches what the check at declaration time missed (the mass arrives later, as looks
        at the detected cell keep pulling the particles there); without it a UAV would keep
        circling a target it has already found.
        """
        for tb in self.targets:
            if tb.resolved:
                continue
            for k, det in enumerate(self._detections):
                if tb.mass_near(np.asarray(det.pos_ne_m), self.cfg.detection_gate_m) >= 0.5:
                    tb.resolved = True
                    if det.prior_id is None:
                        self._detections[k] = replace(det, prior_id=tb.label)
                    break

    # -- layers ---------------------------------------------------------------------------
    def target_mass(self, include_resolved: bool = True) -> Array:
        """Per-cell probability that a prior-described target is there (flat)."""
        q_none = np.ones(self.area.n_cells)
        for tb in self.targets:
            if include_resolved or not tb.resolved:
                q_none *= 1.0 - np.minimum(tb.cell_mass(self.area.n_cells), 1.0)
        return 1.0 - q_none

    def prior_mass(self) -> Array | None:
        """Per-cell chance that a described, not yet found target is there (None: no prior).

        Particles: their unresolved mass. Bump: what the bumps still add to p (observations
        wear it down by Bayes; cells near a detection no longer count).
        """
        if self.targets:
            return self.target_mass(include_resolved=False)
        if self.cfg.prior and self.cfg.options().prior_model == "bump":
            excess = np.maximum(self.p_static - self.cfg.prior_p, 0.0)
            return np.where(self.near_detection, 0.0, excess)
        return None

    def probability_flat(self) -> Array:
        """p of 6.38: chance that some target is in each cell (flat)."""
        return 1.0 - (1.0 - self.p_static) * (1.0 - self.target_mass())

    def unfound_probability(self) -> Array:
        """Chance that a not-yet-found target is in each cell: what searching can still gain."""
        static = np.where(self.near_detection, 0.0, self.p_static)
        return 1.0 - (1.0 - static) * (1.0 - self.target_mass(include_resolved=False))

    def grid(self, flat: Array) -> Array:
        """A flat layer as a (cells_x, cells_y) array."""
        return flat.reshape(self.area.cells_x, self.area.cells_y)

    def entropy_bits(self) -> float:
        """Total binary entropy of p over the map (falls as the map learns)."""
        return float(binary_entropy_bits(self.probability_flat()).sum())

    def detections(self) -> list[Detection]:
        """Every detection declared so far (updated in place as targets are re-seen)."""
        return list(self._detections)
