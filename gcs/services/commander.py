"""Commander: commands to one vehicle or a group, each retried until COMMAND_ACK.

The reply future is registered before the first send (an ACK can never slip past), retries
carry an incremented `confirmation` as MAVLink asks, MAV_RESULT_IN_PROGRESS extends the wait
without resending, and every outcome (including "no ACK") comes back as a CommandResult.

Waits are simulated time with a wall-clock floor (at high time scales half a simulated second
is less than a loaded machine's scheduling jitter), and the last attempt waits twice as long:
an ACK to any attempt counts, and a late one is still a success, not a TIMEOUT.
"""

from __future__ import annotations

import asyncio
import math
import time
from collections import defaultdict
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

from gcs.clock import SimClock
from gcs.domain import px4_modes
from gcs.domain.ids import VehicleId
from gcs.link.codec import MAVLinkMessage, Received
from gcs.link.dialect import swarmgcs as mav
from gcs.services.ingest import Ingest

RESULT_NAMES = {v: k.name.removeprefix("MAV_RESULT_") for v, k in mav.enums["MAV_RESULT"].items()}


def command_name(command: int) -> str:
    """MAV_CMD name without the prefix (or the number)."""
    entry = mav.enums["MAV_CMD"].get(command)
    return entry.name.removeprefix("MAV_CMD_") if entry else str(command)


class Sender(Protocol):
    """Whatever can put a message on the wire to a vehicle."""

    def send(self, vid: VehicleId, msg: MAVLinkMessage) -> bool: ...


@dataclass(frozen=True, slots=True)
class CommandResult:
    """The outcome of one command to one vehicle."""

    vehicle: str
    command: str
    result: str
    result_code: int | None
    attempts: int
    latency_s: float | None

    @property
    def ok(self) -> bool:
        """ACCEPTED (or IN_PROGRESS that completed as accepted)."""
        return self.result_code == mav.MAV_RESULT_ACCEPTED


