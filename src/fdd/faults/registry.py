"""What a fault type is: declared once, and everything else derived from the declaration.

A fault family module (``lidar.py``, ``odometry.py``) lists its ``FaultType`` entries in
``PAPER_TYPES`` (the paper's) and ``PHYSICAL_TYPES``; ``catalog.py`` collects them. The
scenario schema's union, the class list, the magnitude field and unit, and the injector's
dispatch all read these entries, so adding a fault type is one entry plus its scenario YAML
(docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, get_args

from fdd.faults.spec import FaultSpec

ActsOn = Literal["scan", "odometry"]


@dataclass(frozen=True)
class FaultContext:
    """What a fault needs to know of the robot: the no-return value and the wheelbase."""

    r_inf: float  # m, stored for no return
    wheelbase: float  # m, between the wheels' contact points
    specs: dict[str, float] | None = None  # profile value per ``FaultType.spec`` path ("imu.x")


@dataclass(frozen=True)
class FaultType:
    """One fault type.

    ``apply(value, arg, fault, ctx)`` is pure but for the draws from ``fault.rng`` and the
    per-run ``fault.state``; ``fault`` (an ``injector.BoundFault``) also holds this run's
    ``magnitude`` and the ``spec``. For ``acts_on="scan"``, ``value`` is the raw ranges (N,) m
    before AMCL sees them and ``arg`` the beam angles (N,) rad; for ``acts_on="odometry"``,
    ``value`` is the published odom -> base_link pose (x m, y m, yaw rad) and ``arg`` the time
    in s since the onset. ``ctx`` is the robot they act on (a ``FaultContext``).
    ``imu(acc, gyro, fault)``, when given, is what the fault does to the IMU's readings
    ((3,) m/s^2 and (3,) rad/s, body frame): a sensor fault shows in the sensor.
    """

    params: type[FaultSpec]  # its pydantic model; ``type: Literal[name]`` is its name
    label: str  # the class of the samples it is active at
    magnitude: str  # the field of ``params`` holding its magnitude
    unit: str  # of the magnitude ("" when it has none)
    acts_on: ActsOn
    apply: Callable[..., Any]
    new_state: Callable[[], Any] = lambda: None  # per-run mutable state, e.g. a held block
    imu: Callable[..., Any] | None = None
    # The profile value the magnitude is a multiple of, as "section.field" of the sim config
    # (the sensor's specification: an IMU's turn-on bias spread, the wheels' systematic error).
    spec: str | None = None

    @property
    def name(self) -> str:
        (name,) = get_args(self.params.model_fields["type"].annotation)
        return name

    def __post_init__(self) -> None:
        if self.magnitude not in self.params.model_fields:
            raise ValueError(
                f"fault type {self.name!r}: magnitude field {self.magnitude!r} is not a field "
                f"of {self.params.__name__}"
            )
