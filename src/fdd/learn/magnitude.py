"""The fault's size beside its class: one gradient-boosted regressor per fault class, trained on
that class's windows of the training runs, target the run's magnitude (offset m, noise sigma m,
dropout probability, beam-loss percent, drift m/s^2; the fault type's own unit), or for a
physical fault its multiple of the sensor's specification (``SPEC``: what a size means to
whoever knows the unit) where every training run of the class records one.

Beside it, for a fault that acts on the odometry (a drift, a bias, a scale error: its error
grows with time), a second regressor per class estimates the time since its onset, when the
class's training runs begin it at two times at least (``ONSETS``): a fault that always
starts with the run is as old as the run, which the robot's clock says. A drift's
published-pose error grows with both its rate and its age, so a small rate late looks like a
large one early; the two estimates together can tell them apart, as far as each is right:
both errors are reported, beside a constant guess's.

A class gets a regressor only when its training runs hold at least MIN_LEVELS distinct
magnitudes: with one value (the paper's 20 cm offset) there is nothing to learn, and a
regressor would only repeat it. The regressor reads every candidate feature (the pool's,
of the families the train config allows: a size is not what the classifier's selection
looked for) with fixed parameters (``configs/train.yaml``,
``magnitude``), and is scored on the held-out runs' windows of its class: the error given the
true class, so it measures the size estimate and not the classifier again.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fdd.faults.catalog import fault_type

MIN_LEVELS = 3  # distinct training magnitudes a class needs for a regressor
SPEC = "x spec"  # the unit of a size stated as a multiple of the sensor's specification
AGE = "s since onset"  # the unit of the time-since-onset estimate
ONSETS = 2  # distinct onset times a class's training runs need for an age regressor


def window_magnitudes(
    df: pd.DataFrame, runs: dict[str, dict], units: dict[str, str] | None = None
) -> tuple[np.ndarray, dict]:
    """Per window, its run's first fault's size where the window carries that fault's class
    (NaN elsewhere), and each class's unit.

    A class is sized as a multiple of the sensor's specification when every run of it records
    one, else in the fault type's own unit, which every run records: a world without the
    sensor's specification (``ideal``'s perfect IMU) beside one with it states its sizes
    that way. ``units`` (a fitted regressor's) sets the unit of its classes instead; a run
    that cannot state its size in that unit has none (NaN)."""
    firsts = {run: runs[run]["faults"][0] for run in df["run_id"].unique() if runs[run]["faults"]}
    specified: dict[str, bool] = {}
    for first in firsts.values():
        specified[first["class"]] = specified.get(first["class"], True) and "spec_multiple" in first
    own_units = {c: SPEC if s else _type_unit(firsts, c) for c, s in specified.items()}
    own_units |= {c: u for c, u in (units or {}).items() if c in own_units}
    mag = np.full(len(df), np.nan)
    labels = df["label"].to_numpy()
    for run, idx in df.groupby("run_id", sort=False).indices.items():
        first = firsts.get(run)
        if first is None:
            continue
        own = idx[labels[idx] == first["class"]]
        if own_units[first["class"]] == SPEC:
            mag[own] = first.get("spec_multiple", np.nan)
        else:
            mag[own] = first["magnitude"]
    return mag, own_units


def _type_unit(firsts: dict[str, dict], cls: str) -> str:
    """The unit of class ``cls``'s fault type, from the first of its runs' faults."""
    return fault_type(next(f["type"] for f in firsts.values() if f["class"] == cls)).unit


def window_ages(df: pd.DataFrame, runs: dict[str, dict]) -> np.ndarray:
    """Per window, the time (s) from its run's first fault's onset (its first ON phase) to the
    window's end, where the window carries that fault's class and the fault acts on the
    odometry (NaN elsewhere)."""
    age = np.full(len(df), np.nan)
    t_end, labels = df["t_end"].to_numpy(dtype=float), df["label"].to_numpy()
    for run, idx in df.groupby("run_id", sort=False).indices.items():
        faults = runs[run]["faults"]
        if not faults or not faults[0]["phases"]:
            continue
        first = faults[0]
        if fault_type(first["type"]).acts_on != "odometry":
            continue
        own = idx[labels[idx] == first["class"]]
        age[own] = t_end[own] - first["phases"][0][0]
    return age


def fit_regressors(
    X: np.ndarray, labels: np.ndarray, mags: np.ndarray, params: dict, seed: int,
    *, levels: np.ndarray | None = None, min_levels: int = MIN_LEVELS,
) -> dict[str, object]:  # fmt: skip
    """Per fault class with ``min_levels`` distinct ``levels`` (the targets themselves unless
    given) among ``X``'s windows: its fitted XGBoost regressor of ``mags``."""
    import xgboost as xgb

    levels = mags if levels is None else levels
    out = {}
    for cls in sorted(set(labels[np.isfinite(mags)])):
        rows = (labels == cls) & np.isfinite(mags)
        if len(np.unique(np.round(levels[rows], 6))) < min_levels:
            continue
        model = xgb.XGBRegressor(**params, random_state=seed, n_jobs=1)
        out[cls] = model.fit(X[rows], mags[rows])
    return out


def magnitude_metrics(
    regressors: dict, X: np.ndarray, labels: np.ndarray, mags: np.ndarray, groups: np.ndarray,
    *, units: dict[str, str], trained_on: dict[str, list[float]], relative: bool = True,
) -> dict[str, dict]:  # fmt: skip
    """Per class with a regressor: errors on ``X``'s windows of that class (given the true
    class): mean and median absolute error, that of the best constant guess (the true values'
    median: what an estimate must beat to say anything), with ``relative`` the mean absolute
    error relative to the true value (not for ages, which start at zero), and the values
    trained on and scored."""
    out = {}
    for cls, model in regressors.items():
        rows = (labels == cls) & np.isfinite(mags)
        entry = {"unit": units.get(cls, ""), "trained_on": trained_on[cls]}
        if rows.any():
            est, true = model.predict(X[rows]), mags[rows]
            err = np.abs(est - true)
            entry |= {
                "mae": float(err.mean()),
                "median_abs_error": float(np.median(err)),
                "constant_mae": float(np.abs(true - np.median(true)).mean()),
                "windows": int(rows.sum()),
                "runs": int(pd.unique(groups[rows]).size),
                "scored_on": span(true),
            }
            if relative:
                entry["relative_mae"] = float((err / np.maximum(np.abs(true), 1e-12)).mean())
        out[cls] = entry
    return out


def span(values: np.ndarray) -> list[float]:
    """[min, max] of the sizes a regressor saw or was scored on."""
    return [float(np.min(values)), float(np.max(values))]
