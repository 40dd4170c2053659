"""Detectability tables from hand-made predictions: F1 per size with Normal's windows counted,
from-start biases inside the units' spread marked, not counted as found, and sizes drawn per
run cut into bins."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from fdd.learn.detectability import detectability, markdown, smallest_found


def record(run_id, cls, multiple=None, onset=0.0):
    faults = []
    if cls != "Normal":
        fault = {"class": cls, "type": "gyro_bias", "magnitude": 0.0054 * multiple,
                 "fixed": True, "phases": [[onset, 250.0]], "spec_multiple": multiple}  # fmt: skip
        faults.append(fault)
    return run_id, {"run_id": run_id, "class": cls, "scenario": run_id, "faults": faults}


def windows(run_id, truth, predicted):
    return pd.DataFrame({"run_id": run_id, "label": truth, "predicted": predicted})


@pytest.fixture
def case():
    runs = dict([
        record("n0", "Normal"), record("n1", "Normal"), record("g1", "Gyro_Bias", 1.0),
        record("g3", "Gyro_Bias", 3.0), record("g3o", "Gyro_Bias", 3.0, onset=100.0),
        record("stuck", "Gyro_Bias", 3.0, onset=100.0),
    ])  # fmt: skip
    runs["stuck"]["faults"][0]["phases"] = []  # the run ended before the onset
    pred = pd.concat([
        windows("n0", ["Normal"] * 10, ["Normal"] * 9 + ["Gyro_Bias"]),
        windows("n1", ["Normal"] * 10, ["Normal"] * 10),
        windows("stuck", ["Normal"] * 10, ["Gyro_Bias"] * 10),
        windows("g1", ["Gyro_Bias"] * 10, ["Normal"] * 10),
        windows("g3", ["Gyro_Bias"] * 10, ["Gyro_Bias"] * 10),
        windows("g3o", ["Normal"] * 4 + ["Gyro_Bias"] * 6,
                ["Normal"] * 4 + ["Gyro_Bias"] * 3 + ["Normal"] * 3),
    ])  # fmt: skip
    return detectability(pred, runs)


def test_f1_counts_the_normal_runs_windows(case):
    row = case[(case["size"] == 3.0) & (case["timing"] == "from start")].iloc[0]
    # 10 true positives, the one Normal window called Gyro_Bias a false positive.
    assert row["f1"] == pytest.approx(2 * 10 / (2 * 10 + 1))
    assert row["recall"] == 1.0 and row["runs"] == 1 and not row["undetectable"]
    onset = case[case["timing"] == "onset"].iloc[0]
    assert onset["f1"] == pytest.approx(2 * 3 / (2 * 3 + 1 + 3)) and onset["recall"] == 0.5


def test_a_bias_inside_the_spread_is_marked_and_never_the_smallest_found(case):
    inside = case[case["size"] == 1.0].iloc[0]
    assert inside["undetectable"] and inside["f1"] == 0.0
    found = smallest_found(case).set_index("timing")["smallest"]
    assert found["from start"] == 3.0 and np.isnan(found["onset"])
    text = markdown(case)
    assert case["runs"].sum() == 3
    assert "undetectable in principle" in text and "none of the sizes run" in text


def test_sizes_drawn_per_run_give_a_curve_of_bins():
    """Nine runs of one scenario drawing its size (0.01-0.09 m): two bins by size, of five
    and four runs, the small ones missed, the large ones found."""
    runs = dict([record("n0", "Normal")])
    parts = [windows("n0", ["Normal"] * 10, ["Normal"] * 10)]
    for k in range(9):
        rid, rec = record(f"o{k}", "Lidar_Offset", 1.0)
        rec["scenario"] = "radial_offset_var"
        rec["faults"][0] |= {"type": "radial_offset", "magnitude": 0.01 * (9 - k),
                             "fixed": False}  # fmt: skip
        del rec["faults"][0]["spec_multiple"]
        runs[rid] = rec
        called = "Lidar_Offset" if k < 4 else "Normal"  # the four largest found
        parts.append(windows(rid, ["Lidar_Offset"] * 10, [called] * 10))
    t = detectability(pd.concat(parts), runs)
    assert list(t["runs"]) == [5, 4]
    assert t["size"].tolist() == pytest.approx([0.03, 0.075])
    assert t["recall"].tolist() == [0.0, 1.0]
