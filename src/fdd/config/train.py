"""The training config (``configs/train.yaml``): protocol, folds, trials, models, spaces.

Model and feature-family names are plain strings here: the registries live above the configs
(``fdd.learn.models.MODELS``, ``fdd.features.registry.FAMILIES``), and
``fdd.learn.models.load_train_config`` checks them against those, so a model added there is
accepted with no edit here.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field

from fdd.config.load import load_model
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


class MagnitudeConfig(Strict):
    """The per-class magnitude regressors' XGBoost parameters (fixed, not tuned)."""

    n_estimators: Annotated[int, Field(ge=1)]
    max_depth: Annotated[int, Field(ge=1)]
    learning_rate: PositiveFloat
    subsample: Annotated[float, Field(gt=0, le=1)]


class AlarmConfig(Strict):
    """The decision layer (``fdd.learn.alarms``), fitted on training runs only."""

    false_alarms_per_hour: PositiveFloat  # the budget its raise threshold is chosen for
    clear_at: Annotated[float, Field(gt=0, lt=1)]  # P(fault) at or below which an alarm clears
    unknown_share: Annotated[float, Field(ge=0, lt=1)]  # of the budget, kept for Unknown
    # What the Unknown channel's score reads (fdd.learn.novelty).
    novelty_features: Literal["selected_and_cross_checks", "selected", "all"]


class PruneSteps(Strict):
    """When one model's trials may be pruned, in its steps (boosting rounds, epochs)."""

    warmup: Annotated[int, Field(ge=0)]  # steps every trial runs before it may be pruned
    interval: Annotated[int, Field(ge=1)]  # steps between two looks at its held-out loss


class PruningConfig(Strict):
    """The median stopping rule on the trials of models that report a held-out loss."""

    startup_trials: Annotated[int, Field(ge=1)]  # complete trials before any is pruned
    models: dict[str, PruneSteps]  # by search-space key; a model not named is not pruned


class TrainConfig(Strict):
    protocol: Literal["grouped", "paper"]
    folds: Annotated[int, Field(ge=2, le=20)]
    trials: Annotated[int, Field(ge=1)]
    models: Annotated[list[str], Field(min_length=1)]
    families: Annotated[list[str], Field(min_length=1)]  # feature families selection may use
    exclude: list[str]  # feature names (fnmatch patterns) left out of every family: an ablation
    seed: Annotated[int, Field(ge=0)]
    test_fraction: Annotated[float, Field(gt=0, lt=1)]
    validation_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_fraction: Annotated[float, Field(gt=0, lt=1)]
    early_stopping_rounds: Annotated[int, Field(ge=1)]
    normal_weight: PositiveFloat
    selection: SelectionConfig
    shap_windows: Annotated[int, Field(ge=1)]  # test windows SHAP explains (stratified)
    magnitude: MagnitudeConfig
    alarms: AlarmConfig
    pruning: PruningConfig
    spaces: dict[str, dict[str, Range]]  # per model's search-space key
    fixed: dict[str, dict[str, Num | str | bool]]  # untuned parameters, by the same key


DEFAULT_TRAIN_CONFIG = CONFIG_DIR / "train.yaml"


def read_train_config(path: Path | None = None, overrides: dict | None = None) -> TrainConfig:
    """Parse ``configs/train.yaml`` (or ``path``) with optional overrides; the model names
    are checked by ``fdd.learn.models.load_train_config``, which is what callers use."""
    return load_model(TrainConfig, Path(path or DEFAULT_TRAIN_CONFIG), overrides)
