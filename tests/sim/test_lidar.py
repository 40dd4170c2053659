import mujoco
import numpy as np
import pytest

from fdd.config.sim import BoxObstacle, load_sim_config
from fdd.se2 import wrap_angle as wrap
from fdd.sim.layout import Box
from fdd.sim.lidar import Lidar, beam_angles, logged_indices
from fdd.sim.robot import RobotHandles, place_robot
from fdd.sim.world import make_world
from tests.analytic import cast_scene
from tests.helpers import assert_deterministic

LASER_OFFSET = np.array([0.004, 0.0])  # m in base_link, from the Stretch description
LASER_HEIGHT = 0.1664


def room_boxes(cfg):
    """The four walls, straight from the room config."""
    sx, sy = cfg.room.size
    t = cfg.room.wall_thickness
    return [
        ((0.0, sy / 2 + t / 2), (sx / 2 + t, t / 2), 0.0),
        ((0.0, -sy / 2 - t / 2), (sx / 2 + t, t / 2), 0.0),
        ((sx / 2 + t / 2, 0.0), (t / 2, sy / 2 + t), 0.0),
        ((-sx / 2 - t / 2, 0.0), (t / 2, sy / 2 + t), 0.0),
    ]


def obstacle_lists(obstacles):
    boxes, circles = [], []
    for o in obstacles:
        if isinstance(o, Box):
            boxes.append((np.array(o.center), np.array(o.half), o.yaw))
        elif isinstance(o, BoxObstacle):
            boxes.append((np.array(o.pos), np.array(o.size) / 2, o.yaw))
        elif hasattr(o, "radius") and hasattr(o, "pos"):
            circles.append((np.array(o.pos), o.radius))
        else:
            circles.append((np.array(o.center), o.radius))
    return boxes, circles


def free_poses(world, n, rng):
    """Poses whose 0.6 m square around base_link touches no wall or obstacle."""
    poses = []
    sx, sy = world.config.room.size
    while len(poses) < n:
        p = np.array([rng.uniform(-sx / 2, sx / 2), rng.uniform(-sy / 2, sy / 2)])
        if not any(s.overlaps_squares(p[None], 0.3)[0] for s in world.layout.shapes):
            poses.append((p[0], p[1], rng.uniform(-np.pi, np.pi)))
    return poses


def check_against_analytic(world, boxes, circles, n_poses, seed):
    cfg = world.config
    m = world.model
    d = mujoco.MjData(m)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    worst = 0.0
    for x, y, yaw in free_poses(world, n_poses, np.random.default_rng(seed)):
        place_robot(m, d, h, (x, y, yaw))
        ranges = lidar.scan(d)  # no rng: noise off
        c, s = np.cos(yaw), np.sin(yaw)
        origin = np.array([x, y]) + np.array([[c, -s], [s, c]]) @ LASER_OFFSET
        np.testing.assert_allclose(lidar.origin(d)[0], [*origin, LASER_HEIGHT], atol=1e-9)
        # The laser is mounted yawed by 180 deg: beam angle 0 looks behind the robot.
        world_angles = yaw + np.pi + beam_angles(cfg.lidar.n_beams)
        dirs = np.column_stack([np.cos(world_angles), np.sin(world_angles)])
        expected = cast_scene(origin, dirs, boxes, circles)
        expected = np.where(expected <= cfg.lidar.range_max, expected, cfg.lidar.r_inf)
        worst = max(worst, float(np.max(np.abs(ranges - expected))))
    return worst


def test_ranges_match_analytic_caster_default_room(cfg, world):
    boxes, circles = obstacle_lists(cfg.room.obstacles)
    worst = check_against_analytic(world, room_boxes(cfg) + boxes, circles, 150, seed=1)
    assert worst <= 1e-6


def test_ranges_match_analytic_caster_random_room(cfg):
    world = make_world(cfg, layout_seed=7)
    boxes, circles = obstacle_lists(world.layout.obstacles)
    worst = check_against_analytic(world, room_boxes(cfg) + boxes, circles, 100, seed=2)
    assert worst <= 1e-6


def test_no_return_and_too_close_become_r_inf():
    # A 30 m room: walls beyond the 12 m range in most directions.
    cfg = load_sim_config(overrides={"room": {"size": [30.0, 30.0], "obstacles": []}})
    world = make_world(cfg)
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    place_robot(m, d, h, (0.0, 0.0, 0.0))
    assert np.all(lidar.scan(d) == cfg.lidar.r_inf)
    # Robot facing the east wall (x = 15) with its laser 0.1 m from it: beams within
    # acos(0.1 / 0.15) = 48 deg of the wall normal return less than range_min.
    place_robot(m, d, h, (15.0 - 0.1 - LASER_OFFSET[0], 0.0, 0.0))
    ranges = lidar.scan(d)
    phi = np.abs(wrap(np.pi + beam_angles(cfg.lidar.n_beams)))  # from world +x
    assert np.all(ranges[phi < np.radians(45)] == cfg.lidar.r_inf)
    side = (phi > np.radians(50)) & (phi < np.radians(85))
    np.testing.assert_allclose(ranges[side], 0.1 / np.cos(phi[side]), atol=1e-9)