class Commander:
    """Sends COMMAND_LONG, waits for the matching COMMAND_ACK, retries on silence."""

    def __init__(
        self,
        sender: Sender,
        ingest: Ingest,
        clock: SimClock,
        timeout_s: float = 0.5,
        retries: int = 3,
        min_wall_timeout_s: float = 0.25,
    ) -> None:
        self.sender = sender
        self.clock = clock
        self.timeout_s = timeout_s
        self.retries = retries
        self.min_wall_timeout_s = min_wall_timeout_s
        self._pending: dict[tuple[VehicleId, int], list[asyncio.Future]] = defaultdict(list)
        self.history: list[CommandResult] = []
        self.on_result: list[Callable[[CommandResult], None]] = []
        self.unmatched_acks = 0
        ingest.tap("COMMAND_ACK", self._on_ack)

    def _on_ack(self, vid: VehicleId, msg: Received) -> None:
        waiters = self._pending.get((vid, msg.command))
        if not waiters:
            self.unmatched_acks += 1
            return
        for fut in waiters:
            if not fut.done():
                fut.set_result(msg)

    def _wait_s(self) -> float:
        return max(self.clock.wall_s(self.timeout_s), self.min_wall_timeout_s)

    async def command(
        self,
        vid: VehicleId,
        command: int,
        params: Sequence[float] = (),
        target_component: int = 1,
    ) -> CommandResult:
        """COMMAND_LONG with up to 7 params; returns when ACKed or after the last retry."""
        p = [float(x) for x in params] + [0.0] * (7 - len(params))
        key = (vid, command)
        loop = asyncio.get_running_loop()
        fut: asyncio.Future = loop.create_future()
        self._pending[key].append(fut)
        start = time.monotonic()
        attempts = 0
        ack: Received | None = None
        try:
            while attempts < self.retries and ack is None:
                msg = mav.MAVLink_command_long_message(
                    vid.sysid, target_component, command, attempts, *p[:7]
                )
                attempts += 1
                if not self.sender.send(vid, msg):
                    return self._done(vid, command, "NOT_CONNECTED", None, attempts, None)
                last = attempts == self.retries
                deadline = loop.time() + self._wait_s() * (2.0 if last else 1.0)
                while True:
                    try:
                        got = await asyncio.wait_for(
                            asyncio.shield(fut), max(0.0, deadline - loop.time())
                        )
                    except TimeoutError:
                        break
                    if got.result == mav.MAV_RESULT_IN_PROGRESS:
                        fut = loop.create_future()
                        self._pending[key].append(fut)
                        deadline = loop.time() + 10 * self._wait_s()
                        continue
                    ack = got
                    break
        finally:
            waiters = self._pending.get(key, [])
            self._pending[key] = [f for f in waiters if not f.done() and f is not fut]
            if not self._pending[key]:
                self._pending.pop(key, None)
        latency = time.monotonic() - start
        if ack is None:
            return self._done(vid, command, "TIMEOUT", None, attempts, None)
        return self._done(
            vid,
            command,
            RESULT_NAMES.get(ack.result, str(ack.result)),
            ack.result,
            attempts,
            latency,
        )

    def _done(
        self,
        vid: VehicleId,
        command: int,
        result: str,
        code: int | None,
        attempts: int,
        lat: float | None,
    ) -> CommandResult:
        res = CommandResult(str(vid), command_name(command), result, code, attempts, lat)
        self.history.append(res)
        for cb in self.on_result:
            cb(res)
        if len(self.history) > 10_000:
            del self.history[:5000]
        return res

    async def group(
        self, vids: Iterable[VehicleId], command: int, params: Sequence[float] = ()
    ) -> list[CommandResult]:
        """The same command to many vehicles at once."""
        return list(await asyncio.gather(*(self.command(v, command, params) for v in vids)))

    # -- named commands --------------------------------------------------------------------------
    async def arm(self, vids: Iterable[VehicleId], force: bool = False) -> list[CommandResult]:
        """MAV_CMD_COMPONENT_ARM_DISARM(1)."""
        return await self.group(
            vids, mav.MAV_CMD_COMPONENT_ARM_DISARM, (1.0, 21196.0 if force else 0.0)
        )

    async def disarm(self, vids: Iterable[VehicleId], force: bool = False) -> list[CommandResult]:
        """MAV_CMD_COMPONENT_ARM_DISARM(0)."""
        return await self.group(
            vids, mav.MAV_CMD_COMPONENT_ARM_DISARM, (0.0, 21196.0 if force else 0.0)
        )

    async def takeoff(
        self, vids: Iterable[VehicleId], alt_amsl_m: float = math.nan
    ) -> list[CommandResult]:
        """MAV_CMD_NAV_TAKEOFF; NaN altitude means the vehicle's default."""
        return await self.group(
            vids, mav.MAV_CMD_NAV_TAKEOFF, (0, 0, 0, math.nan, math.nan, math.nan, alt_amsl_m)
        )

    async def land(self, vids: Iterable[VehicleId]) -> list[CommandResult]:
        """MAV_CMD_NAV_LAND at the vehicle's choice of point."""
        return await self.group(
            vids, mav.MAV_CMD_NAV_LAND, (0, 0, 0, math.nan, math.nan, math.nan, math.nan)
        )

    async def rtl(self, vids: Iterable[VehicleId]) -> list[CommandResult]:
        """MAV_CMD_NAV_RETURN_TO_LAUNCH."""
        return await self.group(vids, mav.MAV_CMD_NAV_RETURN_TO_LAUNCH)

    async def set_mode(self, vids: Iterable[VehicleId], mode: str) -> list[CommandResult]:
        """DO_SET_MODE with a PX4 custom mode by name (OFFBOARD, HOLD, MISSION, RTL, ...)."""
        try:
            main, sub = px4_modes.NAME_TO_MODE[mode.upper()]
        except KeyError:
            known = ", ".join(sorted(px4_modes.NAME_TO_MODE))
            raise ValueError(f"mode {mode!r} is not one of {known}") from None
        params = (px4_modes.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, main, sub)
        return await self.group(vids, mav.MAV_CMD_DO_SET_MODE, params)

    async def hold(self, vids: Iterable[VehicleId]) -> list[CommandResult]:
        """Hold / loiter (PX4 AUTO.LOITER)."""
        return await self.set_mode(vids, "HOLD")

    async def set_message_interval(
        self, vids: Iterable[VehicleId], msg_id: int, rate_hz: float
    ) -> list[CommandResult]:
        """MAV_CMD_SET_MESSAGE_INTERVAL (rate in simulated Hz; 0 disables)."""
        interval_us = -1.0 if rate_hz <= 0 else 1e6 / rate_hz
        return await self.group(vids, mav.MAV_CMD_SET_MESSAGE_INTERVAL, (msg_id, interval_us))

    async def request_message(self, vids: Iterable[VehicleId], msg_id: int) -> list[CommandResult]:
        """MAV_CMD_REQUEST_MESSAGE."""
        return await self.group(vids, mav.MAV_CMD_REQUEST_MESSAGE, (msg_id,))
