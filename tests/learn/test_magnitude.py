"""Fault-size and time-since-onset regressors: targets from the run records, a size recovered
where the features carry it, and the wiring through train, the experiment folder and the
Diagnoser."""

from __future__ import annotations

import copy

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from fdd.dataset.store import read_metadata
from fdd.features.extract import scan_map_of
from fdd.features.table import read_table
from fdd.learn.diagnose import Diagnoser
from fdd.learn.magnitude import (
    AGE,
    ONSETS,
    SPEC,
    fit_regressors,
    magnitude_metrics,
    window_ages,
    window_magnitudes,
)
from fdd.learn.models import load_train_config
from fdd.learn.train import train

PARAMS = load_train_config().magnitude.model_dump()


def test_targets_come_from_the_run_and_only_for_its_fault_class():
    df = pd.DataFrame({"run_id": ["a", "a", "b", "c"],
                       "label": ["Lidar_Offset", "Normal", "G_Noise", "Normal"]})  # fmt: skip
    runs = {
        "a": {"faults": [{"class": "Lidar_Offset", "type": "radial_offset", "magnitude": 0.1}]},
        "b": {"faults": [{"class": "G_Noise", "type": "gaussian_noise", "magnitude": 0.05}]},
        "c": {"faults": []},
    }
    mags, units = window_magnitudes(df, runs)
    np.testing.assert_array_equal(mags, [0.1, np.nan, 0.05, np.nan])
    assert units == {"Lidar_Offset": "m", "G_Noise": "m"}


def _bias(multiple: float | None, onset: float = 100.0) -> dict:
    fault = {"class": "Gyro_Bias", "type": "gyro_bias", "magnitude": 0.0054 * (multiple or 1),
             "phases": [[onset, 250.0]]}  # fmt: skip
    if multiple is not None:
        fault |= {"spec": "imu.gyro_bias_std", "spec_value": 0.0054, "spec_multiple": multiple}
    return {"faults": [fault]}


def test_a_physical_fault_is_sized_in_its_sensors_specification():
    df = pd.DataFrame({"run_id": ["g3", "g10"], "label": ["Gyro_Bias", "Gyro_Bias"]})
    mags, units = window_magnitudes(df, {"g3": _bias(3.0), "g10": _bias(10.0)})
    np.testing.assert_array_equal(mags, [3.0, 10.0])
    assert units == {"Gyro_Bias": SPEC}


def test_a_class_sized_in_worlds_with_and_without_a_specification_is_sized_in_si():
    # A world without the sensor's specification (ideal's perfect IMU) states the size in the
    # fault's own unit, which every run records: the class is sized so, in every world.
    df = pd.DataFrame({"run_id": ["g3", "ideal"], "label": ["Gyro_Bias", "Gyro_Bias"]})
    runs = {"g3": _bias(3.0), "ideal": _bias(None)}
    mags, units = window_magnitudes(df, runs)
    np.testing.assert_allclose(mags, [0.0162, 0.0054])
    assert units == {"Gyro_Bias": "rad/s"}
    # A regressor's unit holds on the runs it scores: an SI one reads the SI size of runs with
    # a specification; a spec one has no size for a run without it.
    mags, units = window_magnitudes(df.iloc[:1], runs, {"Gyro_Bias": "rad/s"})
    np.testing.assert_allclose(mags, [0.0162])
    assert units == {"Gyro_Bias": "rad/s"}
    mags, _ = window_magnitudes(df, runs, {"Gyro_Bias": SPEC})
    np.testing.assert_array_equal(mags, [3.0, np.nan])


def test_time_since_onset_for_a_fault_acting_on_the_odometry_only():
    """Onset at 100 s: windows ending at 104.9 and 160 carry the fault 4.9 and 60 s; the
    window before the onset is Normal, a LiDAR fault has no age."""
    df = pd.DataFrame({
        "run_id": ["g", "g", "g", "o"],
        "label": ["Normal", "Gyro_Bias", "Gyro_Bias", "Lidar_Offset"],
        "t_end": [99.0, 104.9, 160.0, 160.0],
    })  # fmt: skip
    runs = {"g": _bias(3.0),
            "o": {"faults": [{"class": "Lidar_Offset", "type": "radial_offset",
                              "magnitude": 0.2, "phases": [[0.0, 250.0]]}]}}  # fmt: skip
    ages = window_ages(df, runs)
    np.testing.assert_allclose(ages, [np.nan, 4.9, 60.0, np.nan])
    # One onset time among the class's runs: its age is the run's, nothing to learn.
    X, labels = np.arange(8.0).reshape(4, 2), df["label"].to_numpy(dtype=object)
    onsets = df["t_end"].to_numpy() - ages
    fit = {"levels": onsets, "min_levels": ONSETS}
    assert fit_regressors(X, labels, ages, PARAMS, 0, **fit) == {}
    fit["levels"] = np.r_[onsets[:2], 0.0, onsets[3]]  # as if the second began at the start
    assert set(fit_regressors(X, labels, ages, PARAMS, 0, **fit)) == {"Gyro_Bias"}


