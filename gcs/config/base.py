"""Shared pydantic base for every scenario model: strict, immutable, unit-named fields."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class StrictModel(BaseModel):
    """Unknown keys are an error (a typo must never be silently ignored); models are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)
