"""SHAP explanations of the final XGBoost model, as the paper's Fig. 2 (section V).

TreeExplainer gives exact SHAP values of the booster's raw (log-odds) output per class, on a
stratified sample of the test windows (``shap_windows`` in configs/train.yaml; the paper's
1,000). The global ranking is the mean |SHAP| summed over the class outputs (the length of a
stacked multi-class SHAP bar); each class's ranking is the mean |SHAP| of that class's output.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.atomic import atomic_path
from fdd.errors import DataContractError

VALUES_FILE = "shap_values.npz"
RANKING_FILE = "shap.json"


@dataclass(frozen=True)
class Explanation:
    features: list[str]
    classes: list[str]
    values: np.ndarray  # (windows, features, classes) SHAP values of the raw outputs
    data: np.ndarray  # (windows, features) the explained feature values
    labels: np.ndarray  # (windows,) true class of each window
    base_values: np.ndarray  # (classes,) expected raw output

    def per_class(self) -> pd.DataFrame:
        """Mean |SHAP| (features x classes)."""
        return pd.DataFrame(
            np.abs(self.values).mean(axis=0), index=self.features, columns=self.classes
        )

    def global_ranking(self) -> pd.Series:
        return self.per_class().sum(axis=1).sort_values(ascending=False)


def stratified_sample(labels: np.ndarray, n: int, seed: int) -> np.ndarray:
    """Sorted indices of ``n`` rows keeping each label's share (largest remainders); every
    row when there are at most ``n``."""
    labels = np.asarray(labels)
    if len(labels) <= n:
        return np.arange(len(labels))
    rng = np.random.default_rng(seed)
    names, counts = np.unique(labels, return_counts=True)
    exact = counts * n / len(labels)
    take = np.floor(exact).astype(int)
    take[np.argsort(take - exact)[: n - take.sum()]] += 1
    picked = [
        rng.choice(np.flatnonzero(labels == c), size=k, replace=False)
        for c, k in zip(names, take, strict=True)
    ]
    return np.sort(np.concatenate(picked))


def explain(
    model,
    features: list[str],
    classes: list[str],
    X: np.ndarray,
    labels: np.ndarray,
    seed: int,
    n_windows: int,
) -> Explanation:
    """SHAP values of ``model`` (an ``AllClasses`` XGBoost) on a stratified sample of
    ``n_windows`` rows of ``X``."""
    import shap

    idx = stratified_sample(labels, n_windows, seed)
    explainer = shap.TreeExplainer(model.model)
    values = np.asarray(explainer.shap_values(X[idx]), dtype=float)
    base = np.atleast_1d(np.asarray(explainer.expected_value, dtype=float))
    present = model.present_
    if values.ndim == 2:  # two classes: one logistic output, the log-odds of present[1]
        values = np.stack([-values, values], axis=-1)
        base = np.array([-base[0], base[0]])
    if values.shape[-1] != len(present):
        raise ValueError(f"SHAP gave {values.shape[-1]} outputs for {len(present)} classes")
    # The booster knows only the classes its training part held; absent ones explain nothing.
    full = np.zeros((len(idx), len(features), len(classes)))
    full_base = np.zeros(len(classes))
    full[:, :, present] = values
    full_base[present] = base
    return Explanation(list(features), list(classes), full, X[idx], labels[idx], full_base)


def save(exp: Explanation, exp_dir: Path, seed: int) -> None:
    exp_dir = Path(exp_dir)
    with atomic_path(exp_dir / VALUES_FILE) as tmp:
        with open(tmp, "wb") as f:
            np.savez_compressed(
                f,
                values=exp.values,
                data=exp.data,
                labels=exp.labels.astype(str),
                base_values=exp.base_values,
                features=np.array(exp.features),
                classes=np.array(exp.classes),
            )
    per_class = exp.per_class()
    ranking = {
        "model": "xgboost",
        "n_windows": len(exp.labels),
        "seed": seed,
        "windows_per_class": {c: int((exp.labels == c).sum()) for c in exp.classes},
        "global": _ranked(exp.global_ranking()),
        "per_class": {c: _ranked(per_class[c].sort_values(ascending=False)) for c in exp.classes},
    }
    with atomic_path(exp_dir / RANKING_FILE) as tmp:
        tmp.write_text(json.dumps(ranking, indent=2))


def load(exp_dir: Path) -> Explanation:
    path = Path(exp_dir) / VALUES_FILE
    if not path.exists():
        raise DataContractError(f"{path}: no SHAP values; the experiment has no XGBoost model")
    with np.load(path) as z:
        return Explanation(
            [str(f) for f in z["features"]],
            [str(c) for c in z["classes"]],
            z["values"],
            z["data"],
            z["labels"].astype(object),
            z["base_values"],
        )


def _ranked(s: pd.Series) -> list[dict]:
    return [{"feature": f, "mean_abs_shap": float(v)} for f, v in s.items()]
