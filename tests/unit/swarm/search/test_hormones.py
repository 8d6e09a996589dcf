"""Digital hormones (6.39, 6.40): kernel sums, symmetry, dissipation, Turing condition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from gcs.config.search import HormoneConfig
from gcs.config.world import AreaConfig
from gcs.swarm.search.hormones import HormoneField, hormone_increment

CFG = HormoneConfig()
BIG = AreaConfig(cells_x=60, cells_y=60, cell_size_m=500.0)


def test_deposit_sums_to_a_activator_minus_a_inhibitor() -> None:
    # each 2-D Gaussian of 6.39 carries its amplitude: sum over the plane = a_A - a_I
    field = HormoneField(CFG, BIG, 20.0)
    field.deposit([[30 * 500.0, 30 * 500.0]])
    assert field.field.sum() == pytest.approx(CFG.a_activator - CFG.a_inhibitor, abs=5e-3)
    only_act = HormoneField(HormoneConfig(a_inhibitor=0.0), BIG, 20.0)
    only_act.deposit([[30 * 500.0 + 130.0, 30 * 500.0 - 70.0]])
    assert only_act.field.sum() == pytest.approx(1.0, abs=1e-6)


def test_deposit_is_symmetric_about_the_depositor() -> None:
    field = HormoneField(CFG, BIG, 20.0)
    centre = (30.5 * 500.0, 30.5 * 500.0)  # a cell centre
    field.deposit([centre])
    win = field.field[20:41, 20:41]
    assert np.allclose(win, win[::-1, :]) and np.allclose(win, win[:, ::-1])
    assert np.allclose(win, win.T)
    assert field.field[30, 30] == pytest.approx(float(hormone_increment(CFG, 0.0)))


def test_increment_is_the_6_39_closed_form() -> None:
    r2 = 2.0**2 + 1.0**2
    s2, p2 = CFG.sigma_cells**2, CFG.rho_cells**2
    want = CFG.a_activator / (2 * math.pi * s2) * math.exp(-r2 / (2 * s2)) - CFG.a_inhibitor / (
        2 * math.pi * p2
    ) * math.exp(-r2 / (2 * p2))
    assert float(hormone_increment(CFG, r2)) == pytest.approx(want, rel=1e-12)


def test_mexican_hat_minimum_is_where_the_derivative_vanishes() -> None:
    # d/dr of A/s^2 e^(-r^2/2s^2) - I/p^2 e^(-r^2/2p^2) = 0  <=>  r^2 = ln(A p^4 / (I s^4)) /
    # (1/(2 s^2) - 1/(2 p^2)); with the defaults this is ~3.94 cells (~2 km: one footprint)
    s, p = CFG.sigma_cells, CFG.rho_cells
    r_star = math.sqrt(
        math.log(CFG.a_activator * p**4 / (CFG.a_inhibitor * s**4))
        / (1 / (2 * s * s) - 1 / (2 * p * p))
    )
    r = np.linspace(0.0, 10.0, 100001)
    assert r[np.argmin(hormone_increment(CFG, r * r))] == pytest.approx(r_star, abs=1e-3)
    assert r_star * 500.0 == pytest.approx(1970.0, abs=10.0)


def test_dissipation_and_steady_state_of_6_40() -> None:
    field = HormoneField(CFG, BIG, 20.0)
    pos = [[30.5 * 500.0, 30.5 * 500.0]]
    field.deposit(pos)
    h0 = field.field[30, 30]
    field.dissipate(40.0)  # two decision periods
    assert field.field[30, 30] == pytest.approx(h0 * CFG.tau_h**2)
    steady = HormoneField(CFG, BIG, 20.0)
    for _ in range(400):
        steady.dissipate(20.0)
        steady.deposit(pos)
    assert steady.field[30, 30] == pytest.approx(h0 / (1.0 - CFG.tau_h), rel=1e-9)


def test_turing_condition_sigma_below_rho_is_enforced() -> None:
    with pytest.raises(ValidationError, match="sigma_cells"):
        HormoneConfig(sigma_cells=3.0, rho_cells=2.0)


def test_deposit_ignores_non_finite_positions_and_clips_at_the_edge() -> None:
    field = HormoneField(CFG, BIG, 20.0)
    field.deposit([[np.nan, 0.0], [0.0, 0.0]])
    assert np.isfinite(field.field).all()
    assert field.field[0, 0] != 0.0
