"""The features table's contract: written and read by one pair of functions."""

import shutil

import numpy as np
import pandas as pd
import pytest

from fdd.config.features import load_features_config
from fdd.errors import DataContractError
from fdd.features.extract import ensure_features
from fdd.features.table import META, read_table, write_table

WINDOW = load_features_config().window


def test_round_trip_keeps_rows_window_and_runs(tmp_path):
    columns = {
        "run_id": np.array(["a", "a"], dtype=object),
        "scenario": np.array(["s", "s"], dtype=object),
        "label": np.array(["Normal", "Normal"], dtype=object),
        "t_start": np.array([0.0, 3.0]),
        "t_end": np.array([5.9, 8.9]),
        "fault_fraction": np.zeros(2),
        "window_start": np.array([0, 30]),
        "f1": np.array([1.0, 2.0]),
    }
    runs = {"a": {"run_id": "a", "faults": []}}
    write_table(tmp_path / "w.parquet", columns, window=WINDOW.model_dump(), runs=runs,
                provenance={"git_commit": "x"})  # fmt: skip
    back = read_table(tmp_path / "w.parquet")
    assert list(back.frame.columns) == [*META, "f1"] and back.features == ["f1"]
    assert back.window == WINDOW.model_dump() and back.runs == runs
    assert back.provenance == {"git_commit": "x"}
    assert back.frame["window_start"].dtype == np.int64


def test_a_parquet_file_of_another_kind_is_never_overwritten(demo_raw, tmp_path):
    other = tmp_path / "mine.parquet"
    pd.DataFrame({"x": [1, 2]}).to_parquet(other)
    before = other.read_bytes()
    with pytest.raises(DataContractError, match="fdd replaces only its own features tables"):
        ensure_features(demo_raw, other, WINDOW)
    assert other.read_bytes() == before


def test_stale_tables_are_extracted_again(demo_raw, tmp_path):
    # One run of each scenario: the staleness rules, not the extraction, are under test.
    raw = tmp_path / "raw"
    for run in sorted(demo_raw.glob("scenario=*/*-0000.parquet")):
        (raw / run.parent.name).mkdir(parents=True)
        shutil.copy2(run, raw / run.parent.name / run.name)
    path = tmp_path / "w.parquet"
    first = ensure_features(raw, path, WINDOW)
    stamp = path.stat().st_mtime_ns
    assert ensure_features(raw, path, WINDOW).frame.equals(first.frame)
    assert path.stat().st_mtime_ns == stamp  # fresh: read, not rewritten
    pure = WINDOW.model_copy(update={"policy": "pure"})
    again = ensure_features(raw, path, pure)
    assert again.window["policy"] == "pure" and len(again.frame) < len(first.frame)
    assert set(again.runs) == {p.stem for p in raw.glob("scenario=*/*.parquet")}


def test_a_table_of_other_windows_is_named_for_each_setting_that_differs():
    from fdd.config.features import WindowConfig
    from fdd.features.extract import features_name

    default = WindowConfig(size=60, stride=30, policy="fault_active")
    assert features_name(default, default) == "windows.parquet"
    assert features_name(default.model_copy(update={"policy": "pure"}), default) == (
        "windows-pure.parquet"
    )
    both = default.model_copy(update={"policy": "last", "stride": 10})
    assert features_name(both, default) == "windows-last-stride10.parquet"
    assert features_name(default.model_copy(update={"size": 40}), default) == (
        "windows-size40.parquet"
    )
