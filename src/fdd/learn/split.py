"""Train / validation / test splits.

``grouped`` (the default and the headline): every split is by run, so no run has windows on
both sides. ``paper``: the paper's random stratified split of windows and plain k-fold; windows
of one run, overlapping by half, land on both sides, so its scores leak and every output that
shows them says ``leaky: true``.
"""

from __future__ import annotations

import warnings

import numpy as np
from sklearn.model_selection import KFold, StratifiedGroupKFold, train_test_split

from fdd.errors import DataContractError

PROTOCOLS = ("grouped", "paper")


def holdout_runs(runs: dict[str, str], fraction: float, seed: int) -> set[str]:
    """Test run ids: ``fraction`` of each scenario's runs (at least one when it has two)."""
    rng = np.random.default_rng(seed)
    by_scenario: dict[str, list[str]] = {}
    for run, scenario in sorted(runs.items()):
        by_scenario.setdefault(scenario, []).append(run)
    test = set()
    for members in by_scenario.values():
        k = round(fraction * len(members))
        if len(members) >= 2:
            k = min(max(k, 1), len(members) - 1)
        test.update(rng.permutation(members)[:k].tolist())
    return test


def test_split(
    protocol: str,
    y: np.ndarray,
    groups: np.ndarray,
    scenarios: np.ndarray,
    fraction: float,
    seed: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Indices of the training and test windows."""
    idx = np.arange(len(y))
    if protocol == "paper":
        return _window_split(y, fraction, seed)
    runs = dict(zip(groups.tolist(), scenarios.tolist(), strict=True))
    test = holdout_runs(runs, fraction, seed)
    is_test = np.isin(groups, list(test))
    return idx[~is_test], idx[is_test]


def folds(
    protocol: str, y: np.ndarray, groups: np.ndarray, n_folds: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Outer cross-validation folds (positions into y): by run, or the paper's plain k-fold."""
    if protocol == "paper":
        kf = KFold(n_folds, shuffle=True, random_state=seed)
        return list(kf.split(y))
    n_runs = len(np.unique(groups))
    if n_runs < n_folds:
        raise DataContractError(
            f"{n_runs} training runs cannot make {n_folds} folds by run; lower --folds or "
            "simulate more runs"
        )
    sgkf = StratifiedGroupKFold(n_folds, shuffle=True, random_state=seed)
    with warnings.catch_warnings():  # small classes get fewer folds; that is expected here
        warnings.filterwarnings("ignore", message="The least populated class")
        return list(sgkf.split(np.zeros(len(y)), y, groups))


def holdout(
    protocol: str, y: np.ndarray, groups: np.ndarray, fraction: float, seed: int
) -> tuple[np.ndarray, np.ndarray]:
    """A (fit, held-out) split of positions into y, by run under ``grouped``."""
    idx = np.arange(len(y))
    if protocol == "paper":
        return _window_split(y, fraction, seed)
    n_splits = max(2, round(1 / fraction))
    if len(np.unique(groups)) < n_splits:
        n_splits = len(np.unique(groups))
    if n_splits < 2:
        raise DataContractError("a grouped hold-out needs at least two runs")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The least populated class")
        splitter = StratifiedGroupKFold(n_splits, shuffle=True, random_state=seed)
        return next(splitter.split(idx, y, groups))


def _window_split(y: np.ndarray, fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The paper's random window split, stratified by class when every class has two
    windows (a small fold of a tiny campaign may hold a class once)."""
    _, counts = np.unique(y, return_counts=True)
    stratify = y if counts.min() >= 2 else None
    idx = np.arange(len(y))
    return tuple(train_test_split(idx, test_size=fraction, stratify=stratify, random_state=seed))
