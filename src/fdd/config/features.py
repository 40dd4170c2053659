"""Window settings (``configs/features.yaml``): the one home read by ``fdd features`` and
``fdd train``, so both cut the runs into the same windows."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field

from fdd.config.load import load_model
from fdd.params import Strict
from fdd.paths import CONFIG_DIR

# pure: the paper's, windows of one label only; last: every window, its last sample's label;
# majority: every window, its most frequent label; fault_active: every window, its last
# sample's label when each fault counts over its whole scheduled span (features/windows.py).
POLICIES = ("pure", "last", "majority", "fault_active")


class WindowConfig(Strict):
    size: Annotated[int, Field(ge=4)]  # samples
    stride: Annotated[int, Field(ge=1)]  # samples
    policy: Literal[POLICIES]


class FeaturesConfig(Strict):
    window: WindowConfig


def load_features_config(path: Path | None = None, overrides: dict | None = None) -> FeaturesConfig:
    """Load ``configs/features.yaml`` (or ``path``), with optional nested overrides."""
    return load_model(FeaturesConfig, Path(path or CONFIG_DIR / "features.yaml"), overrides)
