"""The seed split: tuning and evaluation runs never share a seed, so never share a world.

Everything random in a run (UGV and UAV spawn, a random search world and its prior, link
delays and losses, the optimizers' streams) is drawn from the run's seed, so two runs with
different seeds see different worlds. Tuning happens on the tuning range; a number in the
README comes from the evaluation range only (docs/evaluation.md):

- tuning:     seeds TUNING_START + i,     i < TUNING_SIZE     (1000 ... 9999)
- evaluation: seeds EVALUATION_START + i, i < EVALUATION_SIZE (1,000,000 ... 1,099,999)
- base:       the pre-split rule, SeedSequence(base, spawn_key=(i,)) (ad-hoc sweeps; the bench
              scripts' small seeds 0-999 and these derived seeds are where the shipped defaults
              were tuned, so a derived seed that falls in the evaluation range is refused)

Run i of a split is the same seed in every experiment (common random numbers across
configurations and across experiments), and a prefix is stable: --runs 5 runs the first 5
seeds of --runs 20.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

SeedSplit = Literal["tuning", "evaluation", "base"]
SPLITS: tuple[SeedSplit, ...] = ("tuning", "evaluation", "base")

TUNING_START = 1000
TUNING_SIZE = 9000
EVALUATION_START = 1_000_000
EVALUATION_SIZE = 100_000
SEED_MASK = 0x7FFFFFFF  # seeds stay positive 31-bit integers: valid everywhere a seed goes

_RANGES: dict[str, tuple[int, int]] = {
    "tuning": (TUNING_START, TUNING_START + TUNING_SIZE),
    "evaluation": (EVALUATION_START, EVALUATION_START + EVALUATION_SIZE),
}


def split_range(split: SeedSplit) -> tuple[int, int]:
    """[start, stop) of a named split's seeds."""
    if split not in _RANGES:
        raise ValueError(f"split {split!r} has no fixed range (known: tuning, evaluation)")
    return _RANGES[split]


def derive_seed(base_seed: int, index: int) -> int:
    """The index-th seed of a base seed (the "base" split)."""
    if index < 0:
        raise ValueError(f"run index must be >= 0, got {index}")
    ss = np.random.SeedSequence(int(base_seed) % 2**64, spawn_key=(int(index),))
    return int(ss.generate_state(1, dtype=np.uint32)[0]) & SEED_MASK


def split_seeds(split: SeedSplit, runs: int, base_seed: int = 0) -> list[int]:
    """The first `runs` seeds of a split."""
    if runs < 1:
        raise ValueError(f"runs must be >= 1, got {runs}")
    if split == "base":
        seeds = [derive_seed(base_seed, i) for i in range(runs)]
        leaked = [s for s in seeds if split_of(s) == "evaluation"]
        if leaked:
            raise ValueError(
                f"base seed {base_seed} derives evaluation seed(s) {leaked}: pick another base"
            )
        return seeds
    start, stop = split_range(split)
    if runs > stop - start:
        raise ValueError(f"the {split} split has {stop - start} seeds, {runs} asked for")
    return list(range(start, start + runs))


def split_of(seed: int) -> SeedSplit | None:
    """Which fixed range a seed lies in (None: neither, e.g. a derived or hand-picked seed)."""
    for name, (start, stop) in _RANGES.items():
        if start <= seed < stop:
            return name  # type: ignore[return-value]
    return None
