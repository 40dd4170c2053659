"""Shared test checks."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np


def assert_deterministic(fn: Callable[[int], dict[str, np.ndarray]], seed: int = 0) -> None:
    """``fn(seed)`` gives identical arrays for the same seed and different ones for another."""
    first, again, other = fn(seed), fn(seed), fn(seed + 1)
    assert first.keys() == again.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
    assert any(not np.array_equal(first[k], other[k]) for k in first), "seed has no effect"


def train_args(campaign: Path, *extra: str) -> list[str]:
    """``fdd train``'s arguments for the demo runs in ``campaign/raw``: 3 folds, 2 trials
    (``extra`` may override them; the last value of an option wins)."""
    return [
        "train",
        "--data",
        str(campaign / "raw"),
        "--features",
        str(campaign / "w.parquet"),
        "--folds",
        "3",
        "--trials",
        "2",
        "--artifacts",
        str(campaign / "artifacts"),
        *extra,
    ]


def run_train(campaign: Path, *extra: str):
    """``fdd train`` on the demo runs in ``campaign/raw`` (``train_args``), in process."""
    from typer.testing import CliRunner

    from fdd.cli import app

    return CliRunner().invoke(app, train_args(campaign, *extra))
