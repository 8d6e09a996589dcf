"""The MAVLink parameter protocol for one vehicle over its `ParamTable`.

PARAM_VALUE frames are packed with the vectorized packer: a PARAM_REQUEST_LIST is a few dozen
frames per vehicle, and a GCS connecting to a whole fleet asks every vehicle at once. They
leave ten to a datagram. A PARAM_SET from another peer (MAVProxy, MAVSDK on the API port) is
echoed to the control center too, so its view of the vehicle stays current.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from gcs.link.dialect import swarmgcs as mavlink
from vehicles_sim.link.context import Address, Outbox, VehicleLink
from vehicles_sim.link.framing import VectorPacker
from vehicles_sim.params import ParamTable

FRAMES_PER_DATAGRAM = 10


class ParamProtocol:
    """PARAM_REQUEST_LIST / PARAM_REQUEST_READ / PARAM_SET for one vehicle."""

    def __init__(
        self, table: ParamTable, link: VehicleLink, packer: VectorPacker, out: Outbox
    ) -> None:
        self.table = table
        self.link = link
        self.packer = packer
        self.out = out

    def frames(self, ks: list[int]) -> list[bytes]:
        """PARAM_VALUE frames for table indices ks, on consecutive sequence numbers."""
        table, link = self.table, self.link
        n = len(ks)
        seq0 = link.next_seq(n)
        cols = {
            "param_id": [table.name(k).encode() for k in ks],
            "param_value": [table.value(k) for k in ks],
            "param_type": mavlink.MAV_PARAM_TYPE_REAL32,
            "param_count": len(table),
            "param_index": ks,
        }
        seqs = (np.arange(n) + seq0) & 0xFF
        frames = self.packer.pack(cols, seqs, np.full(n, link.sysid), 1, link.signed)
        return [link.sign(f) for f in frames] if link.signed else frames

    def on_request_list(self, msg: Any, addr: Address) -> None:
        """Every parameter, in index order."""
        frames = self.frames(list(range(len(self.table))))
        for k in range(0, len(frames), FRAMES_PER_DATAGRAM):
            self.out.send(b"".join(frames[k : k + FRAMES_PER_DATAGRAM]), addr)

    def on_request_read(self, msg: Any, addr: Address) -> None:
        """One parameter by index (>= 0) or by name; unknown ones get no answer."""
        if msg.param_index >= 0:
            k = msg.param_index if msg.param_index < len(self.table) else None
        else:
            k = self.table.find(msg.param_id)
        if k is not None:
            self.out.send(self.frames([k])[0], addr)

    def on_set(self, msg: Any, addr: Address) -> None:
        """Set and echo the value now in force; a refusal also gets a STATUSTEXT."""
        k, reason = self.table.set(msg.param_id, float(msg.param_value))
        if reason:
            self.out.text(reason, mavlink.MAV_SEVERITY_WARNING, addr)
        if k is not None:
            frame = self.frames([k])[0]
            self.out.send(frame, addr)
            if addr != self.out.gcs_addr and not reason:
                self.out.send(frame, self.out.gcs_addr)
