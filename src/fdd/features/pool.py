"""The feature pool: every family imported, so every feature registered, in a fixed order.

The order is the families' (``registry.FAMILIES``: lidar, pose, residual, temporal, map,
redundancy) and,
inside each, the order of registration; it is the column order of the features table.
``docs/features.md`` is generated from it (``python -m fdd.features.pool``).
"""

from __future__ import annotations

import numpy as np

from fdd.features import lidar, map, pose, redundancy, residual, temporal  # noqa: F401
from fdd.features.base import Batch
from fdd.features.registry import FAMILIES, FEATURES, Feature

# Family by family in FAMILIES' order (imports register in theirs), then by registration.
_POOL = {name: f for family in FAMILIES for name, f in FEATURES.items() if f.family == family}


def pool() -> dict[str, Feature]:
    """Every registered feature by name, in pool order."""
    return _POOL


def compute(
    batch: Batch, names: list[str] | None = None, *, strict: bool = True
) -> dict[str, np.ndarray]:
    """Feature values (W,) for every feature of the pool (or ``names``).

    Every feature is finite by construction (guarded ratios, zero for degenerate windows);
    a non-finite value is a bug and raises, naming the feature. ``strict=False`` lets NaN
    through, for sources that lack some inputs (a recorded bag without fdd's internals).
    """
    out = {}
    for name in names or list(_POOL):
        values = np.asarray(_POOL[name].fn(batch), dtype=np.float64)
        if values.shape != (batch.n,):
            raise ValueError(f"feature {name!r} returned shape {values.shape}, not ({batch.n},)")
        bad = ~np.isfinite(values)
        if strict and bad.any():
            raise FloatingPointError(f"feature {name!r} is not finite in {bad.sum()} windows")
        out[name] = values
    return out


def markdown() -> str:
    """docs/features.md's body: every feature with its formula, by family."""
    lines = [
        f"{len(_POOL)} features in {len(FAMILIES)} families; the "
        f"{sum(f.predecessor for f in _POOL.values())} marked * are the predecessor's "
        "selected features under their names.",
    ]
    for family, title in FAMILIES.items():
        members = [f for f in _POOL.values() if f.family == family]
        lines += ["", f"## {title} ({len(members)})", "", "| feature | formula |", "|---|---|"]
        for f in members:
            star = " *" if f.predecessor else ""
            formula = f.formula.replace("|", "\\|")
            lines.append(f"| `{f.name}`{star} | {formula} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown())
