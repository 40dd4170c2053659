"""A dataset card's own settings (``configs/card.yaml``), read by ``fdd info --card``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

from pydantic import Field

from fdd.config.load import load_model
from fdd.params import Strict
from fdd.paths import CONFIG_DIR


class CardConfig(Strict):
    license: Annotated[str, Field(min_length=1)]  # a URL or an SPDX id


def load_card_config(path: Path | None = None) -> CardConfig:
    """Load ``configs/card.yaml`` (or ``path``)."""
    return load_model(CardConfig, Path(path or CONFIG_DIR / "card.yaml"))
