"""How a feature is declared: by name, with its family and formula.

A feature is a vectorised function ``Batch -> (W,)``. Family modules register theirs with the
``feature`` decorator (or ``register`` for generated ones) at import; this module imports no
family, so the families depend on it and not the other way round. ``pool.py`` imports the
families and is what everyone else reads.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fdd.features.base import Batch

FAMILIES = {
    "lidar": "LiDAR beam statistics and geometry",
    "pose": "Pose, localisation and uncertainty",
    "residual": "Sensor disagreement, residuals and drift",
    "temporal": "Command-response consistency and temporal diagnostics",
    "map": "Scan against the map",
    "redundancy": "Cross-checks between the sensors' estimates of the motion",
}


@dataclass(frozen=True)
class Feature:
    name: str
    family: str
    formula: str
    fn: Callable[[Batch], np.ndarray]
    predecessor: bool  # one of the predecessor's 49 selected features, under its name


FEATURES: dict[str, Feature] = {}


def register(name: str, family: str, formula: str, fn, predecessor: bool = False) -> None:
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {set(FAMILIES)}; got {family!r}")
    if name in FEATURES:
        raise ValueError(f"feature {name!r} registered twice")
    FEATURES[name] = Feature(name, family, formula, fn, predecessor)


def feature(name: str, family: str, formula: str | None = None, predecessor: bool = False):
    """Register the decorated ``Batch -> (W,)`` function; its formula is ``formula`` or, for
    one too long for a decorator line, the function's docstring."""

    def wrap(fn):
        text = formula if formula is not None else " ".join(inspect.cleandoc(fn.__doc__).split())
        register(name, family, text, fn, predecessor)
        return fn

    return wrap


_STATS = {
    "mean": ("mean", lambda y, b: y.mean(axis=1)),
    "std": ("std", lambda y, b: y.std(axis=1)),
    "median": ("median", lambda y, b: np.median(y, axis=1)),
    "min": ("min", lambda y, b: y.min(axis=1)),
    "max": ("max", lambda y, b: y.max(axis=1)),
    "absmax": ("max |.|", lambda y, b: np.abs(y).max(axis=1)),
    "absmean": ("mean |.|", lambda y, b: np.abs(y).mean(axis=1)),
    "last": ("last value", lambda y, b: y[:, -1]),
    "range": ("max - min", lambda y, b: y.max(axis=1) - y.min(axis=1)),
}


def register_stats(
    prefix: str, family: str, what: str, signal, stats: tuple[str, ...], skip=()
) -> None:
    """Window statistics of one derived signal ``signal(batch) -> (W, T)``, each a feature
    named ``<prefix>_<stat>`` (names in ``skip`` are registered elsewhere, by hand)."""
    from fdd.features.base import slope_t

    for stat in stats:
        name = f"{prefix}_{stat}"
        if name in skip:
            continue
        if stat == "slope":
            register(name, family, f"Slope_t of {what}", lambda b: slope_t(signal(b), b.t))
        else:
            label, fn = _STATS[stat]
            register(name, family, f"{label} of {what}", lambda b, fn=fn: fn(signal(b), b))
