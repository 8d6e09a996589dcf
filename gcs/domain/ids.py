"""Vehicle identity: system ids are one byte, so a vehicle is (link, sysid)."""

from __future__ import annotations

from typing import NamedTuple


class VehicleId(NamedTuple):
    """A vehicle on one of the control center's links; text form 'LINK-SYSID' (e.g. '0-101')."""

    link: int
    sysid: int

    def __str__(self) -> str:
        return f"{self.link}-{self.sysid}"

    @property
    def numeric(self) -> int:
        """One integer per vehicle across links (planners key vehicles by int)."""
        return self.link * 256 + self.sysid

    @classmethod
    def from_numeric(cls, value: int) -> VehicleId:
        """Inverse of numeric."""
        return cls(int(value) // 256, int(value) % 256)

    @classmethod
    def parse(cls, text: str) -> VehicleId:
        """Inverse of str(); a bare number means link 0. ValueError names the bad text."""
        parts = text.strip().split("-")
        try:
            if len(parts) == 1:
                link, sysid = 0, int(parts[0])
            elif len(parts) == 2:
                link, sysid = int(parts[0]), int(parts[1])
            else:
                raise ValueError
        except ValueError:
            raise ValueError(f"vehicle id {text!r} is not 'LINK-SYSID' or 'SYSID'") from None
        if not (link >= 0 and 1 <= sysid <= 255):
            raise ValueError(f"vehicle id {text!r}: link >= 0 and 1 <= sysid <= 255 required")
        return cls(link, sysid)
