import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.localization.amcl import beam_subset
from fdd.localization.likelihood import LikelihoodField
from fdd.sim.lidar import beam_angles
from fdd.sim.occupancy import OccupancyGrid, distance_field

PARAMS = dict(z_hit=0.5, z_rand=0.5, sigma_hit=0.2, max_dist=2.0, range_min=0.15, range_max=12.0)


def pz(z):
    return 0.5 * np.exp(-(z**2) / (2 * 0.2**2)) + 0.5 / 12.0


@pytest.fixture
def wall_grid():
    """A 4 m x 4 m map, 0.1 m cells, with a wall along the column x in [2.0, 2.1)."""
    data = np.zeros((40, 40), dtype=np.uint8)
    data[:, 20] = 100
    return OccupancyGrid(data, (0.0, 0.0), 0.1)


def test_distance_field_is_euclidean_and_capped(wall_grid):
    d = distance_field(wall_grid, 0.5)
    assert d[10, 20] == 0.0
    assert d[10, 17] == pytest.approx(0.3)
    assert d[10, 0] == 0.5  # 2.0 m away, capped


def test_table_holds_pz_cubed_and_off_map_sentinel(wall_grid):
    field = LikelihoodField.build(wall_grid, **PARAMS)
    assert field.cell_value(10, 20) == pytest.approx(pz(0.0) ** 3, rel=1e-6)
    assert field.cell_value(10, 17) == pytest.approx(pz(0.3) ** 3, rel=1e-6)
    assert field.off_map == pytest.approx(pz(2.0) ** 3, rel=1e-6)
    assert len(field.table) == 42 * 42


def test_beam_on_the_wall_scores_its_analytic_value(wall_grid):
    field = LikelihoodField.build(wall_grid, **PARAMS)
    # Particle at (1.0, 2.0) facing +x, laser at its origin; one beam straight ahead to the
    # wall's cell centre at x = 2.05 and four beams off the map (just past an edge or far).
    poses = np.array([[1.0, 2.0, 0.0]])
    ranges = np.array([1.05, 1.02, 5.0, 2.01, 30.0 - 1e-3])
    bearings = np.array([0.0, np.pi, np.pi, np.pi / 2, -np.pi / 2])
    field_far = LikelihoodField.build(wall_grid, **{**PARAMS, "range_max": 30.0})
    factor = field_far.weight_factors(poses, (0.0, 0.0, 0.0), ranges, bearings)
    p_wall = 0.5 * np.exp(0.0) + 0.5 / 30.0
    p_off = 0.5 * np.exp(-(2.0**2) / (2 * 0.2**2)) + 0.5 / 30.0
    assert factor[0] == pytest.approx(1 + p_wall**3 + 4 * p_off**3, rel=1e-5)
    factor = field.weight_factors(poses, (0.0, 0.0, 0.0), ranges[:1], bearings[:1])
    assert factor[0] == pytest.approx(1 + pz(0.0) ** 3, rel=1e-5)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(0, 5000), seed=st.integers(0, 2**32 - 1), wide=st.booleans())
def test_the_compiled_sum_adds_as_numpy_does(n, seed, wide):
    # Bit for bit, float32 terms or float64, across numpy's 8-term blocks and its halving
    # above 128 terms: the weights, and so every run's bytes, do not move.
    from fdd.localization.kernels import pairwise_sum

    rng = np.random.default_rng(seed)
    a = rng.random(n) ** 3 * (1e4 if wide else 1.0)
    for x in (a.astype(np.float32), a - (a.mean() if n else 0.0)):
        assert pairwise_sum(x, 0, n) == np.add.reduce(x, dtype=np.float64)


def test_every_beam_scores_the_cell_of_its_endpoint(wall_grid):
    # The compiled loop against the rule it states, per particle and beam: the endpoint's
    # padded cell (float32 coordinates, floor after clipping into the padded map).
    field = LikelihoodField.build(wall_grid, **PARAMS)
    rng = np.random.default_rng(4)
    poses = np.column_stack([rng.uniform(-1, 5, 300), rng.uniform(-1, 5, 300),
                             rng.uniform(-7, 7, 300)])  # fmt: skip
    ranges, bearings = rng.uniform(0.2, 11.0, 40), rng.uniform(-np.pi, np.pi, 40)
    laser = (0.1, -0.05, np.pi)
    got = field.weight_factors(poses, laser, ranges, bearings)
    yaw = poses[:, 2]
    ox = poses[:, 0] + np.cos(yaw) * laser[0] - np.sin(yaw) * laser[1]
    oy = poses[:, 1] + np.sin(yaw) * laser[0] + np.cos(yaw) * laser[1]
    ex = ox[:, None] + ranges * np.cos(yaw[:, None] + laser[2] + bearings)
    ey = oy[:, None] + ranges * np.sin(yaw[:, None] + laser[2] + bearings)
    col = np.clip(np.floor(ex / 0.1) + 1, 0, 41).astype(int)
    row = np.clip(np.floor(ey / 0.1) + 1, 0, 41).astype(int)
    want = 1.0 + field.table[row * 42 + col].astype(float).sum(axis=1)
    np.testing.assert_allclose(got, want, rtol=1e-6)


def test_all_invalid_beams_leave_weights_alone(wall_grid):
    field = LikelihoodField.build(wall_grid, **PARAMS)
    poses = np.random.default_rng(0).uniform(0, 4, (100, 3))
    ranges = np.array([20.0, 12.0, 0.1, np.nan])
    f = field.weight_factors(poses, (0.0, 0.0, 0.0), ranges, np.zeros(4))
    np.testing.assert_array_equal(f, 1.0)


def test_true_pose_beats_a_displaced_one(world, cfg):
    """With a clean scan of the room, the true pose outweighs a pose 0.3 m off."""
    import mujoco

    from fdd.sim.lidar import Lidar
    from fdd.sim.robot import RobotHandles, place_robot

    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    lidar = Lidar(world, h, cfg.lidar)
    place_robot(m, d, h, (0.5, 0.5, 0.3))
    scan = lidar.scan(d)
    field = LikelihoodField.build(world.grid, **PARAMS)
    beams = beam_subset(2000, 60)
    poses = np.array([[0.5, 0.5, 0.3], [0.8, 0.5, 0.3], [0.5, 0.5, 0.6]])
    f = field.weight_factors(poses, (0.004, 0.0, np.pi), scan[beams], beam_angles(2000)[beams])
    assert f[0] > f[1] and f[0] > f[2]


def test_nav2_beam_step_rule():
    assert len(beam_subset(2000, 60)) == 61  # step 1999 // 59 = 33
    assert np.all(np.diff(beam_subset(2000, 60)) == 33)
    assert len(beam_subset(350, 60)) == 70  # step 5, the benchmark's 70 beams
    assert len(beam_subset(350, 30)) == 30  # step 12
