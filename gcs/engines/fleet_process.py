"""The simulated fleet as a child process (`swarmgcs sim ...`), started and stopped cleanly.

The control center and the simulator never share a process in the product: they only meet
over UDP, and the simulator's physics must not compete with the control center for the GIL.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import BinaryIO


class FleetProcess:
    """`python -m gcs.apps.cli sim SCENARIO --gcs HOST:PORT ...` with SIGTERM-then-kill shutdown."""

    def __init__(
        self,
        scenario: str | Path,
        gcs: tuple[str, int],
        time_scale: float | None = None,
        api_base_port: int | None = None,
        overrides: Sequence[str] = (),
        log_path: str | Path | None = None,
        extra_args: Sequence[str] = (),
        own_session: bool = False,
    ) -> None:
        self.args = [
            sys.executable,
            "-m",
            "gcs.apps.cli",
            "sim",
            str(scenario),
            "--gcs",
            f"{gcs[0]}:{gcs[1]}",
        ]
        if time_scale is not None:
            self.args += ["--time-scale", repr(float(time_scale))]
        if api_base_port is not None:
            self.args += ["--api-base-port", str(api_base_port)]
        for ov in overrides:
            self.args += ["--set", ov]
        self.args += list(extra_args)
        self.log_path = Path(log_path) if log_path else None
        # own_session: a terminal's Ctrl-C does not reach the fleet, so the parent can still
        # make the vehicles hold before it stops them (the demo)
        self.own_session = own_session
        self.proc: subprocess.Popen[bytes] | None = None
        self._log: BinaryIO | None = None

    def start(self) -> FleetProcess:
        """Spawn the simulator (its output goes to log_path, or is discarded)."""
        if self.log_path is not None:
            self.log_path.parent.mkdir(parents=True, exist_ok=True)
            self._log = open(self.log_path, "ab")  # noqa: SIM115 - closed in stop()
        out = self._log if self._log is not None else subprocess.DEVNULL
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        self.proc = subprocess.Popen(
            self.args,
            stdout=out,
            stderr=subprocess.STDOUT,
            env=env,
            start_new_session=self.own_session,
        )
        return self

    @property
    def running(self) -> bool:
        """True while the child lives."""
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout_s: float = 5.0) -> int | None:
        """SIGTERM, wait, then SIGKILL; returns the exit code."""
        code = None
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.send_signal(signal.SIGTERM)
                try:
                    self.proc.wait(timeout_s)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(timeout_s)
            code = self.proc.returncode
        if self._log is not None:
            with contextlib.suppress(OSError):
                self._log.close()
            self._log = None
        return code

    def kill(self) -> None:
        """SIGKILL at once (fault-injection tests)."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(5.0)

    def wait_exit(self, timeout_s: float) -> int | None:
        """Wait for the child to end on its own."""
        if self.proc is None:
            return None
        deadline = time.monotonic() + timeout_s
        while self.proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.05)
        return self.proc.poll()

    def __enter__(self) -> FleetProcess:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
