import os

import pytest
from typer.testing import CliRunner

from fdd.cli import app

runner = CliRunner()


def test_preview_writes_png(tmp_path):
    out = tmp_path / "sub" / "preview.png"
    result = runner.invoke(app, ["preview", "--duration", "5", "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 20_000
    assert str(out) in result.stdout
    assert not list(out.parent.glob(".*.tmp*"))


def test_preview_bad_config_exits_2(tmp_path):
    bad = tmp_path / "sim.yaml"
    bad.write_text("physics: {timestep: -1}\n")
    result = runner.invoke(app, ["preview", "--config", str(bad), "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert "physics.timestep" in result.output
    assert not (tmp_path / "x").exists()


def test_preview_rejects_bad_duration(tmp_path):
    result = runner.invoke(app, ["preview", "--duration", "-3"])
    assert result.exit_code == 2
    assert "--duration" in result.output


def _one_line_exit_2(result, *needles):
    assert result.exit_code == 2, result.output
    line = result.output.strip()
    assert "\n" not in line and "Traceback" not in line, result.output
    for n in needles:
        assert n in line, (n, line)


@pytest.fixture
def bad_files(tmp_path):
    """Inputs that once reached a traceback: bytes, a directory, wrong types in valid YAML."""
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(bytes(range(256)) * 4)
    folder = tmp_path / "folder.yaml"
    folder.mkdir()
    types = tmp_path / "types.yaml"
    types.write_text("description: d\nseed: zero\nlayout: fixed\nscenarios: 5\n")
    missing = tmp_path / "missing.yaml"
    missing.write_text("description: d\nlayout: fixed\n")
    return {"binary": binary, "folder": folder, "types": types, "missing": missing}


@pytest.mark.parametrize(
    "command",
    [
        ["simulate", "--campaign", "{binary}"],
        ["simulate", "--fault", "{binary}"],
        ["simulate", "--fault", "normal", "--config", "{binary}"],
        ["train", "--config", "{binary}"],
        ["preview", "--fault", "{binary}"],
    ],
)
def test_a_file_that_is_not_text_is_one_line(bad_files, tmp_path, command):
    args = [a.format(**bad_files) for a in command]
    result = runner.invoke(app, [*args, "--out" if args[0] != "train" else "--data", str(tmp_path)])
    _one_line_exit_2(result, str(bad_files["binary"]), "not a text file")


def test_a_directory_where_a_scenario_file_is_expected_is_one_line(bad_files, tmp_path):
    result = runner.invoke(
        app, ["simulate", "--fault", str(bad_files["folder"]), "--out", str(tmp_path)]
    )
    _one_line_exit_2(result, "is a directory")


def test_wrong_types_inside_valid_yaml_are_one_line(bad_files, tmp_path):
    result = runner.invoke(
        app, ["simulate", "--campaign", str(bad_files["types"]), "--out", str(tmp_path)]
    )
    _one_line_exit_2(result, str(bad_files["types"]), "seed", "(and 1 more error)")


def test_every_missing_field_is_named(bad_files, tmp_path):
    result = runner.invoke(
        app, ["simulate", "--campaign", str(bad_files["missing"]), "--out", str(tmp_path)]
    )
    _one_line_exit_2(result, "seed, scenarios: Field required")
    assert "more" not in result.output


def test_a_bad_optuna_storage_is_named_before_any_work(tmp_path):
    result = runner.invoke(
        app, ["train", "--data", str(tmp_path / "none"), "--storage", "nosuchdb://x"]
    )
    _one_line_exit_2(result, "--storage", "nosuchdb://x")


def test_options_are_checked_before_anything_is_written(tmp_path):
    out = tmp_path / "never"
    result = runner.invoke(app, ["simulate", "--fault", "normal", "--backend", "slurm",
                                 "--out", str(out)])  # fmt: skip
    _one_line_exit_2(result, "--backend", "slurm")
    assert not out.exists()
    result = runner.invoke(app, ["features", "--policy", "mostly", "--out", str(out / "w.pq")])
    assert result.exit_code == 2 and "--policy" in result.output and not out.exists()


def test_the_default_worker_count_follows_fdd_workers(monkeypatch):
    from fdd.threads import default_workers

    monkeypatch.setenv("FDD_WORKERS", "3")
    assert default_workers() == 3
    monkeypatch.delenv("FDD_WORKERS")
    assert default_workers() == len(os.sched_getaffinity(0))
    monkeypatch.delattr(os, "sched_getaffinity")  # macOS
    assert default_workers() == os.cpu_count()


@pytest.mark.parametrize("value", ["0", "two", "-1"])
def test_a_bad_fdd_workers_is_named_before_any_work(monkeypatch, tmp_path, value):
    monkeypatch.setenv("FDD_WORKERS", value)
    out = tmp_path / "never"
    result = runner.invoke(app, ["simulate", "--fault", "normal", "--duration", "2", "--out",
                                 str(out)])  # fmt: skip
    _one_line_exit_2(result, "FDD_WORKERS", repr(value))
    assert not out.exists()


def test_a_stride_other_than_the_configs_cuts_windows_beside_the_default_table(demo_raw, tmp_path):
    """``--stride 10``: a window every 10 samples (a second at 10 Hz), about three for each of
    the config's half-overlapping ones, in a table named for it."""
    from fdd.config.features import WindowConfig, load_features_config
    from fdd.features.extract import features_name
    from fdd.features.table import read_table

    configured = load_features_config().window
    every_second = WindowConfig(size=configured.size, stride=10, policy=configured.policy)
    out = tmp_path / "features" / features_name(every_second, configured)
    assert out.name == "windows-stride10.parquet"
    result = runner.invoke(app, ["features", "--data", str(demo_raw), "--stride", "10",
                                 "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    table = read_table(out)
    assert table.window == configured.model_dump() | {"stride": 10}
    starts = table.frame.groupby("run_id")["window_start"]
    assert (starts.min() == 0).all() and (starts.diff().dropna() == 10).all()
    rows = {r: rec["rows"] for r, rec in table.runs.items()}
    assert starts.size().to_dict() == {r: (n - configured.size) // 10 + 1 for r, n in rows.items()}
    result = runner.invoke(app, ["features", "--stride", "0", "--out", str(tmp_path / "n.pq")])
    assert result.exit_code == 2 and "--stride" in result.output