def test_a_size_the_features_carry_is_recovered_and_one_size_is_not_learnt():
    rng = np.random.default_rng(0)
    size = rng.choice([0.05, 0.1, 0.15, 0.2, 0.3], 600)
    X = np.column_stack([size + 0.005 * rng.standard_normal(600), rng.standard_normal(600)])
    labels = np.array(["Lidar_Offset"] * 500 + ["G_Noise"] * 100, dtype=object)
    mags = np.where(labels == "G_Noise", 0.056, size)
    regs = fit_regressors(X[::2], labels[::2], mags[::2], PARAMS, seed=0)
    assert set(regs) == {"Lidar_Offset"}  # G_Noise had one size
    groups = np.arange(600).astype(str)
    where = {"units": {"Lidar_Offset": "m"}, "trained_on": {"Lidar_Offset": [0.05, 0.3]}}
    m = magnitude_metrics(regs, X[1::2], labels[1::2], mags[1::2], groups[1::2], **where)
    assert m["Lidar_Offset"]["mae"] < 0.01 and m["Lidar_Offset"]["unit"] == "m"
    # Guessing the median of five sizes is about ten times further off.
    assert m["Lidar_Offset"]["constant_mae"] > 10 * m["Lidar_Offset"]["mae"]


def test_train_writes_regressors_the_diagnoser_uses(demo_experiment, demo_raw, tmp_path):
    """The demo's offset runs relabelled with four sizes: train learns a regressor for
    Lidar_Offset only, scores it on the test runs and the Diagnoser reports a size."""
    table = read_table(demo_raw.parent / "w.parquet")
    runs = copy.deepcopy(table.runs)
    offset_runs = sorted(r for r in runs if r.startswith("radial_offset"))
    for k, run in enumerate(offset_runs):
        runs[run]["faults"][0]["magnitude"] = 0.1 * (k + 1)
    # The drift's runs all start it with the run (an age the robot's clock gives): every
    # other one recorded as starting 2 s in, so its class has two onset times to learn from.
    for run in sorted(r for r in runs if r.startswith("imu_drift"))[::2]:
        runs[run]["faults"][0]["phases"][0][0] = 2.0
    table = type(table)(table.frame, table.window, runs, table.provenance)
    cfg = load_train_config(None, {"folds": 3, "trials": 2, "models": ["xgboost"]})
    exp = train(table, cfg, tmp_path / "e")
    m = exp.metrics["magnitude"]
    assert set(m) == {"Lidar_Offset"}
    test_runs = set(exp.test_predictions("xgboost")["run_id"])
    sizes = {r: runs[r]["faults"][0]["magnitude"] for r in offset_runs}
    trained = [v for r, v in sizes.items() if r not in test_runs]
    scored = [v for r, v in sizes.items() if r in test_runs]
    assert m["Lidar_Offset"]["trained_on"] == pytest.approx([min(trained), max(trained)])
    assert m["Lidar_Offset"]["scored_on"] == pytest.approx([min(scored), max(scored)])
    assert m["Lidar_Offset"]["runs"] == len(scored)
    path = next(demo_raw.glob("scenario=radial_offset_20cm/*.parquet"))
    meta = read_metadata(path)
    diag = Diagnoser.load(exp.path, start_pose=meta.start_pose, range_max=meta.range_max,
                          scan_map=scan_map_of(meta))  # fmt: skip
    out = [d for d in map(diag.push, pq.read_table(path).to_pylist()) if d is not None]
    assert out and all(0.0 <= d.probability <= 1.0 for d in out)
    sized = [d for d in out if d.cls == "Lidar_Offset"]
    assert sized and all(d.magnitude is not None and d.unit == "m" for d in sized)
    assert all(d.magnitude is None for d in out if d.cls != "Lidar_Offset")
    from fdd.learn.apply import evaluate_dataset

    ev = evaluate_dataset(exp.path, demo_raw, features=demo_raw.parent / "w.parquet", label="x")
    scored = ev.metrics["magnitude"]["Lidar_Offset"]
    assert scored["scored_on"] == [0.2, 0.2] and scored["mae"] >= 0.0  # the files' true size
    # The paper's drift acts on the odometry and starts at two times: its time since onset is
    # learnt and scored, in seconds, with no error relative to an age that starts at zero.
    assert set(exp.metrics["age"]) == {"ACC_Fault"}
    aged = ev.metrics["age"]["ACC_Fault"]
    assert aged["unit"] == AGE and "relative_mae" not in aged
    assert 0.0 < aged["scored_on"][0] < aged["scored_on"][1] <= 30.0 and aged["mae"] >= 0.0
