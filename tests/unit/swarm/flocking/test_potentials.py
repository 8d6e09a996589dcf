"""Known answers for the Olfati-Saber machinery (6.8-6.19)."""

from __future__ import annotations

import numpy as np
import pytest

from gcs.config.flocking import FlockingConfig
from gcs.swarm.flocking.potentials import (
    PotentialParams,
    barrier,
    barrier_derivative,
    bump,
    bump_derivative,
    neighbour_sets,
    phi,
    sigma_grad,
    sigma_norm,
    sigma_norm_scalar,
)

EPS = 0.1


@pytest.fixture(scope="module")
def paper() -> PotentialParams:
    return PotentialParams.from_config(FlockingConfig())


def test_sigma_norm_known_value_and_smooth_at_zero() -> None:
    # (sqrt(1 + 0.1 * 25) - 1) / 0.1 for |x| = 5
    assert sigma_norm(np.array([3.0, 4.0]), EPS) == pytest.approx((np.sqrt(3.5) - 1) / 0.1)
    assert sigma_norm(np.zeros(2), EPS) == 0.0
    assert np.all(sigma_grad(np.zeros((1, 2)), EPS) == 0.0)  # the xi = 0 form is 0/0 here


def test_sigma_gradient_matches_finite_differences() -> None:
    rng = np.random.default_rng(3)
    h = 1e-6
    for z in rng.normal(0.0, 20.0, size=(20, 2)):
        fd = np.array(
            [(sigma_norm(z + h * e, EPS) - sigma_norm(z - h * e, EPS)) / (2 * h) for e in np.eye(2)]
        )
        np.testing.assert_allclose(sigma_grad(z, EPS), fd, rtol=1e-6, atol=1e-8)
    # 6.12's second form: sigma_eps(z) = z / (1 + eps ||z||_sigma)
    z = np.array([7.0, -2.0])
    np.testing.assert_allclose(sigma_grad(z, EPS), z / (1 + EPS * sigma_norm(z, EPS)))


def test_bump_values_and_continuity() -> None:
    h = 0.9
    assert bump(np.array(0.0), h) == 1.0
    assert bump(np.array(0.5), h) == 1.0
    assert bump(np.array(1.0), h) == pytest.approx(0.0, abs=1e-15)
    assert bump(np.array(1.5), h) == 0.0
    assert bump(np.array(0.95), h) == pytest.approx(0.5)
    for x0 in (h, 1.0):  # C1 at both joints
        left, right = bump(np.array(x0 - 1e-9), h), bump(np.array(x0 + 1e-9), h)
        assert left == pytest.approx(right, abs=1e-7)
        dl, dr = bump_derivative(np.array(x0 - 1e-9), h), bump_derivative(np.array(x0 + 1e-9), h)
        assert dl == pytest.approx(dr, abs=1e-5)
    xs = np.linspace(0.0005, 1.2, 1201)
    step = 1e-7
    fd = (bump(xs + step, h) - bump(xs - step, h)) / (2 * step)
    np.testing.assert_allclose(bump_derivative(xs, h), fd, atol=1e-4)


def test_phi_zero_at_zero_for_uneven_sigmoid() -> None:
    assert phi(np.array(0.0), 5.0, 5.0) == pytest.approx(0.0)
    assert phi(np.array(0.0), 2.0, 7.0) == pytest.approx(0.0, abs=1e-12)  # c = |a-b|/sqrt(4ab)


def test_phi_alpha_zero_at_d_and_signs(paper: PotentialParams) -> None:
    assert paper.phi_alpha(np.array(paper.d_sigma)) == pytest.approx(0.0, abs=1e-12)
    assert paper.phi_alpha(np.array(paper.d_sigma - 5.0)) < 0.0  # repulsion when close
    assert paper.phi_alpha(np.array(paper.d_sigma + 2.0)) > 0.0  # attraction when stretched
    assert paper.phi_alpha(np.array(paper.r_sigma + 1.0)) == 0.0  # nothing beyond range


