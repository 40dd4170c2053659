"""Metrics of a set of window predictions: macro-F1 first, then the rest (DESIGN section 6)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.metrics import (
    accuracy_score,
    confusion_matrix,
    f1_score,
    precision_recall_fscore_support,
    roc_auc_score,
)

NORMAL = "Normal"


def classification_metrics(
    y_true: np.ndarray, y_pred: np.ndarray, scores: np.ndarray, classes: list[str]
) -> dict:
    """Macro-F1, accuracy, per-class precision / recall / F1 / support, the confusion matrix
    (rows true, columns predicted, in ``classes`` order) and one-vs-rest ROC AUC.

    ``scores`` is (n, len(classes)), summing to 1 per row.
    """
    p, r, f, s = precision_recall_fscore_support(y_true, y_pred, labels=classes, zero_division=0)
    out = {
        # Over the classes present in the truth or the predictions (scikit-learn's default),
        # so a fold whose validation runs lack a class is not scored on it.
        "macro_f1": float(f1_score(y_true, y_pred, average="macro", zero_division=0)),
        "accuracy": float(accuracy_score(y_true, y_pred)),
        "per_class": {
            c: {
                "precision": float(p[i]),
                "recall": float(r[i]),
                "f1": float(f[i]),
                "support": int(s[i]),
            }
            for i, c in enumerate(classes)
        },
        "confusion": confusion_matrix(y_true, y_pred, labels=classes).tolist(),
        "classes": list(classes),
    }
    auc = {}
    for i, c in enumerate(classes):
        positive = np.asarray(y_true) == c
        if positive.any() and not positive.all():
            auc[c] = float(roc_auc_score(positive, scores[:, i]))
    out["roc_auc"] = auc
    out["roc_auc_macro"] = float(np.mean(list(auc.values()))) if auc else float("nan")
    return out


def detection_delays(
    run_id: np.ndarray,
    t_start: np.ndarray,
    t_end: np.ndarray,
    y_pred: np.ndarray,
    episodes: dict[str, tuple[str, list[tuple[float, float]]]],
) -> list[dict]:
    """One record per fault episode (run, class, ON phase start and stop): seconds from its
    start to the end of the first window that overlaps it and is predicted as its class
    (None when none is). ``scored`` is False when no scored window overlaps the episode at
    all (a short ON phase has no pure window), so it cannot count as missed."""
    out = []
    for run, (cls, phases) in episodes.items():
        mine = run_id == run
        for start, stop in phases:
            overlap = mine & (t_end > start) & (t_start < stop)
            hits = np.flatnonzero(overlap & (y_pred == cls))
            delay = float(t_end[hits].min() - start) if len(hits) else None
            out.append(
                {
                    "run_id": run,
                    "class": cls,
                    "start": start,
                    "stop": stop,
                    "delay_s": delay,
                    "scored": bool(overlap.any()),
                }
            )
    return out


def fault_episodes(df: pd.DataFrame) -> dict[str, tuple[str, list[tuple[float, float]]]]:
    """(class, ON phases) of the first fault of every faulty run among the windows ``df``
    (run_id, scenario, t_end), up to the run's last window."""
    from fdd.config import load_scenario, scenario_names
    from fdd.faults.schedule import on_phases

    known = set(scenario_names())
    ends = df.groupby("run_id")["t_end"].max()
    out = {}
    for run, scenario in df[["run_id", "scenario"]].drop_duplicates().itertuples(index=False):
        if scenario not in known:
            continue
        s = load_scenario(scenario)
        if not s.faults:
            continue
        f = s.faults[0]
        phases = on_phases(
            float(ends[run]),
            onset=f.onset,
            duration=f.duration,
            interval=f.schedule.interval,
            on_time=f.schedule.duration,
        )
        out[run] = (s.class_, phases)
    return out


def false_alarms_per_hour(
    y_pred: np.ndarray, scenario: np.ndarray, stride_s: float
) -> float | None:
    """Windows of Normal-scenario runs predicted as a fault, per hour of those runs (each
    window adds ``stride_s`` s of new data)."""
    normal = scenario == "normal"
    if not normal.any():
        return None
    hours = normal.sum() * stride_s / 3600.0
    return float((y_pred[normal] != NORMAL).sum() / hours)
