"""Domain randomisation: sim-config parameters drawn per run from ranges a profile gives.

A profile's ``randomise`` section maps a dotted path into the sim config to a draw
(``lidar.noise_std: {uniform: [0.001, 0.006]}``). Each run draws every parameter from its own
seed, so a run is still a pure function of its spec, and each path from its own stream (the
run seed and the path's CRC), so adding a parameter never moves the others' values. The drawn
config carries the ranges and, in ``drawn``, what was drawn: both are in the run's config hash
and metadata, so any result can be sliced by them (Tobin et al. 2017; Peng et al. 2018).
"""

from __future__ import annotations

import math
import zlib
from typing import Any, TypeVar

import numpy as np
from pydantic import model_validator

from fdd.params import Strict

# A SimConfig (its ``randomise`` and ``drawn`` fields); bound to the base, so that this module,
# which sim.py imports for ``Draw``, need not import sim.py back.
Config = TypeVar("Config", bound=Strict)

KINDS = ("uniform", "log_uniform", "integers", "scale")


class Draw(Strict):
    """One parameter per run: uniform or log-uniform in [low, high], integers in [low, high]
    inclusive, or ``scale``: one uniform factor on the profile's value (every element of a
    list, e.g. AMCL's four alphas), recorded as the factor."""

    uniform: tuple[float, float] | None = None
    log_uniform: tuple[float, float] | None = None
    integers: tuple[int, int] | None = None
    scale: tuple[float, float] | None = None

    @model_validator(mode="after")
    def _one_range(self) -> Draw:
        given = [k for k in KINDS if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {', '.join(KINDS)}; got {given or 'none'}")
        low, high = self.bounds
        if low > high:
            raise ValueError(f"{self.kind} must be [low, high] with low <= high; got {[low, high]}")
        if self.kind in ("log_uniform", "scale") and low <= 0:
            raise ValueError(f"{self.kind} must be positive; got {[low, high]}")
        return self

    @property
    def kind(self) -> str:
        return next(k for k in KINDS if getattr(self, k) is not None)

    @property
    def bounds(self) -> tuple[float, float]:
        return getattr(self, self.kind)

    def sample(self, rng: np.random.Generator) -> float:
        low, high = self.bounds
        if self.kind == "integers":
            return int(rng.integers(low, high + 1))
        if self.kind == "log_uniform":
            return math.exp(rng.uniform(math.log(low), math.log(high)))
        return float(rng.uniform(low, high))


def _parent(data: dict, path: str) -> tuple[dict, str]:
    """The mapping holding ``path``'s last key, and that key; KeyError naming the missing part."""
    *heads, leaf = path.split(".")
    node = data
    for i, key in enumerate(heads):
        node = node.get(key) if isinstance(node, dict) else None
        if not isinstance(node, dict):
            raise KeyError(".".join(heads[: i + 1]))
    if leaf not in node:
        raise KeyError(path)
    return node, leaf


def check_paths(data: dict[str, Any], draws: dict[str, Draw]) -> None:
    """Every path names a number of the draw's kind (a list of numbers for ``scale``)."""
    for path, draw in draws.items():
        try:
            node, leaf = _parent(data, path)
        except KeyError as exc:
            raise ValueError(f"randomise: {path}: the sim config has no {exc.args[0]!r}") from None
        value = node[leaf]
        values = value if isinstance(value, list) and draw.kind == "scale" else [value]
        numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)
        if not numbers or (draw.kind == "integers") != isinstance(value, int):
            want = {"integers": "an integer", "scale": "a float or a list of floats"}
            raise ValueError(
                f"randomise: {path}: {draw.kind} draws {want.get(draw.kind, 'a float')}; "
                f"the config's value is {value!r}"
            )


def _apply(data: dict[str, Any], path: str, draw: Draw, value: float) -> None:
    node, leaf = _parent(data, path)
    if draw.kind == "scale":
        old = node[leaf]
        node[leaf] = [v * value for v in old] if isinstance(old, list) else old * value
    else:
        node[leaf] = value


def with_values(cfg: Config, values: dict[str, float]) -> Config:
    """``cfg`` with ``values`` (path -> drawn value or factor) applied and recorded in
    ``drawn``; a ValueError names the path whose value breaks the config."""
    data = cfg.model_dump(mode="json")
    for path, value in values.items():
        _apply(data, path, cfg.randomise[path], value)
    data["drawn"] = dict(values)
    return type(cfg).model_validate(data)


def draw_world(cfg: Config, seed: int) -> Config:
    """The config of the run with ``seed``: every ``randomise`` path drawn; ``cfg`` itself
    when it randomises nothing or is already one run's draw."""
    if not cfg.randomise or cfg.drawn:
        return cfg
    values = {
        path: draw.sample(np.random.default_rng([seed, zlib.crc32(path.encode())]))
        for path, draw in cfg.randomise.items()
    }
    return with_values(cfg, values)


def corners(cfg: Strict) -> None:
    """Validate the config with every range at its low end, then at its high end, so a range
    that breaks the config (``max_particles`` below ``min_particles``) fails at load, not in
    the run that happens to draw it."""
    for end in (0, 1):
        with_values(cfg, {p: d.bounds[end] for p, d in cfg.randomise.items()})