def test_noise_has_configured_std(cfg, world):
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    place_robot(m, d, h, cfg.room.start_pose)
    clean = lidar.scan(d)
    rng = np.random.default_rng(3)
    err = np.concatenate([lidar.scan(d, rng) - clean for _ in range(50)])  # 100k samples
    assert abs(err.mean()) < 3 * cfg.lidar.noise_std / np.sqrt(err.size)
    assert err.std() == pytest.approx(cfg.lidar.noise_std, rel=0.02)


def test_downsampling_rule():
    idx = logged_indices(2000, 350)
    assert len(idx) == 350 and idx[0] == 0 and idx[-1] == 1999
    np.testing.assert_array_equal(idx, np.floor(np.linspace(0, 1999, 350)).astype(int))
    assert np.all(np.diff(idx) >= 5)  # 1999 / 349 = 5.73 raw beams per logged beam
    assert len(np.unique(logged_indices(2000, 340))) == 340


def test_the_logged_scan_is_the_logged_beams(cfg, world):
    lidar = Lidar(world, RobotHandles.from_model(world.model), cfg.lidar)
    raw = np.arange(cfg.lidar.n_beams, dtype=float)
    out = lidar.logged_scan(raw)
    assert out.shape == (cfg.lidar.n_logged,)
    np.testing.assert_array_equal(out, lidar.logged)
    np.testing.assert_allclose(lidar.logged_angles, beam_angles(2000)[lidar.logged])


def test_beam_angles_cover_full_circle():
    a = beam_angles(2000)
    assert a[0] == -np.pi and a[-1] < np.pi
    np.testing.assert_allclose(np.diff(a), 2 * np.pi / 2000)


def test_same_seed_same_scan(cfg, world):
    m = world.model
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)

    def scan(seed):
        d = mujoco.MjData(m)
        place_robot(m, d, h, cfg.room.start_pose)
        rng = np.random.default_rng(seed)
        return {"scan": np.stack([lidar.scan(d, rng) for _ in range(3)])}

    assert_deterministic(scan)


def test_another_laser_is_cast_on_its_own_beams_and_logged_by_angle(cfg, world):
    # A 270 deg, 1081-beam laser facing the robot's front (the UST-10LX of unseen_lidar, no
    # realism): its beams match the analytic caster at its own angles; each logged beam holds
    # the range of the laser's beam nearest its angle, and the 90 deg behind the robot, where
    # the laser has no beam, hold r_inf with code INVALID.
    from fdd.rep117 import INVALID

    sensor = {"beams": 1081, "fov": 1.5 * np.pi, "center": np.pi}
    hokuyo = load_sim_config(overrides={"lidar": {"sensor": sensor}})
    w = make_world(hokuyo)
    m, d = w.model, mujoco.MjData(w.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(w, h, hokuyo.lidar)
    steps = np.arange(1081) * np.radians(0.25)
    np.testing.assert_allclose(lidar.angles, wrap(np.radians(45) + steps), atol=1e-12)
    pose = cfg.room.start_pose
    place_robot(m, d, h, pose)
    ranges = lidar.scan(d)
    boxes, circles = obstacle_lists(cfg.room.obstacles)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    origin = np.array(pose[:2]) + np.array([[c, -s], [s, c]]) @ LASER_OFFSET
    world_angles = pose[2] + np.pi + lidar.angles
    dirs = np.column_stack([np.cos(world_angles), np.sin(world_angles)])
    expected = cast_scene(origin, dirs, room_boxes(cfg) + boxes, circles)
    np.testing.assert_allclose(ranges, expected, atol=1e-6)
    grid = beam_angles(2000)[logged_indices(2000, 350)]
    behind = np.abs(grid) < np.radians(45) - np.radians(0.125)
    logged = lidar.logged_scan(ranges)
    assert np.all(logged[behind] == hokuyo.lidar.r_inf)
    assert np.all(lidar.logged_codes()[behind] == INVALID)
    seen = np.abs(grid) > np.radians(45) + np.radians(0.125)
    nearest = np.argmin(np.abs(wrap(grid[seen, None] - lidar.angles[None, :])), axis=1)
    np.testing.assert_array_equal(logged[seen], ranges[nearest])
    assert np.all(lidar.logged_codes()[seen] != INVALID)
