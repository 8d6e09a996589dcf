"""Minimal PNG encoder (8-bit RGB, zlib) for map layers: no imaging library on the hot path."""

from __future__ import annotations

import struct
import zlib

import numpy as np
from numpy.typing import ArrayLike

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    crc = zlib.crc32(kind + data) & 0xFFFFFFFF
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)


def encode_png(rgb: ArrayLike, px_per_cell: int = 1) -> bytes:
    """(H, W, 3) uint8 -> PNG bytes; each pixel becomes a px_per_cell square (nearest)."""
    img = np.asarray(rgb, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] != 3 or img.shape[0] == 0 or img.shape[1] == 0:
        raise ValueError(f"encode_png needs an (H, W, 3) image, got shape {img.shape}")
    if px_per_cell > 1:
        img = np.repeat(np.repeat(img, px_per_cell, axis=0), px_per_cell, axis=1)
    h, w, _ = img.shape
    rows = np.concatenate([np.zeros((h, 1), dtype=np.uint8), img.reshape(h, w * 3)], axis=1)
    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    return (
        PNG_SIGNATURE
        + _chunk(b"IHDR", ihdr)
        + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 6))
        + _chunk(b"IEND", b"")
    )
