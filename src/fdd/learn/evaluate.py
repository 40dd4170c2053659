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

from fdd.faults.base import NORMAL, UNKNOWN
from fdd.faults.schedule import EPS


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


def held_out_metrics(
    truth: list[str],
    predicted: np.ndarray,
    scores: np.ndarray,
    classes: list[str],
    *,
    run_id: np.ndarray,
    t_start: np.ndarray,
    t_end: np.ndarray,
    scenario: np.ndarray,
    episodes: dict[str, tuple[str, list[tuple[float, float]]]],
    stride_s: float,
    seed: int = 0,
) -> dict:
    """What fdd reports of windows a model never trained on (a test split, or another
    dataset): the classification metrics, their run-bootstrap intervals, false alarms per
    hour of Normal runs and the detection delay of every fault episode."""
    m = classification_metrics(truth, list(predicted), scores, classes)
    m["intervals"] = run_bootstrap(truth, list(predicted), run_id, classes, seed=seed)
    m["false_alarms_per_hour"] = false_alarms_per_hour(predicted, scenario, stride_s)
    m["detection_delay_s"] = detection_delays(run_id, t_start, t_end, predicted, episodes)
    return m


def run_bootstrap(
    y_true: np.ndarray,
    y_pred: np.ndarray,
    runs: np.ndarray,
    classes: list[str],
    *,
    n_boot: int = 2000,
    seed: int = 0,
    level: float = 0.95,
) -> dict:
    """95 % percentile intervals of macro-F1 and per-class F1 from a bootstrap over runs.

    Whole runs are resampled with replacement (their windows are not independent: a run's
    half-overlapping windows share samples, faults and room), each resample scored from the
    sum of its runs' confusion matrices. Macro-F1 averages the classes present in a
    resample's truth or predictions, as ``classification_metrics`` does; a class's interval
    is over the resamples that hold it (None when none does).
    """
    index = {c: i for i, c in enumerate(classes)}
    t = np.array([index[c] for c in y_true])
    p = np.array([index[c] for c in y_pred])
    ids, r = np.unique(np.asarray(runs, dtype=object).astype(str), return_inverse=True)
    k = len(classes)
    per_run = np.zeros((len(ids), k, k))
    np.add.at(per_run, (r, t, p), 1.0)
    rng = np.random.default_rng(seed)
    draws = rng.integers(len(ids), size=(n_boot, len(ids)))
    conf = per_run[draws].sum(axis=1)  # (n_boot, k, k): rows true, columns predicted
    tp = np.diagonal(conf, axis1=1, axis2=2)
    support, predicted = conf.sum(axis=2), conf.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        # Undefined (NaN) where a resample has the class neither in truth nor predicted.
        f1 = 2 * tp / (support + predicted)
    macro = np.nanmean(f1, axis=1)
    q = [(1 - level) / 2 * 100, (1 + level) / 2 * 100]

    def interval(x: np.ndarray) -> list[float] | None:
        x = x[np.isfinite(x)]
        return [float(v) for v in np.percentile(x, q)] if len(x) else None

    return {
        "level": level,
        "resamples": n_boot,
        "runs": len(ids),
        "macro_f1": interval(macro),
        "per_class": {c: interval(f1[:, i]) for i, c in enumerate(classes)},
    }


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


def fault_episodes(
    runs: dict[str, dict], run_id: np.ndarray, t_end: np.ndarray
) -> dict[str, tuple[str, list[tuple[float, float]]]]:
    """(class, ON phases) of the first fault of every faulty run among the scored windows
    (``run_id``, ``t_end`` s), from the run's own record (``RunMetadata.record()``), up to the
    end of its last scored window."""
    ends = pd.Series(t_end).groupby(np.asarray(run_id)).max()
    out = {}
    for run, end in ends.items():
        faults = runs[run]["faults"]
        if not faults:
            continue
        phases = [(a, min(b, end)) for a, b in faults[0]["phases"] if a < end - EPS]
        out[run] = (faults[0]["class"], phases)
    return out


def stride_seconds(t_start: np.ndarray, t_end: np.ndarray, size: int, stride: int) -> float:
    """The new data a window adds (s): ``stride`` samples at the data's own sample period."""
    return stride * float(np.median((np.asarray(t_end) - np.asarray(t_start)) / (size - 1)))


def false_alarms_per_hour(
    y_pred: np.ndarray, scenario: np.ndarray, stride_s: float
) -> float | None:
    """Windows of Normal-scenario runs predicted as a fault, per hour of those runs (each
    window adds ``stride_s`` s of new data, from ``stride_seconds``)."""
    normal = scenario == "normal"
    if not normal.any():
        return None
    hours = normal.sum() * stride_s / 3600.0
    return float((y_pred[normal] != NORMAL).sum() / hours)


