from pathlib import Path

import pytest
import yaml

from fdd.config.sim import load_sim_config
from fdd.errors import ConfigError
from fdd.paths import DEFAULT_SIM_CONFIG


def write_variant(tmp_path: Path, edit) -> Path:
    data = yaml.safe_load(DEFAULT_SIM_CONFIG.read_text())
    edit(data)
    path = tmp_path / "sim.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def error_for(tmp_path, edit) -> str:
    path = write_variant(tmp_path, edit)
    with pytest.raises(ConfigError) as info:
        load_sim_config(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith(str(path))
    return msg


def test_default_config_loads():
    cfg = load_sim_config()
    assert cfg.lidar.n_beams == 2000 and cfg.lidar.n_logged == 350
    assert cfg.lidar.r_inf == 20.0 and cfg.lidar.noise_std == 0.01


def test_negative_noise_names_field_and_range(tmp_path):
    msg = error_for(tmp_path, lambda d: d["lidar"].update(noise_std=-0.1))
    assert "lidar.noise_std" in msg and "greater than or equal to 0" in msg and "-0.1" in msg


def test_unknown_field(tmp_path):
    msg = error_for(tmp_path, lambda d: d["lidar"].update(beams=10))
    assert "lidar.beams" in msg and "not permitted" in msg


def test_missing_field(tmp_path):
    msg = error_for(tmp_path, lambda d: d["robot"].pop("max_wheel_speed"))
    assert "robot.max_wheel_speed" in msg and "required" in msg


def test_logged_beams_above_raw(tmp_path):
    msg = error_for(tmp_path, lambda d: d["lidar"].update(n_logged=2500))
    assert "n_logged must be <= n_beams" in msg


def test_rate_not_whole_number_of_steps(tmp_path):
    msg = error_for(tmp_path, lambda d: d["rates"].update(lidar_hz=7))
    assert "rates.lidar_hz" in msg and "whole number" in msg


def test_start_outside_room(tmp_path):
    msg = error_for(tmp_path, lambda d: d["room"].update(start_pose=[5.0, 0.0, 0.0]))
    assert "room" in msg and "start_pose" in msg


def test_unknown_obstacle_shape(tmp_path):
    msg = error_for(tmp_path, lambda d: d["room"]["obstacles"][0].update(shape="cone"))
    assert "room.obstacles.0" in msg and "'box', 'cylinder'" in msg


def test_not_yaml(tmp_path):
    path = tmp_path / "sim.yaml"
    path.write_text("lidar: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_sim_config(path)


def test_unknown_robot_file():
    from fdd.sim.world import make_world

    with pytest.raises(ConfigError, match=r"robot\.mjcf"):
        make_world(load_sim_config(overrides={"robot": {"mjcf": "nope.xml"}}))


def test_the_row_rate_must_divide_the_laser_rate():
    with pytest.raises(
        ConfigError, match=r"rates: record_hz must divide lidar_hz \(10.0\).*got 4.0"
    ):
        load_sim_config(overrides={"rates": {"record_hz": 4.0}})
    assert (
        load_sim_config(
            overrides={"rates": {"lidar_hz": 40.0, "record_hz": 10.0}}
        ).rates.scans_per_row
        == 4
    )
