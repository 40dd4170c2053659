"""A scenario's faults bound to one run: magnitudes drawn, random streams and state held.

Label rule: a sample's ``labels`` lists the classes of every fault active at it, in the
scenario's order; its ``label`` is the first of them (so the first-listed fault wins when two
are active), or Normal when none is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fdd.faults import schedule
from fdd.faults.base import NORMAL_LABEL, SampleLabel
from fdd.faults.catalog import fault_type
from fdd.faults.registry import FaultContext, FaultType
from fdd.faults.spec import FaultSpec, Magnitude, UniformRange, draw


def magnitude_of(spec: FaultSpec) -> Magnitude:
    """The fault's magnitude as configured: a number or a range."""
    return getattr(spec, fault_type(spec.type).magnitude)


@dataclass
class BoundFault:
    """One fault of a run: its spec and type, its magnitude for this run, stream and state."""

    spec: FaultSpec
    kind: FaultType
    magnitude: float
    rng: np.random.Generator
    state: Any = field(default=None)
    timing: dict = field(init=False)  # the spec's schedule, as ``fdd.faults.schedule`` takes it

    def __post_init__(self) -> None:
        s = self.spec
        self.timing = {"onset": s.onset, "duration": s.duration,
                       "interval": s.schedule.interval, "on_time": s.schedule.duration}  # fmt: skip

    @property
    def cls(self) -> str:
        return self.kind.label

    def active(self, t: float) -> bool:
        return schedule.active(t, **self.timing)

    def apply(self, value: np.ndarray, arg, ctx: FaultContext) -> np.ndarray:
        """The fault on a scan (``arg``: beam angles) or a pose (``arg``: t in s)."""
        return self.kind.apply(value, arg, self, ctx)


class ScenarioFaults:
    """The ``FaultModel`` of a scenario's list of faults for one run.

    Each fault gets its own child of the run's fault stream, so adding a fault to a compound
    scenario does not change the draws of the others; magnitudes come from a further child.
    """

    def __init__(self, faults: Sequence[FaultSpec], rng: np.random.Generator, ctx: FaultContext):
        self.ctx = ctx
        magnitude_rng, *fault_rngs = rng.spawn(len(faults) + 1)
        self.faults = []
        for spec, r in zip(faults, fault_rngs, strict=True):
            kind = fault_type(spec.type)
            magnitude = draw(magnitude_of(spec), magnitude_rng)
            self.faults.append(BoundFault(spec, kind, magnitude, r, kind.new_state()))
        self._scan = [f for f in self.faults if f.kind.acts_on == "scan"]
        self._odom = [f for f in self.faults if f.kind.acts_on == "odometry"]
        self._imu = [f for f in self.faults if f.kind.imu is not None]

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray:
        for f in self._scan:
            if f.active(t):
                ranges = f.apply(ranges, angles, self.ctx)
        return ranges

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray:
        for f in self._odom:
            if f.active(t):
                pose = f.apply(pose, t - f.spec.onset, self.ctx)
        return pose

    def imu(self, acc: np.ndarray, gyro: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        for f in self._imu:
            if f.active(t):
                acc, gyro = f.kind.imu(acc, gyro, f)
        return acc, gyro

    def label(self, t: float) -> SampleLabel:
        on = [f for f in self.faults if f.active(t)]
        if not on:
            return NORMAL_LABEL
        return SampleLabel(on[0].cls, tuple(f.cls for f in on), on[0].magnitude)

    def episodes(self, end: float) -> list[dict]:
        """Per fault, in the scenario's order: its type, class, magnitude for this run, and
        every ON phase (start, stop s) before ``end``: what a detector should catch."""
        return [
            {
                "type": f.spec.type,
                "class": f.cls,
                "magnitude": f.magnitude,
                "fixed": not isinstance(magnitude_of(f.spec), UniformRange),
                "phases": [list(p) for p in schedule.on_phases(end, **f.timing)],
                **self._spec(f),
            }
            for f in self.faults
        ]

    def _spec(self, f: BoundFault) -> dict:
        """The magnitude as a multiple of the profile's specification for it, when it has one
        (``spec``: its config path, ``spec_value``, ``spec_multiple``)."""
        value = (self.ctx.specs or {}).get(f.kind.spec) if f.kind.spec else None
        if not value:
            return {}
        return {"spec": f.kind.spec, "spec_value": value, "spec_multiple": f.magnitude / value}
