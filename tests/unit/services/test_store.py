"""Mission database and .tlog files: round trips, durability rules, key stripping, interop."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gcs.link.codec import new_codec, pack
from gcs.link.dialect import swarmgcs as mav
from gcs.store.db import MissionDB
from gcs.store.tlog import TlogWriter, read_tlog, split_frames


def test_db_round_trip(tmp_path: Path) -> None:
    db = MissionDB(tmp_path / "m.sqlite")
    db.save_mission("m1", "search", "search", "created", 3, '{"name": "search"}', 10.0)
    db.save_mission(
        "m1", "search", "search", "running", 3, '{"name": "search"}', 10.0, started_wall=123.0
    )
    db.add_transition("m1", 1.0, "start", "created", "running", "")
    db.add_command("m1", "0-1", "COMPONENT_ARM_DISARM", "ACCEPTED", 0, 1, 0.01)
    db.add_event(2.0, "lost", "0-1", "no heartbeat")
    db.add_metrics("m1", 5.0, {"t_s": 5.0, "coverage_fraction": 0.1, "arr": np.arange(3)})
    db.add_detection("m1", 6.0, {"id": 4, "cell": 77, "pos_ne_m": [1.0, 2.0], "probability": 0.9})
    cells = np.array([5, 6, 7], dtype=np.int64)
    det = np.array([False, True, False])
    db.add_observation("m1", 1, 7.0, (10.0, 20.0), cells, det)
    db.close()
    # a fresh connection (another process after a crash) sees every committed fact
    db2 = MissionDB(tmp_path / "m.sqlite")
    (row,) = db2.active_missions()
    assert row["id"] == "m1" and row["state"] == "running" and row["started_wall"] == 123.0
    assert [t["action"] for t in db2.transitions("m1")] == ["start"]
    assert db2.commands("m1")[0]["result"] == "ACCEPTED"
    assert db2.events()[0]["kind"] == "lost"
    assert db2.metrics("m1") == [{"t_s": 5.0, "coverage_fraction": 0.1, "arr": [0, 1, 2]}]
    assert db2.detections("m1")[0]["cell"] == 77
    ((veh, t, pos, c, d),) = db2.observations("m1")
    assert (veh, t, pos) == (1, 7.0, (10.0, 20.0))
    assert np.array_equal(c, cells) and np.array_equal(d, det)
    db2.save_mission("m1", "search", "search", "completed", 3, "{}", 10.0, reason="done")
    assert db2.active_missions() == []


def _frames() -> list[bytes]:
    c = new_codec(7, 1)
    return [
        pack(c, mav.MAVLink_heartbeat_message(1, 12, 0, 0, 3, 3)),
        pack(c, mav.MAVLink_local_position_ned_message(100, 1, 2, 3, 4, 5, 6)),
        pack(c, mav.MAVLink_setup_signing_message(7, 1, bytes(range(32)), 1)),
        pack(c, mav.MAVLink_attitude_message(100, 0.1, 0.2, 0.3, 0, 0, 0)),
    ]


def test_split_frames_and_tlog_strip_keys(tmp_path: Path) -> None:
    frames = _frames()
    assert split_frames(b"".join(frames)) == frames
    assert split_frames(frames[0] + b"\x00junk") == [frames[0]]
    w = TlogWriter(tmp_path / "x.tlog")
    w.write(b"".join(frames[:2]), t_unix_us=1_000_000)
    w.write(frames[2], t_unix_us=1_100_000)  # SETUP_SIGNING: carries the key
    w.write(frames[3] + b"\xff\xfe", t_unix_us=1_200_000)
    w.close()
    got = list(read_tlog(tmp_path / "x.tlog"))
    assert [f for _, f in got] == [frames[0], frames[1], frames[3]]
    assert [t for t, _ in got] == [1_000_000, 1_000_000, 1_200_000]
    assert bytes(range(32)) not in (tmp_path / "x.tlog").read_bytes()
    assert w.stripped == 1


def test_mavlogdump_reads_our_tlog(tmp_path: Path) -> None:
    frames = _frames()
    w = TlogWriter(tmp_path / "y.tlog")
    for k, f in enumerate(frames):
        w.write(f, t_unix_us=1_700_000_000_000_000 + k * 1000)
    w.close()
    tool = shutil.which("mavlogdump.py")
    if tool is None:
        pytest.fail("pymavlink's mavlogdump.py is not on PATH")
    out = subprocess.run(
        [
            sys.executable,
            tool,
            "--types",
            "HEARTBEAT,LOCAL_POSITION_NED,ATTITUDE",
            str(tmp_path / "y.tlog"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert out.returncode == 0, out.stderr
    assert (
        "HEARTBEAT" in out.stdout
        and "LOCAL_POSITION_NED" in out.stdout
        and "ATTITUDE" in out.stdout
    )
