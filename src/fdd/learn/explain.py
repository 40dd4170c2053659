"""SHAP explanations of the final XGBoost model, as the paper's Fig. 2 (section V).

TreeExplainer gives exact SHAP values of the booster's raw (log-odds) output per class, on a
stratified sample of the test windows (``shap_windows`` in configs/train.yaml; the paper's
1,000). The global ranking is the mean |SHAP| over the windows and the model's class outputs
(the paper's Fig. 2 and the predecessor's definition); each class's ranking is the mean |SHAP|
of that class's output. ``fdd.learn.artifacts`` stores them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd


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
        """Mean |SHAP| over the windows and the class outputs the model has (a class absent
        from its training part has no output, so it does not dilute the mean)."""
        per = self.per_class()
        return per.loc[:, per.to_numpy().any(axis=0)].mean(axis=1).sort_values(ascending=False)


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
