import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset import schema
from fdd.dataset.batch import plan, run_campaign, run_seed
from fdd.dataset.info import summarize, total
from fdd.dataset.store import INDEX_NAME, RunIndex, read_metadata, read_run
from fdd.errors import DataContractError
from fdd.paths import CONFIG_DIR, DEFAULT_SIM_CONFIG, REPO_ROOT

runner = CliRunner()
DEMO = str(CONFIG_DIR / "campaigns" / "demo.yaml")


def simulate(*args):
    return runner.invoke(app, ["simulate", *args])


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("raw")
    result = simulate("--campaign", DEMO, "--runs", "1", "--duration", "12", "--out", str(out))
    assert result.exit_code == 0, result.output
    return out


def test_demo_campaign_end_to_end(demo):
    files = sorted(demo.glob("scenario=*/*.parquet"))
    assert len(files) == 6
    index = RunIndex(demo).rows
    assert len(index) == 6 and {r["status"] for r in index.values()} == {"ok"}
    summary = {s.scenario: s for s in summarize(demo)}
    assert summary["normal"].runs == 1 and summary["normal"].samples == 121
    assert {s.cls for s in summary.values()} == {
        "Normal",
        "G_Noise",
        "Lidar_Offset",
        "Dropout",
        "Beam_Loss",
        "ACC_Fault",
    }
    contact = sum(read_metadata(p).contact_rows for p in files)
    assert total(list(summary.values())).contact_samples == contact
    assert summary["normal"].contact_percent == 0.0 and summary["normal"].stopped == 0
    result = runner.invoke(app, ["info", str(demo)])
    assert result.exit_code == 0 and "imu_drift" in result.output and "726" in result.output
    assert "contact%" in result.output
    doc = json.loads(runner.invoke(app, ["info", str(demo), "--json"]).stdout)
    assert doc["rows"][-1]["samples"] == sum(s.samples for s in summary.values())


def test_files_follow_the_schema_and_carry_provenance(demo):
    path = next(demo.glob("scenario=dropout_high/*.parquet"))
    table = read_run(path)
    assert table.schema.remove_metadata() == schema.arrow_schema(350)
    assert pa.types.is_fixed_size_list(table.schema.field("ranges").type)
    assert table.schema.field("ranges").type.value_type == pa.float32()
    assert pa.types.is_dictionary(table.schema.field("label").type)
    assert pq.ParquetFile(path).metadata.row_group(0).column(0).compression == "ZSTD"
    meta = read_metadata(path)
    for key in ("fdd_version", "git_commit", "mujoco_version", "numpy_version"):
        assert meta.provenance[key], key
    assert meta.schema_version == schema.SCHEMA_VERSION and meta.config_hash
    assert meta.scenario_config["faults"][0]["type"] == "dropout"
    assert meta.sim_config["lidar"]["n_logged"] == 350 and meta.rows == table.num_rows
    assert meta.seed == table.column("seed")[0].as_py()
    assert meta.contact_rows == int(table.column("collision").to_numpy().sum())
    assert set(table.column("run_id").to_pylist()) == {meta.run_id}
    # The metadata round-trips, and its fault episodes are exactly the labelled samples.
    assert schema.RunMetadata.from_parquet(table.schema.metadata, "x") == meta
    (fault,) = meta.faults
    assert fault["type"] == "dropout" and fault["class"] == "Dropout" and fault["fixed"]
    assert fault["phases"][0] == [9.0, min(19.0, meta.duration_s)]  # OFF 9 s, then ON 10 s
    t = table.column("t").to_numpy()
    inside = np.zeros(len(t), dtype=bool)
    for a, b in fault["phases"]:  # [start, stop), but a phase cut by the run's end holds it
        inside |= (t >= a - 1e-9) & ((t < b - 1e-9) | (b >= t[-1]))
    np.testing.assert_array_equal(inside, table.column("fault_active").to_numpy())
    labels = table.column("label").to_pylist()
    assert set(labels) == {"Normal", "Dropout"}  # OFF 9 s, then ON 10 s


def test_a_run_read_in_part_has_the_columns_of_the_whole(demo):
    path = next(demo.glob("scenario=dropout_high/*.parquet"))
    whole = read_run(path)
    part = read_run(path, ["label", "t", "ranges"])
    assert part.column_names == ["label", "t", "ranges"]
    assert part.equals(whole.select(["label", "t", "ranges"]))
    with pytest.raises(DataContractError, match="no column speed"):
        read_run(path, ["t", "speed"])


def test_dataset_doc_lists_every_column():
    doc = (REPO_ROOT / "docs" / "dataset.md").read_text()
    assert schema.markdown() in doc, "regenerate with: python -m fdd.dataset.schema"


