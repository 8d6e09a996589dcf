"""Emulated network impairments (section 6.2.5: tau_gc, tau_cg, tau_ca) and the MAVLink link."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from gcs.config.base import StrictModel


class LinkImpairment(StrictModel):
    """One direction of one link: delay (fixed, or uniform random in [0, delay_s]) and loss."""

    delay_s: float = Field(0.0, ge=0.0, le=60.0)
    delay_mode: Literal["fixed", "random"] = "fixed"
    loss: float = Field(0.0, ge=0.0, le=1.0)


Direction = Literal["gc", "cg", "ca", "ac"]


class NetworkConfig(StrictModel):
    """Defaults for every link and direction; tau_* override one direction.

    gc: UGV -> control center (status), cg: control center -> UGV (control sequences),
    ca: control center -> UAV (centre / setpoints), ac: UAV -> control center (telemetry).
    Delays are in simulated seconds.
    """

    delay_s: float = Field(0.0, ge=0.0, le=60.0)
    delay_mode: Literal["fixed", "random"] = "fixed"
    loss: float = Field(0.0, ge=0.0, le=1.0)
    tau_gc: LinkImpairment | None = None
    tau_cg: LinkImpairment | None = None
    tau_ca: LinkImpairment | None = None
    tau_ac: LinkImpairment | None = None

    def impairment(self, direction: Direction) -> LinkImpairment:
        """The impairment that applies to one direction (override or the defaults)."""
        override = getattr(self, f"tau_{direction}")
        if override is not None:
            return override
        return LinkImpairment(delay_s=self.delay_s, delay_mode=self.delay_mode, loss=self.loss)


class SigningConfig(StrictModel):
    """MAVLink 2 signing; key file is 32 raw bytes, mode 0600, generated when missing."""

    enabled: bool = False
    key_file: str = "~/.config/swarmgcs/signing.key"
    allow_unsigned: bool = False


class LinkConfig(StrictModel):
    """Where the control center listens and how liveness and failsafes are judged."""

    gcs_host: str = "127.0.0.1"
    gcs_port: int = Field(14550, ge=1, le=65535)
    heartbeat_timeout_s: float = Field(3.5, gt=0.0)
    gcs_failsafe_timeout_s: float = Field(5.0, gt=0.0)
    uav_failsafe_action: Literal["loiter", "rtl"] = "loiter"
    signing: SigningConfig = SigningConfig()
