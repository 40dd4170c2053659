"""What a fault type is: declared once, and everything else derived from the declaration.

A fault family module (``lidar.py``, ``odometry.py``) lists its ``FaultType`` entries in
``FAULT_TYPES``; ``catalog.py`` collects them. The scenario schema's union, the class list,
the magnitude field and unit, and the injector's dispatch all read these entries, so adding a
fault type is one entry plus its scenario YAML (docs/architecture.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, get_args

from fdd.faults.spec import FaultSpec

ActsOn = Literal["scan", "odometry"]


@dataclass(frozen=True)
class FaultType:
    """One fault type.

    ``apply`` is pure but for the ``rng`` draws and the per-run ``state`` it is handed:
    for ``acts_on="scan"`` it is ``apply(ranges (N,) m, angles (N,) rad, *, magnitude, spec,
    rng, state, r_inf) -> ranges``, on the raw scan before AMCL sees it; for
    ``acts_on="odometry"`` it is ``apply(pose (x m, y m, yaw rad), t, *, magnitude, spec, rng,
    state, r_inf) -> pose``, on the published odom -> base_link, ``t`` in s since the onset.
    """

    params: type[FaultSpec]  # its pydantic model; ``type: Literal[name]`` is its name
    label: str  # the class of the samples it is active at
    magnitude: str  # the field of ``params`` holding its magnitude
    unit: str  # of the magnitude ("" when it has none)
    acts_on: ActsOn
    apply: Callable[..., Any]
    new_state: Callable[[], Any] = lambda: None  # per-run mutable state, e.g. a held block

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