def test_psi_alpha_minimum_at_d_and_derivative_is_phi_alpha(paper: PotentialParams) -> None:
    z = np.linspace(0.0, paper.r_sigma + 10.0, 40001)
    psi = paper.psi_alpha(z)
    assert paper.psi_alpha(np.array(paper.d_sigma)) == pytest.approx(0.0, abs=1e-12)
    assert z[np.argmin(psi)] == pytest.approx(paper.d_sigma, abs=2e-3)
    assert np.all(psi >= -1e-12)
    h = 1e-6
    zz = np.linspace(0.1, paper.r_sigma + 5.0, 997)
    fd = (paper.psi_alpha(zz + h) - paper.psi_alpha(zz - h)) / (2 * h)
    np.testing.assert_allclose(fd, paper.phi_alpha(zz), atol=1e-6)
    far = paper.psi_alpha(np.array([paper.r_sigma, paper.r_sigma + 50.0]))
    assert far[0] == pytest.approx(far[1])  # constant beyond range


def test_pair_profile_matches_the_separate_functions(paper: PotentialParams) -> None:
    z = np.linspace(0.0, paper.r_sigma + 3.0, 3001)
    psi, ph, adj, dadj = paper.pair_profile(z)
    np.testing.assert_allclose(psi, paper.psi_alpha(z), atol=1e-9)
    np.testing.assert_allclose(ph, paper.phi_alpha(z), atol=1e-12)
    np.testing.assert_allclose(adj, paper.adjacency(z), atol=1e-12)
    np.testing.assert_allclose(dadj, paper.adjacency_derivative(z), atol=1e-12)


def test_olfati_saber_h_small_still_integrates_exactly() -> None:
    p = PotentialParams(d_m=7.0, range_m=8.4, epsilon=0.1, a=5.0, b=5.0, h=0.2)
    zz = np.linspace(0.1, p.r_sigma + 2.0, 501)
    h = 1e-6
    fd = (p.psi_alpha(zz + h) - p.psi_alpha(zz - h)) / (2 * h)
    np.testing.assert_allclose(fd, p.phi_alpha(zz), atol=1e-5)
    assert p.psi_alpha(np.array(p.d_sigma)) == pytest.approx(0.0, abs=1e-12)


def test_adjacency_in_unit_interval_and_zero_beyond_range(paper: PotentialParams) -> None:
    r = np.linspace(0.0, 30.0, 301)
    a = paper.adjacency(sigma_norm_scalar(r, paper.epsilon))
    assert np.all((a >= 0.0) & (a <= 1.0))
    assert np.all(a[r > paper.range_m + 1e-9] == 0.0)
    assert np.all(a[r < 10.0] == 1.0)


def test_neighbour_sets() -> None:
    pos = np.array([[0.0, 0.0], [15.0, 0.0], [30.0, 0.0], [0.0, 17.9], [100.0, 100.0]])
    sets = neighbour_sets(pos, 18.0)
    assert [list(s) for s in sets] == [[1, 3], [0, 2], [1], [0], []]


def test_barrier_zero_above_safety_c1_and_unbounded() -> None:
    assert barrier(np.array(12.0), 11.0) == 0.0
    assert barrier(np.array(11.0), 11.0) == 0.0
    assert barrier_derivative(np.array(11.0), 11.0) == 0.0
    assert barrier(np.array(1e-3), 11.0) > 1e7
    r = np.linspace(2.0, 12.0, 101)
    h = 1e-6
    fd = (barrier(r + h, 11.0) - barrier(r - h, 11.0)) / (2 * h)
    np.testing.assert_allclose(barrier_derivative(r, 11.0), fd, atol=1e-5)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"a": 5.0, "b": 2.0}, "b >= a"),
        ({"range_m": 10.0}, "range_m"),
        ({"h": 1.0}, "h"),
        ({"epsilon": 0.0}, "epsilon"),
    ],
)
def test_bad_parameters_name_the_field(kwargs: dict, field: str) -> None:
    base = {"d_m": 15.0, "range_m": 18.0, "epsilon": 0.1, "a": 5.0, "b": 5.0, "h": 0.9}
    base.update(kwargs)
    with pytest.raises(ValueError, match=field):
        PotentialParams(**base)
