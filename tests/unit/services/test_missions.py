"""Mission lifecycle: the state machine, one active mission, pause/resume/abort on a program."""

from __future__ import annotations

import asyncio

import pytest

from gcs.config import load_scenario
from gcs.domain.mission import IllegalTransitionError, MissionRecord, MissionState
from gcs.services.control_center import ControlCenter
from gcs.services.missions import MissionBusyError, MissionManager


def test_state_machine_table() -> None:
    rec = MissionRecord("m1", "s", "none")
    rec.apply("start", 1.0)
    rec.apply("pause", 2.0)
    with pytest.raises(IllegalTransitionError, match="cannot pause a paused mission"):
        rec.apply("pause", 3.0)
    rec.apply("resume", 3.0)
    rec.apply("complete", 4.0, "done")
    assert rec.state == MissionState.COMPLETED and rec.ended_s == 4.0 and rec.reason == "done"
    with pytest.raises(IllegalTransitionError):
        rec.apply("start", 5.0)
    with pytest.raises(ValueError, match="unknown mission action"):
        rec.apply("fly", 5.0)
    assert [t.action for t in rec.history] == ["start", "pause", "resume", "complete"]


@pytest.mark.anyio
async def test_manager_lifecycle_with_hold_program() -> None:
    scenario = load_scenario(
        "heterogeneous",
        ['mission="none"', "time_scale=50", "duration_s=5", "link.signing.enabled=false"],
    )
    async with ControlCenter(scenario, listen=("127.0.0.1", 0)) as cc:
        seen: list[str] = []
        mm = MissionManager(cc, on_transition=lambda m: seen.append(m.record.state.value))
        a = mm.create(scenario)
        b = mm.create(scenario)
        assert (a.id, b.id) == ("m1", "m2")
        await mm.act(a.id, "start")
        with pytest.raises(MissionBusyError):
            await mm.act(b.id, "start")
        await mm.act(a.id, "pause")
        with pytest.raises(IllegalTransitionError):
            await mm.act(a.id, "pause")
        await mm.act(a.id, "resume")
        await mm.wait(a.id)
        assert a.record.state == MissionState.COMPLETED
        await mm.act(b.id, "start")
        await mm.act(b.id, "abort")
        assert b.record.state == MissionState.ABORTED
        with pytest.raises(IllegalTransitionError):
            await mm.act(b.id, "resume")
        with pytest.raises(KeyError, match="m9"):
            mm.get("m9")
        assert seen[:4] == ["created", "created", "running", "paused"]
        await asyncio.sleep(0)
