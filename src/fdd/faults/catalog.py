"""Every fault type, collected from the family modules, and what is derived from them.

``CLASSES`` is the canonical class order: Normal first, then each fault type's class in the
order the types are listed (the families in this module's order, then each family's entries).
Training encodes labels in this order, and every experiment stores its class list, so a new
class only renumbers the classes listed after it, in trainings made after it.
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
