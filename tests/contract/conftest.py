"""Vehicle-side MAVLink contract tests: a raw GCS (our codec over UDP) against a live SimRunner."""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from gcs.config import scenario_from_dict
from gcs.config.scenario import Scenario
from gcs.link.codec import enable_signing, new_codec
from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.runner import SimRunner

GCS_SYSID, GCS_COMPID = 255, 190


class RawGcs:
    """A UDP socket that records every decoded message and sends frames from one codec."""

    def __init__(self, key: bytes | None = None, port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(0.05)
        self.key = key
        self.tx = new_codec(GCS_SYSID, GCS_COMPID)
        if key is not None:
            enable_signing(self.tx, key)
        self.parsers: dict[tuple, Any] = {}
        self.messages: list[tuple[float, tuple, Any]] = []
        self.bad: list[Any] = []
        self.datagrams = 0
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._hb_ports: list[int] = []
        self._hb_period_s = 0.1
        self._thread = threading.Thread(target=self._rx, daemon=True)
        self._thread.start()
        self._hb_thread = threading.Thread(target=self._heartbeats, daemon=True)
        self._hb_thread.start()

    @property
    def addr(self) -> tuple[str, int]:
        return self.sock.getsockname()

    def _rx(self) -> None:
        while not self._stop.is_set():
            try:
                data, addr = self.sock.recvfrom(65535)
            except (TimeoutError, OSError):
                continue
            parser = self.parsers.get(addr)
            if parser is None:
                parser = new_codec(GCS_SYSID, GCS_COMPID)
                if self.key is not None:
                    enable_signing(parser, self.key, sign_outgoing=False)
                self.parsers[addr] = parser
            now = time.monotonic()
            msgs = parser.parse_buffer(data) or []
            with self.lock:
                self.datagrams += 1
                for m in msgs:
                    if m.get_type() == "BAD_DATA":
                        self.bad.append(m)
                    else:
                        self.messages.append((now, addr, m))

    def _heartbeats(self) -> None:
        hb = mavlink.MAVLink_heartbeat_message(
            mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE, 3
        )
        while not self._stop.wait(self._hb_period_s):
            for port in list(self._hb_ports):
                self.send(hb, port)

    def heartbeat_to(self, ports: list[int], period_s: float = 0.1) -> None:
        """Send GCS heartbeats to these vehicle ports (wall period) until changed."""
        self._hb_period_s = period_s
        self._hb_ports = list(ports)

    def send(self, msg: Any, port: int) -> None:
        with self.lock:
            data = msg.pack(self.tx)
            self.tx.seq = (self.tx.seq + 1) % 256
        self.sock.sendto(data, ("127.0.0.1", port))

    def send_raw(self, data: bytes, port: int) -> None:
        self.sock.sendto(data, ("127.0.0.1", port))

    def received(
        self, mtype: str | None = None, sysid: int | None = None, since: float = 0.0
    ) -> list[Any]:
        with self.lock:
            return [
                m
                for t, _, m in self.messages
                if t >= since
                and (mtype is None or m.get_type() == mtype)
                and (sysid is None or m.get_srcSystem() == sysid)
            ]

    def wait_for(
        self,
        pred: Callable[[Any], bool],
        mtype: str,
        sysid: int | None = None,
        since: float = 0.0,
        timeout_s: float = 5.0,
    ) -> Any:
        """First message of a type (from a sysid, after a wall time) satisfying `pred`."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for m in self.received(mtype, sysid, since):
                if pred(m):
                    return m
            time.sleep(0.01)
        raise AssertionError(f"no {mtype} from {sysid} matching within {timeout_s} s")

    def command(
        self,
        port: int,
        sysid: int,
        command: int,
        params: tuple[float, ...] = (0, 0, 0, 0, 0, 0, 0),
        timeout_s: float = 3.0,
    ) -> int:
        """COMMAND_LONG and wait for its ACK; returns the result."""
        p = tuple(params) + (0.0,) * (7 - len(params))
        since = time.monotonic()
        self.send(mavlink.MAVLink_command_long_message(sysid, 1, command, 0, *p), port)
        ack = self.wait_for(lambda m: m.command == command, "COMMAND_ACK", sysid, since, timeout_s)
        return int(ack.result)

    def set_param(self, port: int, sysid: int, name: str, value: float) -> float:
        """PARAM_SET and wait for the echo; returns the value the vehicle reports."""
        since = time.monotonic()
        msg = mavlink.MAVLink_param_set_message(sysid, 1, name.encode(), value, 9)
        self.send(msg, port)
        echo = self.wait_for(lambda m: m.param_id == name, "PARAM_VALUE", sysid, since)
        return float(echo.param_value)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(1.0)
        self._hb_thread.join(1.0)
        self.sock.close()


def scenario(**sections: Any) -> Scenario:
    """A small test scenario; keyword sections override the defaults (nested dicts)."""
    base: dict[str, Any] = {"name": "contract", "time_scale": 1.0}
    base.update(sections)
    return scenario_from_dict(base)


ROVER = {"count": 1, "sysid_base": 101, "spawn": {"kind": "grid", "center_ned_m": [0.0, 0.0]}}
FLYING_UAV = {
    "count": 1,
    "sysid_base": 1,
    "spawn": {
        "kind": "explicit",
        "states": [{"pos_ned_m": [0.0, 0.0, -500.0], "speed_m_s": 120.0}],
    },
}
GROUND_UAV = {
    "count": 1,
    "sysid_base": 1,
    "spawn": {"kind": "explicit", "states": [{"pos_ned_m": [0.0, 0.0, 0.0], "speed_m_s": 0.0}]},
}


@pytest.fixture
def gcs() -> Iterator[RawGcs]:
    g = RawGcs()
    yield g
    g.close()


@pytest.fixture
def sim(gcs: RawGcs) -> Iterator[Callable[..., SimRunner]]:
    """`sim(scenario, time_scale=10)` starts a runner that talks to the `gcs` fixture."""
    runners: list[SimRunner] = []

    def start(sc: Scenario, time_scale: float = 10.0, **kw: Any) -> SimRunner:
        r = SimRunner(sc, gcs=kw.pop("gcs_addr", gcs.addr), time_scale=time_scale, **kw)
        runners.append(r)
        return r.start()

    yield start
    for r in runners:
        r.stop()
