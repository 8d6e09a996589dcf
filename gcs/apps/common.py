"""Small parsing helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import logging


def host_port(text: str) -> tuple[str, int]:
    """'HOST:PORT' (or ':PORT' / 'PORT' for 127.0.0.1) -> (host, port); argparse-friendly errors."""
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = "127.0.0.1", text
    host = host or "127.0.0.1"
    try:
        value = int(port)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: port must be an integer") from None
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"{text!r}: port must be in 0..65535")
    return host, value


def positive_float(text: str) -> float:
    """A float > 0 (time scales, rates)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be > 0")
    return value


def setup_logging(level: str = "INFO") -> None:
    """One log format for every process."""
    logging.basicConfig(
        level=getattr(logging, level.upper(), logging.INFO),
        format="%(asctime)s %(levelname).1s %(name)s: %(message)s",
        datefmt="%H:%M:%S",
    )