def alarm_metrics(
    alarms: dict[str, list],
    decision: np.ndarray,
    *,
    run_id: np.ndarray,
    t_end: np.ndarray,
    scenario: np.ndarray,
    episodes: dict[str, tuple[str, list[tuple[float, float]]]],
    stride_s: float,
    window_s: float,
    n_boot: int = 2000,
    seed: int = 0,
) -> dict:
    """What an operator counts, from the decision layer's alarms (``fdd.learn.alarms``) on
    every run's windows and its per-window ``decision`` (the active alarm's class, or Normal).

    False alarms: raises in Normal runs, and in fault runs before the fault's first ON phase
    (all of a run that ended before it), per hour of that Normal driving (each window adds
    ``stride_s``), with a run-bootstrap 95 % interval and, with none raised, the rule of three's
    bound (3 / hours). A fault's episode is its scheduled span (first ON phase to last: an
    intermittent fault is present throughout), and its alarms are those active between its start
    and ``window_s`` after its end (the last windows holding its samples): the delay is from its
    start to the raise of the first alarm of its class (0 when one was already active), missed
    when none; isolation is the class of its first alarm; ``raised`` counts episodes with any
    alarm (a fault of whatever class), ``unknown`` those with an Unknown alarm;
    ``other_fault_share`` is the share of the episodes' windows whose decision was another
    fault."""
    run_id = np.asarray(run_id, dtype=object)
    ids = sorted(set(run_id))
    counted, hours = np.zeros(len(ids)), np.zeros(len(ids))
    records = []
    for k, run in enumerate(ids):
        mine = run_id == run
        raised = np.array([a.raised_at for a in alarms.get(run, [])])
        if run in episodes and episodes[run][1]:
            cls, phases = episodes[run]
            start, stop = phases[0][0], phases[-1][1]
            counted[k] = (raised < start).sum()
            hours[k] = (t_end[mine] < start).sum() * stride_s / 3600.0
            inside = mine & (t_end > start) & (t_end <= stop + window_s)
            d = decision[inside]
            records.append(
                _episode(run, cls, start, stop, alarms.get(run, []), window_s)
                | {"windows": int(inside.sum()),
                   "other_fault_windows": int(((d != NORMAL) & (d != cls)).sum())}
            )  # fmt: skip
        elif run in episodes or (scenario[mine] == "normal").all():
            # Normal driving throughout: a Normal run, or a fault run that ended (stuck, say)
            # before its fault began.
            counted[k] = len(raised)
            hours[k] = mine.sum() * stride_s / 3600.0
    total_h, total_n = float(hours.sum()), int(counted.sum())
    out: dict = {
        "normal_hours": total_h,
        "false_alarms": total_n,
        "false_alarms_per_hour": total_n / total_h if total_h else None,
        "false_alarms_interval": None,
        "false_alarms_bound": 3.0 / total_h if total_h and not total_n else None,
    }
    has = np.flatnonzero(hours > 0)
    if len(has):
        rng = np.random.default_rng(seed)
        draws = has[rng.integers(len(has), size=(n_boot, len(has)))]
        rates = counted[draws].sum(axis=1) / hours[draws].sum(axis=1)
        out["false_alarms_interval"] = [float(v) for v in np.percentile(rates, [2.5, 97.5])]
    out |= _episode_summary(records)
    out["per_class"] = {
        c: _episode_summary([r for r in records if r["class"] == c])
        for c in sorted({r["class"] for r in records})
    }
    out["episode_records"] = records
    return out


def _episode(run, cls, start, stop, alarms, window_s) -> dict:
    during = [a for a in alarms if a.raised_at <= stop + window_s
              and (a.cleared_at is None or a.cleared_at > start)]  # fmt: skip
    right = [a for a in during if a.cls == cls]
    return {
        "run_id": run,
        "class": cls,
        "start": start,
        "stop": stop,
        "delay_s": max(right[0].raised_at - start, 0.0) if right else None,
        "first_alarm": during[0].cls if during else None,
        "alarms": len(during),
        "unknown": any(a.cls == UNKNOWN for a in during),
    }


def _episode_summary(records: list[dict]) -> dict:
    delays = [r["delay_s"] for r in records if r["delay_s"] is not None]
    windows = sum(r["windows"] for r in records)
    return {
        "episodes": len(records),
        "missed": sum(r["delay_s"] is None for r in records),
        "delay_median_s": float(np.median(delays)) if delays else None,
        "delay_p90_s": float(np.percentile(delays, 90)) if delays else None,
        "isolated": sum(r["first_alarm"] == r["class"] for r in records),
        "raised": sum(r["alarms"] > 0 for r in records),  # as some fault, known or not
        "unknown": sum(r["unknown"] for r in records),
        "alarms_per_episode": float(np.mean([r["alarms"] for r in records])) if records else None,
        "other_fault_share": sum(r["other_fault_windows"] for r in records) / windows
        if windows
        else None,
    }


def alarm_rate(m: dict) -> str:
    """False alarms per hour as fdd prints them (``alarm_metrics``' output): the rate, its
    interval and the hours behind it; with none raised, the rule of three's bound."""
    hours = m["normal_hours"]
    if not hours:
        return "-"
    if not m["false_alarms"]:
        return f"0 in {hours:.2g} h (< {m['false_alarms_bound']:.2g}/h)"
    lo, hi = m["false_alarms_interval"]
    rate = m["false_alarms_per_hour"]
    return f"{rate:.2g} [{lo:.2g}, {hi:.2g}] ({m['false_alarms']} in {hours:.2g} h)"