def test_rerun_skips_finished_runs(demo):
    before = {p: p.stat().st_mtime_ns for p in demo.glob("scenario=*/*.parquet")}
    result = simulate("--campaign", DEMO, "--runs", "1", "--duration", "12", "--out", str(demo))
    assert result.exit_code == 0
    assert "6 already done and skipped" in result.output
    assert {p: p.stat().st_mtime_ns for p in demo.glob("scenario=*/*.parquet")} == before


def test_changed_config_needs_overwrite(tmp_path):
    args = ["--fault", "normal", "--runs", "1", "--out", str(tmp_path)]
    assert simulate(*args, "--duration", "5").exit_code == 0
    result = simulate(*args, "--duration", "6")
    assert result.exit_code == 2 and "--overwrite" in result.output
    assert simulate(*args, "--duration", "6", "--overwrite").exit_code == 0
    (path,) = tmp_path.glob("scenario=normal/*.parquet")
    assert read_run(path).num_rows == 61


def test_failed_runs_are_recorded_and_the_batch_goes_on(tmp_path):
    bad = yaml.safe_load(DEFAULT_SIM_CONFIG.read_text())
    bad["navigation"]["goal_separation"] = 50.0  # no goals fit: every run raises
    cfg = tmp_path / "sim.yaml"
    cfg.write_text(yaml.safe_dump(bad))
    out = tmp_path / "raw"
    result = simulate(
        "--fault",
        "normal",
        "--runs",
        "2",
        "--duration",
        "2",
        "--out",
        str(out),
        "--config",
        str(cfg),
    )
    assert result.exit_code == 1
    assert "2 failed" in result.output and "normal-0000" in result.output
    rows = RunIndex(out).rows
    assert {r["status"] for r in rows.values()} == {"failed"}
    assert all("goal_separation" in r["error"] for r in rows.values())
    assert not list(out.glob("scenario=*/*.parquet"))


