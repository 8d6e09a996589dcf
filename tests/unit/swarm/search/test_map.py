"""Extended search map (6.37, 6.38): Bayes updates, certainty, priors, detections, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gcs.config.search import PriorBlob, SearchConfig
from gcs.config.world import AreaConfig, SensorConfig, ThreatZone
from gcs.swarm.search.map import SearchMap, bayes_update, binary_entropy_bits
from gcs.swarm.search.targets import TargetBelief, look_likelihood_ratio

AREA = AreaConfig(cells_x=20, cells_y=20, cell_size_m=500.0)
SENSOR = SensorConfig(p_detect=0.9, p_false_alarm=0.01, bad_weather_p_detect=0.5)


def _map(cfg: SearchConfig | None = None, threats: list[ThreatZone] | None = None) -> SearchMap:
    return SearchMap(cfg or SearchConfig(), AREA, threats or [], SENSOR, np.random.default_rng(0))


@pytest.mark.parametrize(
    ("p", "det", "pd", "pf", "want"),
    [
        (0.5, True, 0.9, 0.1, 0.9),  # 0.45 / (0.45 + 0.05)
        (0.5, False, 0.9, 0.1, 0.1),  # 0.05 / (0.05 + 0.45)
        (0.01, True, 0.9, 0.01, 0.009 / (0.009 + 0.0099)),
        (0.01, False, 0.9, 0.01, 0.001 / (0.001 + 0.9801)),
        (0.2, True, 1.0, 0.0, 1.0),
        (0.2, False, 1.0, 0.0, 0.0),
    ],
)
def test_bayes_update_hand_computed(p: float, det: bool, pd: float, pf: float, want: float) -> None:
    assert bayes_update(p, det, pd, pf) == pytest.approx(want, rel=1e-12, abs=1e-15)


def test_sequential_updates_multiply_the_odds() -> None:
    reports = [True, False, True, True, False, True]
    p = 1e-3
    for r in reports:
        p = float(bayes_update(p, r, 0.8, 0.05))
    lr = {True: 0.8 / 0.05, False: 0.2 / 0.95}
    odds = 1e-3 / (1 - 1e-3) * math.prod(lr[r] for r in reports)
    assert p == pytest.approx(odds / (1 + odds), rel=1e-12)


def test_ingest_updates_p_chi_and_observed_cells() -> None:
    m = _map(SearchConfig(prior_p=0.01))
    cells = np.array([3, 4, 5])
    m.ingest(1.0, cells, np.array([True, False, False]))
    assert m.p_static[3] == pytest.approx(0.009 / (0.009 + 0.0099))
    assert m.p_static[4] == pytest.approx(0.001 / (0.001 + 0.9801))
    assert m.p_static[6] == pytest.approx(0.01)
    m.ingest(2.0, cells, np.zeros(3, dtype=bool))
    assert m.chi[cells] == pytest.approx(1 - 0.1**2)  # chi <- 1 - (1 - chi)(1 - Pd), twice
    assert m.observed[cells].all() and not m.observed[6]


def test_bad_weather_cells_use_the_degraded_pd() -> None:
    bw = ThreatZone(
        id="B", kind="bad_weather", polygon_ne_m=[(0, 0), (0, 10000), (1000, 10000), (1000, 0)]
    )
    m = _map(SearchConfig(prior_p=0.1), [bw])
    m.ingest(0.0, np.array([0, 45]), np.array([False, False]))  # row 0 in bad weather, row 2 not
    assert m.p_static[0] == pytest.approx(0.05 / (0.05 + 0.99 * 0.9))
    assert m.p_static[45] == pytest.approx(0.01 / (0.01 + 0.99 * 0.9))
    assert m.chi[0] == pytest.approx(0.5) and m.chi[45] == pytest.approx(0.9)


def test_certainty_decays_and_p_relaxes_when_targets_can_move() -> None:
    m = _map(SearchConfig(prior_p=0.01, certainty_decay_s=100.0))
    m.ingest(0.0, np.array([7]), np.array([False]))
    chi0, p0 = m.chi[7], m.p_static[7]
    m.advance(100.0)
    assert m.chi[7] == pytest.approx(chi0 * math.exp(-1.0))
    assert m.p_static[7] == pytest.approx(0.01 + (p0 - 0.01) * math.exp(-1.0))
    static = _map(SearchConfig(prior_p=0.01))
    static.ingest(0.0, np.array([7]), np.array([False]))
    static.advance(1e6)
    assert static.chi[7] == pytest.approx(0.9)


def test_prior_searching_half_a_blob_moves_mass_to_the_other_half() -> None:
    blob = PriorBlob(center_ne_m=(5000.0, 5000.0), sigma_m=800.0)
    tb = TargetBelief(
        blob, AREA, np.zeros(AREA.n_cells, dtype=bool), 4000, np.random.default_rng(1)
    )
    cells = tb.cells()
    east_half = np.unique(cells[tb.pos_ne_m[:, 1] < 5000.0])
    m_obs = float(tb.weight[np.isin(cells, east_half)].sum())
    lr = np.ones(AREA.n_cells)
    lr[east_half] = look_likelihood_ratio(np.zeros(len(east_half), bool), 0.9, 0.01)
    tb.update(lr)
    r = 0.1 / 0.99
    want = m_obs * r / (m_obs * r + (1 - m_obs))
    assert float(tb.weight[np.isin(cells, east_half)].sum()) == pytest.approx(want, rel=1e-9)
    assert tb.mass_in_area() == pytest.approx(1.0)


def test_deterministic_prior_moves_at_its_known_velocity() -> None:
    blob = PriorBlob(
        center_ne_m=(3000.0, 3000.0),
        sigma_m=200.0,
        motion="deterministic",
        speed_m_s=2.0,
        heading_deg=90.0,
    )
    tb = TargetBelief(
        blob, AREA, np.zeros(AREA.n_cells, dtype=bool), 2000, np.random.default_rng(2)
    )
    tb.predict(2000.0)
    mean = np.average(tb.pos_ne_m, axis=0, weights=tb.weight)
    assert mean == pytest.approx([3000.0, 7000.0], abs=150.0)


def test_detection_is_declared_after_enough_reports_and_then_updated() -> None:
    m = _map(SearchConfig(prior_p=1e-3, declare_threshold=0.95))
    cells = np.array([50, 51, 52])
    declared = []
    for k in range(6):
        declared.append(m.ingest(float(k), cells, np.array([False, True, False])))
    # odds 1e-3 * 90^k: crosses 0.95 (odds 19) at the third report
    first = next(k for k, d in enumerate(declared) if d)
    assert first == 2
    dets = m.detections()
    assert len(dets) == 1 and dets[0].cell == 51 and dets[0].first_s == 2.0
    assert dets[0].last_s == 5.0


def test_unfound_probability_excludes_found_targets() -> None:
    m = _map(SearchConfig(prior_p=1e-3))
    for k in range(4):
        m.ingest(float(k), np.array([50]), np.array([True]))
    assert m.probability_flat()[50] > 0.95
    assert m.unfound_probability()[50] == 0.0


def test_entropy_known_answers() -> None:
    assert binary_entropy_bits(0.5) == pytest.approx(1.0)
    assert binary_entropy_bits(np.array([0.0, 1.0])) == pytest.approx([0.0, 0.0], abs=1e-12)
    m = _map(SearchConfig(prior_p=0.5))
    assert m.entropy_bits() == pytest.approx(AREA.n_cells)


@pytest.mark.parametrize(
    ("cells", "detected", "match"),
    [
        ([1, 2], [True], "cells/detected"),
        ([1, 400], [True, False], "cells: index 400"),
        ([-1], [False], "cells: index -1"),
        ([1.5], [False], "cells: expected integers"),
    ],
)
def test_malformed_observations_are_rejected_with_the_field_named(
    cells: list[float], detected: list[bool], match: str
) -> None:
    m = _map()
    before = m.p_static.copy()
    with pytest.raises(ValueError, match=match):
        m.ingest(0.0, np.asarray(cells), np.asarray(detected))
    assert np.array_equal(m.p_static, before)


def test_non_finite_time_is_rejected() -> None:
    with pytest.raises(ValueError, match="t_s"):
        _map().ingest(float("nan"), np.array([1]), np.array([False]))


def test_prior_belief_that_gathers_on_a_detection_is_resolved() -> None:
    # the detection is declared where the prior had almost no mass, so it is not associated
    # at first; repeated reports there pull the belief onto it and the next aging resolves it
    blob = PriorBlob(id="T9", center_ne_m=(4000.0, 4000.0), sigma_m=1500.0)
    m = _map(SearchConfig(prior_p=1e-3, prior=[blob], particles=2000))
    cell = int(AREA.cell_of([[6250.0, 6250.0]])[0])
    cells = AREA.disc_cells((6250.0, 6250.0), 1000.0)
    for k in range(40):
        m.ingest(float(k), cells, cells == cell)
    m.advance(41.0)
    assert m.targets[0].resolved
    assert m.detections()[0].prior_id == "T9"
    assert m.unfound_probability()[cell] == 0.0


def test_detection_of_a_moving_target_its_particles_miss_is_associated_by_the_prior() -> None:
    # a random tour (2 m/s) from (3000, 3000), sigma 300 m; at t = 1000 s it is detected
    # 2.5 km away, where no particle is (the belief was last aged at t = 0; in a mission the
    # same happens when misses rule the particles out near the truth). The prior predictive
    # (sigma + speed x elapsed = 2.3 km) covers the spot: the detection is T5.
    blob = PriorBlob(
        id="T5", center_ne_m=(3000.0, 3000.0), sigma_m=300.0, motion="random_tour", speed_m_s=2.0
    )
    m = _map(SearchConfig(prior_p=1e-4, prior=[blob], particles=400))
    spot = (3000.0 + 2500.0 / math.sqrt(2.0), 3000.0 + 2500.0 / math.sqrt(2.0))
    assert m.targets[0].mass_near(np.array(spot), 1500.0) == 0.0
    cells = AREA.disc_cells(spot, 1000.0)
    cell = int(AREA.cell_of([spot])[0])
    for k in range(12):
        m.ingest(1000.0 + k, cells, cells == cell)
    det = m.detections()
    assert len(det) == 1 and det[0].prior_id == "T5"
    assert m.targets[0].resolved
    # the same detection at t = 0 is 8 spreads from the prior: an unknown target
    early = _map(SearchConfig(prior_p=1e-4, prior=[blob], particles=400))
    for k in range(12):
        early.ingest(float(k), cells, cells == cell)
    assert early.detections()[0].prior_id is None


def test_detection_far_outside_every_prior_stays_unassociated() -> None:
    blob = PriorBlob(id="T1", center_ne_m=(2000.0, 2000.0), sigma_m=300.0)
    m = _map(SearchConfig(prior_p=1e-3, prior=[blob], particles=400))
    spot = (8250.0, 8250.0)  # 29 prior sigmas away
    cells = AREA.disc_cells(spot, 1000.0)
    cell = int(AREA.cell_of([spot])[0])
    for k in range(12):
        m.ingest(float(k), cells, cells == cell)
    det = m.detections()
    assert len(det) == 1 and det[0].prior_id is None
    assert not m.targets[0].resolved


def test_predicted_particles_keep_their_cells_in_step() -> None:
    # predict() carries the particles' cells through the motion instead of recomputing them
    area = AreaConfig(cells_x=40, cells_y=40, cell_size_m=500.0)
    blocked = np.zeros(area.n_cells, dtype=bool)
    blocked[area.cell_of(np.array([[10250.0, 10250.0]]))] = True
    blob = PriorBlob(
        center_ne_m=(10000.0, 10000.0), sigma_m=3000.0, motion="random_tour", speed_m_s=8.0
    )
    tb = TargetBelief(blob, area, blocked, 500, np.random.default_rng(0))
    for t in (20.0, 45.0, 200.0, 2000.0):
        tb.predict(t)
        assert np.array_equal(tb.cells(), area.cell_of(tb.pos_ne_m))
        assert not blocked[tb.cells()[tb.cells() >= 0]].any()
