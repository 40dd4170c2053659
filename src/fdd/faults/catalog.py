"""Every fault type, collected from the family modules, and what is derived from them.

``CLASSES`` is the canonical class order: Normal first, then each fault type's class in the
order the types are listed: the paper's types of every family (``PAPER_TYPES``, families in
this module's order), then the physical ones (``PHYSICAL_TYPES``), each family's entries in
its order. Training encodes labels in this order, and every experiment stores its class list,
so a new type (appended to ``PHYSICAL_TYPES``) renumbers no class of an older training.
"""

from __future__ import annotations

from fdd.faults import lidar, odometry
from fdd.faults.base import NORMAL
from fdd.faults.registry import FaultType

FAULT_TYPES: dict[str, FaultType] = {
    t.name: t
    for group in ("PAPER_TYPES", "PHYSICAL_TYPES")
    for family in (lidar, odometry)
    for t in getattr(family, group)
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


def fault_specs(cfg) -> dict[str, float]:
    """Each fault type's specification under the sim config ``cfg``, by its ``spec`` path."""
    out = {}
    for t in FAULT_TYPES.values():
        if t.spec:
            section, name = t.spec.split(".")
            out[t.spec] = float(getattr(getattr(cfg, section), name))
    return out
