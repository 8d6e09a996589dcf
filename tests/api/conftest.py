"""Fixtures: a live GCS with a small MAVLink peer fleet, and one with the contract program."""

from __future__ import annotations

from collections.abc import Iterator

import httpx
import pytest

from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until
from tests.api.programs import grid_program


@pytest.fixture(scope="module")
def live() -> Iterator[LiveGcs]:
    """heterogeneous scenario at time scale 10, no vehicles of its own."""
    with LiveGcs("heterogeneous", ["time_scale=10"]) as gcs:
        yield gcs


@pytest.fixture(scope="module")
def fleet(live: LiveGcs) -> Iterator[PeerFleet]:
    """Two rovers and a fixed-wing (real MAVLink over UDP) known to the live GCS."""
    with PeerFleet(live, n_ugv=2, n_uav=1) as f:
        wait_until(
            lambda: (
                len(live.runtime.cc.store.records) == 3  # type: ignore[union-attr]
                and all(r.pos_ned_m for r in live.runtime.cc.store.records.values())
            ),  # type: ignore[union-attr]
            5.0,
            "3 peers discovered with positions",
        )
        yield f


@pytest.fixture(scope="module")
def client(live: LiveGcs) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=live.base_url, timeout=10.0) as c:
        yield c


@pytest.fixture(scope="module")
def grid_live() -> Iterator[LiveGcs]:
    """search scenario (20 x 10 cells) whose missions run the contract GridProgram."""
    overrides = ["time_scale=10", "world.area.cells_x=20", "world.area.cells_y=10"]
    with LiveGcs("search", overrides, program_factory=grid_program) as gcs:
        yield gcs


@pytest.fixture(scope="module")
def grid_client(grid_live: LiveGcs) -> Iterator[httpx.Client]:
    with httpx.Client(base_url=grid_live.base_url, timeout=10.0, headers={}) as c:
        yield c


@pytest.fixture
def auth() -> dict[str, str]:
    return dict(AUTH)