def test_corrupt_file_is_detected_and_rerun(tmp_path):
    args = ["--fault", "normal", "--runs", "1", "--duration", "3", "--out", str(tmp_path)]
    assert simulate(*args).exit_code == 0
    (path,) = tmp_path.glob("scenario=normal/*.parquet")
    good = path.read_bytes()
    path.write_bytes(good[: len(good) // 2])
    with pytest.raises(DataContractError, match=str(path)):
        read_run(path)
    result = simulate(*args)
    assert result.exit_code == 0 and "1 runs simulated" in result.output
    assert path.read_bytes() == good  # deterministic: the rerun rebuilds the same file


def test_interrupted_campaign_resumes(tmp_path):
    out = tmp_path / "raw"
    cmd = [
        sys.executable,
        "-m",
        "fdd.cli",
        "simulate",
        "--campaign",
        DEMO,
        "--runs",
        "2",
        "--duration",
        "25",
        "--workers",
        "2",
        "--out",
        str(out),
    ]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )

    def finished() -> list[Path]:  # a kill mid-write leaves a hidden temporary file, no run
        return [p for p in out.glob("scenario=*/*.parquet") if not p.name.startswith(".")]

    deadline = time.time() + 120
    while time.time() < deadline and len(finished()) < 3:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # the command and its workers, mid-campaign
    proc.wait()
    first = {p: p.read_bytes() for p in finished()}
    assert 3 <= len(first) < 12
    for p in first:  # whatever was left is complete
        read_run(p)
    result = simulate("--campaign", DEMO, "--runs", "2", "--duration", "25", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert f"{len(first)} already done and skipped" in result.output
    files = sorted(out.glob("scenario=*/*.parquet"))
    assert len(files) == 12 and len(RunIndex(out).rows) == 12
    assert not list(out.glob("**/.*.tmp*"))
    for p, data in first.items():
        assert p.read_bytes() == data


def test_pool_and_dask_give_identical_files(tmp_path):
    pytest.importorskip("dask.distributed")
    sim = load_sim_config()
    specs = plan([(load_scenario("beam_loss_low"), 2, 4.0)], sim, seed=3)
    for backend in ("pool", "dask"):
        report = run_campaign(specs, tmp_path / backend, workers=2, backend=backend)
        assert report.ok and report.finished == 2
    for spec in specs:
        rel = Path(f"scenario=beam_loss_low/{spec.run_id}.parquet")
        a = read_run(tmp_path / "pool" / rel)
        b = read_run(tmp_path / "dask" / rel)
        assert a.equals(b, check_metadata=True)


def test_run_seeds_are_independent_and_stable():
    seeds = {run_seed(0, s, i) for s in ("normal", "dropout_low") for i in range(100)}
    assert len(seeds) == 200
    assert run_seed(0, "normal", 3) == run_seed(0, "normal", 3) != run_seed(1, "normal", 3)
    assert all(0 <= s < 2**63 for s in seeds)


@pytest.mark.parametrize(
    "args,needle",
    [
        (["--fault", "dropout_hi"], "unknown scenario 'dropout_hi'"),
        (["--fault", "normal", "--runs", "-1"], "--runs"),
        ([], "--fault"),
        (["--fault", "normal", "--backend", "spark"], "--backend"),
        (["--fault", "normal", "--id-prefix", "ideal/"], "--id-prefix 'ideal/'"),
    ],
)
def test_bad_input_is_one_clear_line(tmp_path, args, needle):
    result = simulate(*args, "--out", str(tmp_path / "raw"))
    assert result.exit_code == 2
    assert needle in result.output


def test_unwritable_output_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    result = simulate("--fault", "normal", "--out", str(blocker / "raw"))
    assert result.exit_code == 2 and "--out: cannot write" in result.output


def test_campaign_that_does_not_parse(tmp_path):
    bad = tmp_path / "c.yaml"
    bad.write_text("scenarios: [normal\n")
    result = simulate("--campaign", str(bad), "--out", str(tmp_path / "raw"))
    assert result.exit_code == 2 and "not valid YAML" in result.output
    bad.write_text(
        yaml.safe_dump(
            {"description": "x", "seed": 0, "layout": "fixed", "scenarios": [{"scenario": "nope"}]}
        )
    )
    result = simulate("--campaign", str(bad), "--out", str(tmp_path / "raw"))
    assert result.exit_code == 2 and "scenarios.0.scenario" in result.output


def test_paper_campaign_has_the_papers_size():
    from fdd.config.campaign import load_campaign
    from fdd.dataset.batch import plan_campaign

    specs = plan_campaign(load_campaign(CONFIG_DIR / "campaigns" / "paper.yaml"), load_sim_config())
    rows = sum(int(s.duration * 10) + 1 for s in specs)
    assert rows >= 165_052
    assert {s.scenario.name for s in specs} == {
        "normal",
        "gaussian_noise",
        "radial_offset_20cm",
        "dropout_low",
        "dropout_medium",
        "dropout_high",
        "dropout_full",
        "beam_loss_low",
        "beam_loss_medium",
        "beam_loss_high",
        "imu_drift",
    }
    assert len({s.seed for s in specs}) == len(specs)
    assert np.all([s.duration == 250.0 for s in specs])


def test_index_is_repaired_for_runs_written_before_an_interruption(tmp_path):
    """A kill between a run's file and its index row: the rerun skips the run and indexes it."""
    args = ["--fault", "normal", "--runs", "2", "--duration", "3", "--out", str(tmp_path)]
    assert simulate(*args).exit_code == 0
    (tmp_path / INDEX_NAME).unlink()
    result = simulate(*args)
    assert result.exit_code == 0 and "2 already done and skipped" in result.output
    rows = RunIndex(tmp_path).rows
    assert set(rows) == {"normal-0000", "normal-0001"}
    assert {r["status"] for r in rows.values()} == {"ok"} and rows["normal-0000"]["rows"] == 31


def test_the_index_is_written_at_most_once_a_second_and_on_flush(tmp_path, monkeypatch):
    from fdd.dataset.store import RunIndex

    writes = []
    monkeypatch.setattr("fdd.dataset.store.write_bytes", lambda p, d: writes.append(len(d)))
    index = RunIndex(tmp_path)
    for k in range(200):
        index.record({"run_id": f"r{k}", "status": "ok"})
    assert len(writes) == 1  # the first record, then nothing within the second
    index.flush()
    index.flush()  # nothing changed since
    assert len(writes) == 2


def test_one_campaign_under_two_profiles_shares_a_folder_by_its_prefix(tmp_path):
    # The prefix keeps the two worlds' runs apart in one folder (so one `fdd train` reads
    # both) and is no part of what a run depends on: the same seed, config hash and data.
    out = tmp_path / "raw"
    for extra in ([], ["--id-prefix", "again-"], ["--profile", "stretch", "--id-prefix", "s-"]):
        result = simulate("--fault", "normal", "--runs", "1", "--duration", "8", "--out",
                          str(out), *extra)  # fmt: skip
        assert result.exit_code == 0, result.output
    files = {p.stem: p for p in out.glob("scenario=normal/*.parquet")}
    assert sorted(files) == ["again-normal-0000", "normal-0000", "s-normal-0000"]
    meta = {k: read_metadata(p) for k, p in files.items()}
    assert len({m.seed for m in meta.values()}) == 1
    assert meta["again-normal-0000"].config_hash == meta["normal-0000"].config_hash
    assert meta["s-normal-0000"].config_hash != meta["normal-0000"].config_hash
    plain, again = (read_run(files[k]) for k in ("normal-0000", "again-normal-0000"))
    assert again.drop_columns(["run_id"]).equals(plain.drop_columns(["run_id"]))
    assert set(again.column("run_id").to_pylist()) == {"again-normal-0000"}
    assert {r["run_id"] for r in RunIndex(out).rows.values() if r["status"] == "ok"} == set(files)
