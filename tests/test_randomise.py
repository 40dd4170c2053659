"""Domain randomisation: the randomised profile's ranges, each run's draw, and where it is
recorded (``fdd.config.randomise``)."""

import json

import numpy as np
import pyarrow.parquet as pq
import pytest
import yaml
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.randomise import draw_world
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan_request, run_campaign
from fdd.dataset.store import INDEX_NAME, read_metadata, run_path
from fdd.errors import ConfigError
from fdd.paths import CONFIG_DIR
from fdd.report.card import write_card


def _value(cfg, path: str):
    node = cfg.model_dump(mode="json")
    for key in path.split("."):
        node = node[key]
    return node


@pytest.fixture(scope="module")
def randomised():
    return load_sim_config(profile="randomised")


def _profile(tmp_path, text: str, name: str = "p"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    return path


def test_the_randomised_profile_is_stretch_with_ranges(randomised):
    stretch = load_sim_config(profile="stretch")
    assert randomised.profile == "randomised" and len(randomised.randomise) >= 20
    assert randomised.lidar.quantum == stretch.lidar.quantum  # known: not randomised
    assert randomised.safety == stretch.safety
    for path, draw in randomised.randomise.items():
        low, high = draw.bounds
        here = _value(stretch, path)
        if draw.kind == "scale":
            assert low <= 1.0 <= high, path
        else:
            assert low <= here <= high, f"{path}: stretch's {here} outside {[low, high]}"


def test_a_draw_is_the_seeds_and_inside_its_range(randomised):
    a, b = draw_world(randomised, 7), draw_world(randomised, 7)
    assert a == b and a.drawn == b.drawn
    other = draw_world(randomised, 8)
    assert all(a.drawn[p] != other.drawn[p] for p in ("lidar.noise_std", "amcl.alphas"))
    for path, draw in randomised.randomise.items():
        low, high = draw.bounds
        assert low <= a.drawn[path] <= high, path
        if draw.kind != "scale":
            assert _value(a, path) == pytest.approx(a.drawn[path])
    assert isinstance(a.amcl.max_particles, int)
    factor = a.drawn["amcl.alphas"]
    assert a.amcl.alphas == pytest.approx(tuple(factor * v for v in randomised.amcl.alphas))
    assert draw_world(a, 9) is a  # one run's draw is not drawn again


def test_draws_spread_over_their_ranges(randomised):
    values = np.array([draw_world(randomised, s).drawn["lidar.noise_std"] for s in range(200)])
    low, high = randomised.randomise["lidar.noise_std"].bounds
    assert values.min() < low + 0.1 * (high - low) and values.max() > high - 0.1 * (high - low)
    widths = {draw_world(randomised, s).lidar.mixed_pixels.width for s in range(60)}
    assert widths == {1, 2, 3}


def test_a_new_parameter_moves_no_other_draw(tmp_path):
    one = _profile(tmp_path, "extends: stretch\nrandomise:\n"
                   "  lidar.noise_std: {uniform: [0.001, 0.006]}\n")  # fmt: skip
    two = _profile(tmp_path, "extends: stretch\nrandomise:\n"
                   "  imu.acc_bias_std: {log_uniform: [0.01, 0.1]}\n"
                   "  lidar.noise_std: {uniform: [0.001, 0.006]}\n", "q")  # fmt: skip
    a = draw_world(load_sim_config(profile=str(one)), 3)
    b = draw_world(load_sim_config(profile=str(two)), 3)
    assert a.drawn["lidar.noise_std"] == b.drawn["lidar.noise_std"]
    assert 0.01 <= b.imu.acc_bias_std <= 0.1


def test_a_config_without_ranges_hashes_as_before():
    dump = load_sim_config(profile="stretch").model_dump(mode="json")
    assert "randomise" not in dump and "drawn" not in dump


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("lidar.noise: {uniform: [0, 1]}", r"randomise: lidar.noise: .* no 'lidar.noise'"),
        ("lidor.noise_std: {uniform: [0, 1]}", r"has no 'lidor'"),
        ("amcl.max_particles: {uniform: [1000, 2000]}", r"uniform draws a float; .* is 2000"),
        ("lidar.noise_std: {integers: [1, 2]}", r"integers draws an integer"),
        ("lidar.noise_std: {uniform: [0.2, 0.1]}", r"low <= high"),
        ("lidar.noise_std: {uniform: [0.1, 0.2], scale: [1, 2]}", r"exactly one of"),
        ("imu.acc_bias_std: {log_uniform: [0.0, 0.1]}", r"must be positive"),
        ("amcl.max_particles: {integers: [100, 3000]}",
         r"min_particles must be <= max_particles .*every randomise range at one end"),
        ("lidar.noise_std: {uniform: [-0.1, 0.1]}", r"noise_std: .* greater than or equal to 0"),
    ],
)  # fmt: skip
def test_a_bad_range_is_refused_at_load_naming_it(tmp_path, line, message):
    path = _profile(tmp_path, f"extends: stretch\nrandomise:\n  {line}\n")
    with pytest.raises(ConfigError, match=message):
        load_sim_config(profile=str(path))


