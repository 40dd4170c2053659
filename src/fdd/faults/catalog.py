"""Every fault type, collected from the family modules, and what is derived from them.

``CLASSES`` is the canonical class order (Normal first, then each fault type's class in the
order the types are listed); training encodes labels in this order, so appending a type never
renumbers the others.
"""

from __future__ import annotations

from fdd.faults import lidar, odometry
from fdd.faults.base import NORMAL
from fdd.faults.registry import FaultType

FAULT_TYPES: dict[str, FaultType] = {
    t.name: t for family in (lidar, odometry) for t in family.FAULT_TYPES
}
CLASSES: tuple[str, ...] = tuple(dict.fromkeys([NORMAL, *(t.label for t in FAULT_TYPES.values())]))


def fault_type(name: str) -> FaultType:
    """The fault type called ``name``; a ValueError lists the known ones."""
    try:
        return FAULT_TYPES[name]
    except KeyError:
        raise ValueError(
            f"fault type must be one of {', '.join(FAULT_TYPES)}; got {name!r}"
        ) from None
