"""Bags as each distro's rosbag2 writes them (metadata.yaml against transcribed fixtures),
their checksums (a flipped byte is refused in one line), and their clock (a real start time,
subtracted back on import)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.topics import load_topics, start_ns
from fdd.dataset.store import read_run
from fdd.ros.bag_writer import METADATA_VERSION
from fdd.ros.to_bag import export_run

EPOCH = load_topics().start_time  # export's default start

FIXTURES = Path(__file__).parents[1] / "data" / "rosbag2"


def _info(bag: Path) -> dict:
    return yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def _shape(value, *, qos_as: type | None = None):
    """Keys and value types, recursively: what a metadata parser relies on."""
    if isinstance(value, dict):
        return {k: _shape(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_shape(value[0])] if value else []
    return "null" if value is None else type(value).__name__


def _qos(topic: dict) -> list[dict]:
    q = topic["offered_qos_profiles"]
    return yaml.safe_load(q) if isinstance(q, str) else q


@pytest.fixture(scope="module")
def one_run(demo_raw) -> Path:
    return next(demo_raw.glob("scenario=normal/*.parquet"))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_metadata_has_the_shape_the_distros_rosbag2_writes(one_run, tmp_path, distro, storage):
    want = yaml.safe_load((FIXTURES / distro / "metadata.yaml").read_text())
    want = want["rosbag2_bagfile_information"]
    got = _info(export_run(one_run, tmp_path, storage=storage, distro=distro))
    assert got["version"] == want["version"] == METADATA_VERSION[distro]
    assert list(got) == list(want)  # every field, in the encoder's order
    topic, fixture_topic = (x["topics_with_message_count"][0] for x in (got, want))
    assert _shape(topic) == _shape(fixture_topic)
    # Humble parses offered_qos_profiles as a string (a list fails: rosbag2 issue 2013)
    raw = topic["topic_metadata"]["offered_qos_profiles"]
    assert isinstance(raw, str) == (distro == "humble")
    profile, fixture_profile = (_qos(t["topic_metadata"])[0] for t in (topic, fixture_topic))
    assert list(profile) == list(fixture_profile)
    assert _shape(profile) == _shape(fixture_profile)  # int enums (Humble), names (Jazzy)
    assert got["storage_identifier"] == storage
    assert got["files"][0]["path"] == got["relative_file_paths"][0]
    assert (tmp_path / one_run.stem / got["relative_file_paths"][0]).is_file()
    if distro == "jazzy":
        assert got["ros_distro"] == "jazzy"
        assert got["custom_data"]["fdd.start_time_ns"] == str(start_ns(EPOCH))
    counts = sum(t["message_count"] for t in got["topics_with_message_count"])
    assert counts == got["message_count"] == got["files"][0]["message_count"]


@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_each_distros_bag_imports_back_to_the_run(one_run, tmp_path, distro):
    bag = export_run(one_run, tmp_path / "bags", distro=distro)
    result = CliRunner().invoke(app, ["import", str(bag), "--out", str(tmp_path / "runs")])
    assert result.exit_code == 0, result.output
    back = read_run(Path(result.stdout.strip().splitlines()[-1]))
    run = read_run(one_run)
    t = run.column("t").to_numpy()
    np.testing.assert_allclose(back.column("t").to_numpy(), t, rtol=0, atol=1e-9)
    for name in ("tf_x", "amcl_x", "imu_gyro_z", "label"):
        assert back.column(name).to_pylist() == run.column(name).to_pylist(), name


def test_the_clock_starts_at_the_given_time_and_import_subtracts_it(one_run, tmp_path):
    at = "2025-06-01T12:00:00+02:00"
    out = tmp_path / "bags"
    result = CliRunner().invoke(app, ["export", str(one_run), "--out", str(out),
                                      "--start-time", at])  # fmt: skip
    assert result.exit_code == 0, result.output
    bag = out / one_run.stem
    assert _info(bag)["starting_time"]["nanoseconds_since_epoch"] == 1_748_772_000 * 10**9
    runs = CliRunner().invoke(app, ["import", str(bag), "--out", str(tmp_path / "runs")])
    assert runs.exit_code == 0, runs.output
    back = read_run(Path(runs.stdout.strip().splitlines()[-1]))
    assert back.column("t").to_numpy()[0] == read_run(one_run).column("t").to_numpy()[0] == 0


@pytest.mark.parametrize("value", ["yesterday", "-5", "1e12"])
def test_a_bad_start_time_is_refused_naming_the_option(one_run, tmp_path, value):
    result = CliRunner().invoke(app, ["export", str(one_run), "--out", str(tmp_path),
                                      "--start-time", value])  # fmt: skip
    assert result.exit_code == 2 and "--start-time" in result.output
    assert not list(tmp_path.iterdir())


def test_start_times_parse_as_utc_unless_told():
    assert start_ns("1970-01-02") == 86_400 * 10**9
    assert start_ns("1970-01-02T01:00:00+01:00") == 86_400 * 10**9
    assert start_ns(EPOCH) == start_ns("1767225600")


def test_a_flipped_byte_anywhere_is_refused_in_one_line(one_run, tmp_path):
    bag = export_run(one_run, tmp_path / "bags")
    (mcap,) = bag.glob("*.mcap")
    good = mcap.read_bytes()
    size = len(good)
    # the header, a chunk, the data end's checksum, the summary, the footer's offsets
    for k, at in enumerate((20, size // 2, size // 3, size - 300, size - 30)):
        bad = bytearray(good)
        bad[at] ^= 0x10
        mcap.write_bytes(bytes(bad))
        result = CliRunner().invoke(app, ["import", str(bag), "--out", str(tmp_path / f"r{k}")])
        assert result.exit_code == 2, (at, result.output)
        line = result.output.strip()
        assert "\n" not in line and "Traceback" not in line, (at, line)
    mcap.write_bytes(good)
    result = CliRunner().invoke(app, ["import", str(bag), "--out", str(tmp_path / "ok")])
    assert result.exit_code == 0, result.output
