"""Multi-rate timing in whole physics steps, so the loop never tests float time with ``%``."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from fdd.timing import substeps


class Tick(NamedTuple):
    """One event instant: physics steps to advance first, then which loops fire (a tuple: a
    run makes 15,000 of them)."""

    steps: int
    encoder: bool
    control: bool
    lidar: bool


@dataclass(frozen=True)
class EventClock:
    """Schedules encoder, control and LiDAR ticks on the physics step grid."""

    dt: float
    encoder_every: int
    control_every: int
    lidar_every: int

    @classmethod
    def from_rates(
        cls, dt: float, encoder_hz: float, control_hz: float, lidar_hz: float
    ) -> EventClock:
        return cls(
            dt=dt,
            encoder_every=substeps(1.0 / encoder_hz, dt),
            control_every=substeps(1.0 / control_hz, dt),
            lidar_every=substeps(1.0 / lidar_hz, dt),
        )

    def n_steps(self, duration: float) -> int:
        """Physics steps in ``duration`` s, rounded down to a whole LiDAR period."""
        n_scans = math.floor(duration / (self.lidar_every * self.dt) + 1e-9)
        return n_scans * self.lidar_every

    def ticks(self, n_steps: int) -> Iterator[Tick]:
        """Event ticks from step 0 (every loop fires, nothing to step) to ``n_steps``, in order."""
        periods = (self.encoder_every, self.control_every, self.lidar_every)
        steps = np.unique(np.concatenate([np.arange(0, n_steps + 1, p) for p in periods]))
        gaps = np.diff(steps, prepend=0).tolist()
        fires = [(steps % p == 0).tolist() for p in periods]
        return map(Tick, gaps, *fires)
