"""Shared pieces of the recipe schema: the strict base model, bounded numbers, key-path errors."""

from __future__ import annotations

from typing import Annotated

from pydantic import AfterValidator, BaseModel, ConfigDict, Field

SYNTHESIS_METHODS = ("hinf", "musyn", "pd", "quasi_pd", "pid")

# Largest magnitude accepted for any number of a recipe: far beyond every physical value,
# small enough that squares and products stay finite.
_HUGE = 1e12
AT_MARK = "\x1f"  # separates the key path from the problem in errors of cross-section checks


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, frozen=True)


def at(path: str, problem: str) -> ValueError:
    """An error of a cross-section check, located at ``path`` (read by the loader)."""
    return ValueError(f"{AT_MARK}{path}{AT_MARK}{problem}")


def _bounded(value: float) -> float:
    if abs(value) > _HUGE:
        raise ValueError(f"must have a magnitude of at most {_HUGE:g}")
    return float(value)


Real = Annotated[float, AfterValidator(_bounded)]
Positive = Annotated[float, Field(gt=0), AfterValidator(_bounded)]
NonNegative = Annotated[float, Field(ge=0), AfterValidator(_bounded)]
Fraction = Annotated[float, Field(gt=0, lt=1)]
Vector3 = Annotated[list[Real], Field(min_length=3, max_length=3)]
Seed = Annotated[int, Field(ge=0, le=2**63 - 1)]
