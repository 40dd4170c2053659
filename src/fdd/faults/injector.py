"""A scenario's faults bound to one run: magnitudes drawn, random streams and state held.

Label rule: a sample's ``labels`` lists the classes of every fault active at it, in the
scenario's order; its ``label`` is the first of them (so the first-listed fault wins when two
are active), or Normal when none is.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fdd.config import (
    FAULT_CLASS,
    MAGNITUDE_FIELD,
    BeamLossFault,
    DropoutFault,
    Fault,
    GaussianNoiseFault,
    ImuDriftFault,
    Magnitude,
    RadialOffsetFault,
    ScenarioConfig,
    UniformRange,
)
from fdd.faults import lidar, odometry, schedule
from fdd.faults.base import NORMAL_LABEL, SampleLabel


def magnitude_of(spec: Fault) -> Magnitude:
    """The fault's magnitude as configured: a number or a range."""
    return getattr(spec, MAGNITUDE_FIELD[spec.type][0])


def draw(value: Magnitude, rng: np.random.Generator) -> float:
    """A fixed magnitude, or one drawn uniformly from its range."""
    if isinstance(value, UniformRange):
        return float(rng.uniform(*value.uniform))
    return float(value)


@dataclass
class BoundFault:
    """One fault of a run: its spec, its magnitude for this run, its stream and state."""

    spec: Fault
    magnitude: float
    rng: np.random.Generator
    beam_loss: lidar.BeamLossState = field(default_factory=lidar.BeamLossState)

    @property
    def cls(self) -> str:
        return FAULT_CLASS[self.spec.type]

    def active(self, t: float) -> bool:
        s = self.spec
        return schedule.active(
            t,
            onset=s.onset,
            duration=s.duration,
            interval=s.schedule.interval,
            on_time=s.schedule.duration,
        )

    def scan(self, ranges: np.ndarray, angles: np.ndarray, r_inf: float) -> np.ndarray:
        s, m = self.spec, self.magnitude
        if isinstance(s, GaussianNoiseFault):
            return lidar.gaussian_noise(ranges, m, self.rng, r_inf)
        if isinstance(s, DropoutFault):
            return lidar.dropout(ranges, m, self.rng, r_inf)
        if isinstance(s, RadialOffsetFault):
            return lidar.radial_offset(ranges, angles, m, r_inf)
        if isinstance(s, BeamLossFault):
            return lidar.beam_loss(ranges, m, self.rng, self.beam_loss, r_inf, s.hold_scans)
        return ranges

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray:
        s = self.spec
        if isinstance(s, ImuDriftFault):
            return odometry.imu_drift(pose, t - s.onset, self.magnitude, s.warmup)
        return pose


class ScenarioFaults:
    """The ``FaultModel`` of a scenario for one run.

    Each fault gets its own child of the run's fault stream, so adding a fault to a compound
    scenario does not change the draws of the others; magnitudes come from a further child.
    """

    def __init__(self, scenario: ScenarioConfig, rng: np.random.Generator, r_inf: float):
        self.scenario = scenario
        self.r_inf = r_inf
        magnitude_rng, *fault_rngs = rng.spawn(len(scenario.faults) + 1)
        self.faults = [
            BoundFault(spec, draw(magnitude_of(spec), magnitude_rng), r)
            for spec, r in zip(scenario.faults, fault_rngs, strict=True)
        ]
        self._lidar = [f for f in self.faults if not isinstance(f.spec, ImuDriftFault)]
        self._odom = [f for f in self.faults if isinstance(f.spec, ImuDriftFault)]

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray:
        for f in self._lidar:
            if f.active(t):
                ranges = f.scan(ranges, angles, self.r_inf)
        return ranges

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray:
        for f in self._odom:
            if f.active(t):
                pose = f.odometry(pose, t)
        return pose

    def label(self, t: float) -> SampleLabel:
        on = [f for f in self.faults if f.active(t)]
        if not on:
            return NORMAL_LABEL
        return SampleLabel(on[0].cls, tuple(f.cls for f in on), on[0].magnitude)
