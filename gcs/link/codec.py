"""MAVLink 2 codec objects for the swarmgcs dialect: one parser per remote peer, optional signing.

Both the control center and the simulated vehicles build their codecs here so the wire format
(dialect, protocol version, signing policy) is defined in exactly one place.
"""

from __future__ import annotations

import os
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any

from gcs.link.dialect import swarmgcs as dialect

MAVLink = dialect.MAVLink
MAVLinkMessage = dialect.MAVLink_message
# A decoded message as handlers see it: its fields are attributes pymavlink sets per message
# type at run time, which no static type describes (handlers read them by name).
Received = Any


def new_codec(src_system: int, src_component: int) -> dialect.MAVLink:
    """A MAVLink 2 codec that never raises on bad input (robust parsing) and sends v2 frames."""
    mav = dialect.MAVLink(None, srcSystem=src_system, srcComponent=src_component)
    mav.robust_parsing = True
    return mav


def pack(mav: dialect.MAVLink, msg: MAVLinkMessage) -> bytes:
    """Encode one frame and advance the sequence number (pymavlink only does that in send())."""
    data = bytes(msg.pack(mav))
    mav.seq = (mav.seq + 1) % 256
    return data


def enable_signing(
    mav: dialect.MAVLink,
    key: bytes,
    link_id: int = 0,
    sign_outgoing: bool = True,
    allow_unsigned: Callable[[dialect.MAVLink, int], bool] | None = None,
) -> None:
    """Sign outgoing frames and require valid signatures on incoming ones.

    `allow_unsigned(mav, msgid)` may admit specific unsigned messages (e.g. RADIO_STATUS);
    by default every unsigned or badly signed frame surfaces as BAD_DATA and is dropped.
    """
    if len(key) != 32:
        raise ValueError(f"signing key must be 32 bytes, got {len(key)}")
    mav.signing.secret_key = bytes(key)
    mav.signing.link_id = link_id
    mav.signing.sign_outgoing = sign_outgoing
    mav.signing.allow_unsigned_callback = allow_unsigned
    mav.signing.timestamp = 0


def load_or_create_key(path: str | Path) -> bytes:
    """Read a 32-byte signing key (mode must be 0600); create one with 0600 if missing."""
    key_path = Path(path).expanduser()
    if not key_path.exists():
        # Two processes (control center and fleet) may start together: write a private temp
        # file, then link it into place; whoever loses the race reads the winner's key.
        key_path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        tmp = key_path.with_name(f".{key_path.name}.{os.getpid()}.tmp")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as fh:
            fh.write(os.urandom(32))
        try:
            os.link(tmp, key_path)
        except FileExistsError:
            pass
        finally:
            tmp.unlink()
    mode = stat.S_IMODE(key_path.stat().st_mode)
    if mode & 0o077:
        raise PermissionError(f"signing key {key_path} has mode {oct(mode)}; it must be 0600")
    key = key_path.read_bytes()
    if len(key) != 32:
        raise ValueError(f"signing key {key_path} must hold 32 bytes, has {len(key)}")
    return key