def test_profiles_extend_known_profiles_without_circles(tmp_path):
    _profile(tmp_path, "extends: b\n", "a")
    _profile(tmp_path, f"extends: {tmp_path / 'a.yaml'}\n", "b")
    with pytest.raises(ConfigError, match=r"extends: .*must be one of"):
        load_sim_config(profile=str(tmp_path / "a.yaml"))
    loop = _profile(tmp_path, "extends: PLACEHOLDER\n", "loop")
    loop.write_text(f"extends: {loop}\n")
    with pytest.raises(ConfigError, match=r"extend each other in a circle \(loop -> loop\)"):
        load_sim_config(profile=str(loop))


def test_a_randomised_campaign_records_each_runs_draw(tmp_path):
    campaign = tmp_path / "c.yaml"
    campaign.write_text(yaml.safe_dump({
        "description": "two randomised runs", "seed": 5, "layout": "per_run",
        "profile": "randomised", "duration": 3.0,
        "scenarios": [{"scenario": "normal", "runs": 2}],
    }))  # fmt: skip
    specs = plan_request(campaign=campaign)
    assert specs[0].sim.drawn != specs[1].sim.drawn
    assert specs[0].config_hash != specs[1].config_hash
    report = run_campaign(specs, tmp_path / "raw", workers=1)
    assert report.ok and report.finished == 2
    index = {
        r["run_id"]: json.loads(r["drawn"])
        for r in pq.read_table(tmp_path / "raw" / INDEX_NAME).to_pylist()
    }
    for spec in specs:
        meta = read_metadata(run_path(tmp_path / "raw", "normal", spec.run_id))
        assert meta.drawn == spec.sim.drawn == index[spec.run_id]
        assert meta.record()["drawn"] == meta.drawn
        assert meta.sim_config["amcl"]["max_particles"] == int(meta.drawn["amcl.max_particles"])
    shown = CliRunner().invoke(app, ["info", str(tmp_path / "raw"), "--json"])
    noise = json.loads(shown.stdout)["drawn"]["lidar.noise_std"]
    values = sorted(s.sim.drawn["lidar.noise_std"] for s in specs)
    assert (noise["runs"], noise["min"], noise["max"]) == (2, values[0], values[1])
    assert "drawn per run" in CliRunner().invoke(app, ["info", str(tmp_path / "raw")]).stdout
    card, _ = write_card(tmp_path / "raw")
    fields = json.loads(card.read_text())["recordSet"][0]["field"]
    drawn = next(f for f in fields if f["name"] == "drawn")
    assert drawn["dataType"] == "sc:Text" and "as JSON" in drawn["description"]
    again = plan_request(campaign=CONFIG_DIR / "campaigns" / "randomised.yaml", runs=1)
    assert all(s.sim.drawn for s in again)
