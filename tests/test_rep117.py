"""REP 117 in the data: each beam's reason for having no range, from the sensor and the faults
to the run file, the bag and back."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd import rep117
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.store import read_metadata, read_run
from fdd.episode import run_episode
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.lidar_model import in_sectors
from fdd.sim.world import make_world
from tests.guards import REFERENCE_RUNS

R_INF = 20.0


def test_a_beam_a_fault_empties_lost_its_measurement():
    before = np.array([0, 0, 1, 2, 3, 0], np.uint8)
    after = np.array([1.0, R_INF, R_INF, R_INF, R_INF, 0.05])  # a fault dropped beam 1
    assert rep117.after_faults(before, after, R_INF).tolist() == [0, 3, 1, 2, 3, 0]


@settings(max_examples=50, deadline=None)
@given(st.lists(st.integers(0, 3), min_size=1, max_size=40), st.floats(0.2, 11.0))
def test_published_ranges_read_back_as_their_codes(codes, value):
    codes = np.array(codes, np.uint8)
    ranges = np.where(codes == 0, value, R_INF).astype(np.float32)
    out = rep117.published(ranges, codes)
    assert np.isposinf(out[codes == 1]).all() and np.isneginf(out[codes == 2]).all()
    assert np.isnan(out[codes == 3]).all() and (out[codes == 0] == np.float32(value)).all()
    assert rep117.read(out, 0.15, 12.0).tolist() == codes.tolist()


def test_finite_values_outside_the_limits_read_as_too_close_or_nothing_in_range():
    got = rep117.read(np.array([0.05, 0.15, 12.0, 30.0], np.float32), 0.15, 12.0)
    assert got.tolist() == [rep117.TOO_CLOSE, 0, 0, rep117.NO_RETURN]


@pytest.mark.parametrize("profile", ["ideal", "stretch"])
def test_every_empty_beam_of_a_run_has_its_reason(profile):
    cfg = load_sim_config(profile=profile)
    result = run_episode(make_world(cfg), 15.0, 5, load_scenario("dropout_full"))  # ON from 10 s
    ranges, codes = result.columns["ranges"], result.columns["range_code"]
    assert codes.dtype == np.uint8 and codes.shape == ranges.shape
    assert ((ranges >= cfg.lidar.r_inf) == (codes != rep117.RETURN)).all()
    on = result.columns["label"] == "Dropout"
    # full dropout: every beam lost, but one that had no measurement already keeps its reason
    assert on.sum() > 30 and (codes[on] != rep117.RETURN).all()
    assert (codes[on] == rep117.INVALID).mean() > 0.8
    lidar = cfg.lidar
    logged = logged_indices(lidar.n_beams, lidar.n_logged)
    mast = in_sectors(beam_angles(lidar.n_beams), lidar.occluded)[logged]
    if profile == "stretch":  # the body's sector is filtered in every scan
        assert mast.any() and (codes[:, mast] == rep117.INVALID).all()
        assert (codes == rep117.NO_RETURN).any()  # return loss on dark or far surfaces
    else:  # a closed room within range_max: every empty beam is a fault's
        assert not mast.any() and set(np.unique(codes)) <= {rep117.RETURN, rep117.INVALID}


def test_a_version_3_run_reads_with_codes_from_its_ranges():
    path = sorted(REFERENCE_RUNS.glob("*.parquet"))[0]
    meta = read_metadata(path)
    assert meta.schema_version == "3" and "range_code" not in pq.read_schema(path).names
    table = read_run(path)
    ranges = np.stack(table.column("ranges").to_numpy(zero_copy_only=False))
    codes = np.stack(table.column("range_code").to_numpy(zero_copy_only=False))
    r_inf = meta.sim_config["lidar"]["r_inf"]
    assert (codes == np.where(ranges >= r_inf, rep117.NO_RETURN, rep117.RETURN)).all()
    assert table.column_names.index("range_code") == table.column_names.index("ranges") + 1


def test_a_version_3_run_exported_and_imported_is_a_version_4_run(tmp_path):
    from typer.testing import CliRunner

    from fdd.cli import app
    from fdd.ros.to_bag import export_run

    path = REFERENCE_RUNS / "ideal-dropout_high-0000.parquet"
    bag = export_run(path, tmp_path / "bags")
    result = CliRunner().invoke(app, ["import", str(bag), "--out", str(tmp_path / "runs")])
    assert result.exit_code == 0, result.output
    back = Path(result.stdout.strip().splitlines()[-1])
    assert read_metadata(back).schema_version == "4"
    table = read_run(back)
    assert table.column_names.count("range_code") == 1
    assert table.column("range_code").equals(read_run(path).column("range_code"))
