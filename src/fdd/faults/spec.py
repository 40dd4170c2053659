"""What every fault's parameters share: a magnitude (fixed or drawn per run), when the fault
exists (onset, duration) and its on/off schedule. Each fault type extends ``FaultSpec``."""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import model_validator

from fdd.params import NonNegativeFloat, PositiveFloat, Strict


class UniformRange(Strict):
    """A magnitude drawn per run, uniformly in [low, high], from the run's fault stream."""

    uniform: tuple[float, float]

    @model_validator(mode="after")
    def _ordered(self) -> UniformRange:
        if self.uniform[0] > self.uniform[1]:
            raise ValueError(f"uniform must be [low, high] with low <= high; got {self.uniform}")
        return self


Magnitude = float | UniformRange


def draw(value: Magnitude, rng: np.random.Generator) -> float:
    """A fixed magnitude, or one drawn uniformly from its range."""
    if isinstance(value, UniformRange):
        return float(rng.uniform(*value.uniform))
    return float(value)


def check_range(
    name: str,
    value: Magnitude,
    lo: float,
    hi: float = math.inf,
    *,
    open_lo: bool = False,
    open_hi: bool = False,
) -> None:
    """Raise ValueError naming ``name`` unless every value ``value`` can take lies in the
    interval (closed unless ``open_lo`` / ``open_hi``)."""
    a, b = value.uniform if isinstance(value, UniformRange) else (value, value)
    bad_lo = a <= lo if open_lo else a < lo
    bad_hi = b >= hi if open_hi else b > hi
    if bad_lo or bad_hi:
        left, right = "(" if open_lo else "[", ")" if open_hi else "]"
        raise ValueError(f"{name} must lie in {left}{lo:g}, {hi:g}{right}; got {value}")


class ScheduleConfig(Strict):
    """``always``, or ``periodic``: OFF ``interval`` s, then ON ``duration`` s, repeated."""

    mode: Literal["always", "periodic"]
    interval: NonNegativeFloat | None = None
    duration: PositiveFloat | None = None

    @model_validator(mode="after")
    def _fields_match_mode(self) -> ScheduleConfig:
        periodic = self.interval is not None and self.duration is not None
        if self.mode == "periodic" and not periodic:
            raise ValueError("a periodic schedule needs interval and duration (s)")
        if self.mode == "always" and (self.interval is not None or self.duration is not None):
            raise ValueError("an always schedule takes no interval or duration")
        return self


ALWAYS = ScheduleConfig(mode="always")


class FaultSpec(Strict):
    """Fields every fault has: when it exists (onset, duration) and its on/off schedule."""

    onset: NonNegativeFloat = 0.0  # s from the start of the run
    duration: PositiveFloat | None = None  # s from the onset; None: to the end of the run
    schedule: ScheduleConfig = ALWAYS
