"""schemathesis over /openapi.json of the live app: no 5xx, every response matches the schema.

Runs against a real GCS (GcsRuntime + API on a free loopback port) with a peer fleet and a
started contract-program mission, so the generated requests reach real vehicles and real
mission data; once with the token (deep paths) and once without (every POST must be 401).

The schema is loaded from the running server and each operation is driven by its own
Hypothesis strategy (`APIOperation.as_strategy()`), one subtest per operation. This uses only
schemathesis' core API: its lazy pytest loader (`schemathesis.pytest.from_fixture`) reaches
into pytest internals and broke with pytest 9.2 (`'Function' object has no attribute
'_nodeid'`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from schemathesis.checks import positive_data_acceptance

from tests.api.live import AUTH, LiveGcs, PeerFleet, wait_until
from tests.api.programs import grid_program

pytestmark = pytest.mark.slow  # ~35 s for both passes on this machine


@pytest.fixture(scope="module")
def fuzz_live() -> Iterator[LiveGcs]:
    with (
        LiveGcs("search", ["time_scale=2"], program_factory=grid_program) as gcs,
        PeerFleet(gcs, n_ugv=1, n_uav=1),
    ):
        wait_until(lambda: len(gcs.runtime.cc.store.records) == 2, 5.0, "peers")  # type: ignore[union-attr]
        with httpx.Client(base_url=gcs.base_url) as c:
            body = {"scenario": "search", "overrides": ["duration_s=100000"]}
            mid = c.post("/api/v1/missions", json=body, headers=AUTH).json()["id"]
            c.post(f"/api/v1/missions/{mid}/start", headers=AUTH)
        yield gcs


@pytest.fixture(scope="module")
def api_schema(fuzz_live: LiveGcs) -> Any:
    return schemathesis.openapi.from_url(f"{fuzz_live.base_url}/openapi.json")


def fuzz_operations(
    schema: Any, subtests: Any, max_examples: int, check: Callable[[Any], None]
) -> int:
    """Runs `check` on generated cases of every operation, one subtest each; returns how
    many operations were fuzzed (so a schema that loads no operation fails the test)."""
    count = 0
    for result in schema.get_all_operations():
        operation = result.ok()

        @settings(
            max_examples=max_examples,
            deadline=None,
            database=None,
            suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
        )
        @given(case=operation.as_strategy())
        def run(case: Any) -> None:
            check(case)

        with subtests.test(msg=operation.label):
            run()
        count += 1
    return count


def test_api_conforms_with_token(api_schema: Any, fuzz_live: LiveGcs, subtests: Any) -> None:
    def check(case: Any) -> None:
        excluded = []
        if case.method.upper() == "POST" and case.path == "/api/v1/missions":
            # A scenario is validated beyond JSON Schema (names are shipped scenarios,
            # cross-field rules such as "mission 'search' needs [search]"): schema-valid bodies
            # may rightly get a 422 naming the field. Every other check still applies here.
            excluded.append(positive_data_acceptance)
        case.call_and_validate(
            base_url=fuzz_live.base_url, headers=dict(AUTH), timeout=10, excluded_checks=excluded
        )

    assert fuzz_operations(api_schema, subtests, 20, check) >= 10


def test_api_conforms_without_token(api_schema: Any, fuzz_live: LiveGcs, subtests: Any) -> None:
    def check(case: Any) -> None:
        response = case.call(base_url=fuzz_live.base_url, timeout=10)
        assert response.status_code < 500, (case.method, case.path, response.status_code)
        declared = case.operation.method.upper()
        if case.method.upper() == "POST" == declared:
            assert response.status_code == 401, (case.path, response.status_code)
        elif case.method.upper() == declared:
            case.validate_response(response)

    assert fuzz_operations(api_schema, subtests, 8, check) >= 10
