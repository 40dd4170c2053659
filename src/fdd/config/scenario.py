"""Fault scenarios (``configs/scenarios/*.yaml``): a class, its faults, runs and run length.

The faults' union, and the classes a scenario may declare, come from the fault registry
(``fdd.faults.catalog``): a new fault type needs no edit here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal, Union

from pydantic import ConfigDict, Field, model_validator

from fdd.config.load import read_yaml, validate
from fdd.errors import ConfigError
from fdd.faults.base import NORMAL
from fdd.faults.catalog import CLASSES, FAULT_TYPES
from fdd.params import PositiveFloat, Strict
from fdd.paths import CONFIG_DIR

SCENARIO_DIR = CONFIG_DIR / "scenarios"

Fault = Annotated[
    Union[tuple(t.params for t in FAULT_TYPES.values())],  # noqa: UP007 (built from the registry)
    Field(discriminator="type"),
]


class ScenarioConfig(Strict):
    """One fault scenario: its class, its faults, and the default runs and run length."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    name: str
    description: str
    class_: Literal[CLASSES] = Field(alias="class")
    runs: Annotated[int, Field(ge=1)]
    duration: PositiveFloat  # s per run
    faults: list[Fault]

    @model_validator(mode="after")
    def _class_matches(self) -> ScenarioConfig:
        expected = FAULT_TYPES[self.faults[0].type].label if self.faults else NORMAL
        if self.class_ != expected:
            raise ValueError(
                f"class must be {expected!r}, the class of the first listed fault "
                f"(or Normal when there is none); got {self.class_!r}"
            )
        return self

    @property
    def compound(self) -> bool:
        return len(self.faults) > 1


def scenario_names() -> list[str]:
    """Scenario names: the file names in ``configs/scenarios`` without ``.yaml``."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def load_scenario(name_or_path: str | Path) -> ScenarioConfig:
    """A scenario by name (``configs/scenarios/<name>.yaml``) or by path."""
    path = Path(name_or_path)
    if path.suffix not in (".yaml", ".yml"):
        path = SCENARIO_DIR / f"{name_or_path}.yaml"
        if not path.is_file():
            raise ConfigError(
                f"unknown scenario {str(name_or_path)!r}; known: {', '.join(scenario_names())}"
            )
    data = read_yaml(path)
    if data.setdefault("name", path.stem) != path.stem:
        raise ConfigError(
            f"{path}: name: must be the file name {path.stem!r}; got {data['name']!r}"
        )
    return validate(ScenarioConfig, path, data)


def describe_faults(scenario: ScenarioConfig) -> str:
    """The faults of a scenario in one line: type, magnitude with its unit, schedule."""
    parts = []
    for f in scenario.faults:
        kind = FAULT_TYPES[f.type]
        value = getattr(f, kind.magnitude)
        shown = f"U{list(value.uniform)}" if hasattr(value, "uniform") else f"{value:g}"
        text = f"{f.type} {kind.magnitude}={shown}{(' ' + kind.unit) if kind.unit else ''}"
        if f.schedule.mode == "periodic":
            text += f", OFF {f.schedule.interval:g} s / ON {f.schedule.duration:g} s"
        if f.onset:
            text += f", onset {f.onset:g} s"
        if f.duration is not None:
            text += f", for {f.duration:g} s"
        parts.append(text)
    return "; ".join(parts) or "none"
