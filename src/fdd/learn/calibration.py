"""Calibrated class probabilities: temperature scaling, and how calibrated a set of them is.

Boosted trees are confident far beyond their accuracy on runs unlike their training runs, and
the decision layer (``fdd.learn.alarms``) multiplies window probabilities into evidence, so an
overconfident window weighs as several. Temperature scaling (Guo et al. 2017) divides every
log-probability by one T fitted on held-out runs: for XGBoost's softmax, log p equals the
margin up to a per-row constant, so this is its margin scaled, and it serves any model.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import log_softmax

FLOOR = 1e-12  # probabilities below this are taken as this: log(0) has no temperature
ECE_BINS = 15  # equal-width confidence bins (Guo et al. 2017)
LOG_T_BOUNDS = (-3.0, 5.0)  # T from 0.05 to 148: a search range, far wider than fitted values


def tempered(scores: np.ndarray, temperature: float) -> np.ndarray:
    """``scores`` (n, k) rows of probabilities, as softmax(log p / T)."""
    logp = np.log(np.clip(np.asarray(scores, dtype=float), FLOOR, 1.0))
    return np.exp(log_softmax(logp / temperature, axis=1))


def fit_temperature(scores: np.ndarray, y: np.ndarray, weights: np.ndarray | None = None) -> float:
    """The T minimising the (weighted) negative log-likelihood of the classes ``y`` (indices)
    under ``tempered(scores, T)``. ``weights`` are the training's sample weights, so the
    calibrated probabilities keep the class prior the model was fitted for."""
    logp = np.log(np.clip(np.asarray(scores, dtype=float), FLOOR, 1.0))
    y = np.asarray(y)
    w = np.ones(len(y)) if weights is None else np.asarray(weights, dtype=float)
    rows = np.arange(len(y))

    def nll(log_t: float) -> float:
        return float(-(w * log_softmax(logp / np.exp(log_t), axis=1)[rows, y]).sum() / w.sum())

    best = minimize_scalar(nll, bounds=LOG_T_BOUNDS, method="bounded", options={"xatol": 1e-4})
    return float(np.exp(best.x))


def reliability(scores: np.ndarray, y: np.ndarray, bins: int = ECE_BINS) -> list[dict]:
    """The reliability diagram's bins of top-class confidence: edges, windows, mean
    confidence and accuracy (None for an empty bin)."""
    scores = np.asarray(scores, dtype=float)
    conf = scores.max(axis=1)
    right = scores.argmax(axis=1) == np.asarray(y)
    edges = np.linspace(0.0, 1.0, bins + 1)
    at = np.clip(np.searchsorted(edges, conf, side="left") - 1, 0, bins - 1)
    out = []
    for b in range(bins):
        mine = at == b
        n = int(mine.sum())
        out.append(
            {
                "low": float(edges[b]),
                "high": float(edges[b + 1]),
                "windows": n,
                "confidence": float(conf[mine].mean()) if n else None,
                "accuracy": float(right[mine].mean()) if n else None,
            }
        )
    return out


def expected_calibration_error(scores: np.ndarray, y: np.ndarray, bins: int = ECE_BINS) -> float:
    """sum over bins of (windows in bin / windows) x |accuracy - confidence|."""
    table = reliability(scores, y, bins)
    n = sum(b["windows"] for b in table)
    return float(
        sum(b["windows"] * abs(b["accuracy"] - b["confidence"]) for b in table if b["windows"]) / n
    )


def calibration_summary(scores: np.ndarray, y: np.ndarray, temperature: float) -> dict:
    """ECE and reliability bins of ``scores`` before and after the temperature, for a report."""
    after = tempered(scores, temperature)
    return {
        "windows": len(y),
        "ece_before": expected_calibration_error(scores, y),
        "ece_after": expected_calibration_error(after, y),
        "reliability_before": reliability(scores, y),
        "reliability_after": reliability(after, y),
    }
