"""The training config (``configs/train.yaml``): protocol, folds, trials, models, spaces.

Model names are checked against the model registry (``fdd.learn.models.MODELS``), so a model
added there is accepted here with no edit.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from fdd.config.load import load_model
from fdd.learn.models import MODELS
from fdd.params import PositiveFloat, Strict
from fdd.paths import CONFIG_DIR

Num = int | float
Range = tuple[Num, Num] | tuple[Num, Num, Num | Literal["log"]]


class RankerConfig(Strict):
    """The XGBoost that ranks features by gain for selection (not a tuned model)."""

    n_estimators: Annotated[int, Field(ge=1)]
    max_depth: Annotated[int, Field(ge=1)]
    learning_rate: PositiveFloat
    subsample: Annotated[float, Field(gt=0, le=1)]
    colsample_bytree: Annotated[float, Field(gt=0, le=1)]


class SelectionConfig(Strict):
    threshold: Annotated[float, Field(gt=0, le=1)]  # |Pearson| above which one of a pair goes
    k: Annotated[int, Field(ge=1)]  # features kept by importance
    ranker: RankerConfig


def _known_models(names) -> None:
    unknown = [m for m in names if m not in MODELS]
    if unknown:
        raise ValueError(f"models must be among {', '.join(MODELS)}; got {unknown}")


class TrainConfig(Strict):
    protocol: Literal["grouped", "paper"]
    folds: Annotated[int, Field(ge=2, le=20)]
    trials: Annotated[int, Field(ge=1)]
    models: Annotated[list[str], Field(min_length=1)]
    seed: Annotated[int, Field(ge=0)]
    test_fraction: Annotated[float, Field(gt=0, lt=1)]
    validation_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_rounds: Annotated[int, Field(ge=1)]
    normal_weight: PositiveFloat
    selection: SelectionConfig
    shap_windows: Annotated[int, Field(ge=1)]  # test windows SHAP explains (stratified)
    spaces: dict[str, dict[str, Range]]
    fixed: dict[str, dict[str, Num | str | bool]]  # untuned parameters, per model

    @field_validator("models")
    @classmethod
    def _models_known(cls, v: list[str]) -> list[str]:
        _known_models(v)
        return v

    @field_validator("spaces", "fixed")
    @classmethod
    def _keys_known(cls, v: dict) -> dict:
        _known_models(v)
        return v

    @model_validator(mode="after")
    def _spaces_for_models(self) -> TrainConfig:
        missing = [m for m in self.models if MODELS[m].space not in self.spaces]
        if missing:
            raise ValueError(f"spaces must define every model in models; missing {missing}")
        return self

    def params(self, model: str, tuned: dict) -> dict:
        """A model's parameters: the tuned ones and the config's fixed ones."""
        return tuned | self.fixed.get(MODELS[model].space, {})


def load_train_config(path: Path | None = None, overrides: dict | None = None) -> TrainConfig:
    """Load ``configs/train.yaml`` (or ``path``), with optional overrides."""
    return load_model(TrainConfig, Path(path or CONFIG_DIR / "train.yaml"), overrides)
