"""The stretch profile's LiDAR against its specification (docs/realism.md): statistics of
scans of known geometry, and the pure functions on hand-made scans."""

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.config.sim import load_sim_config
from fdd.sim import lidar_model as lm
from fdd.sim.lidar import Lidar
from fdd.sim.robot import RobotHandles, place_robot
from fdd.sim.world import make_world
from tests.analytic import cast_scene

HALF = 15.0  # m, half side of the test room: its +x wall's inner face is at x = 15
LASER_X = 0.004  # m, the laser ahead of base_link (the Stretch description)


def stretch_world(lidar=None, **room):
    """A stretch-profile world in a 30 m x 30 m room with the given overrides."""
    over = {"size": [2 * HALF, 2 * HALF], "obstacles": [], "clutter": None, "people": None}
    cfg = load_sim_config(profile="stretch", overrides={"room": over | room, "lidar": lidar or {}})
    return make_world(cfg)


def facing_wall(world, distance: float):
    """A Lidar, and MjData with the laser ``distance`` m from the +x wall, its beam 0 on it.

    The laser is yawed 180 deg in base_link, so a robot yawed pi looks along +x with beam 0.
    """
    h = RobotHandles.from_model(world.model)
    lidar = Lidar(world, h, world.config.lidar)
    d = mujoco.MjData(world.model)
    place_robot(world.model, d, h, (HALF - distance + LASER_X, 0.0, np.pi))
    return lidar, d


def wall_residuals(lidar, d, distance, scans, rng, half_width=0.05):
    """Ranges minus the true range d / cos(a), scans x beams within ``half_width`` rad of 0."""
    near = np.abs(lidar.angles) < half_width
    truth = distance / np.cos(lidar.angles[near])
    return np.stack([lidar.scan(d, rng)[near] - truth for _ in range(scans)])


@pytest.fixture(scope="module")
def flat():
    return stretch_world()


@pytest.mark.parametrize("distance", [1.0, 3.0, 6.0, 10.0])
def test_noise_grows_with_range_as_configured(flat, distance):
    lidar, d = facing_wall(flat, distance)
    lidar.reset(np.random.default_rng(1))
    res = wall_residuals(lidar, d, distance, 120, np.random.default_rng(2))
    res = np.where(res < 5.0, res, np.nan)  # lost returns (r_inf) are not noise
    res = res - np.nanmedian(res, axis=0)  # nor is the run's bias
    robust_sigma = 1.4826 * np.nanmedian(np.abs(res))  # nor are speckle outliers
    c = flat.config.lidar
    assert robust_sigma == pytest.approx(c.noise_std + c.noise_per_m * distance, rel=0.1)


def test_ranges_are_quarter_millimetres(flat):
    lidar, d = facing_wall(flat, 4.0)
    lidar.reset(np.random.default_rng(0))
    r = lidar.scan(d, np.random.default_rng(3))
    valid = r[r < flat.config.lidar.r_inf]
    steps = valid / 0.00025
    assert len(valid) > 400  # the walls within the 12 m range
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)


def test_bias_is_constant_within_a_run_and_varies_across_runs(flat):
    lidar, d = facing_wall(flat, 3.0)
    scan_rng = np.random.default_rng(4)
    halves = []
    for run in range(30):
        lidar.reset(np.random.default_rng(100 + run))
        res = wall_residuals(lidar, d, 3.0, 80, scan_rng)
        halves.append((np.median(res[:40]), np.median(res[40:]), lidar.bias))
    first, second, bias = np.array(halves).T
    sigma = flat.config.lidar.bias_std
    # Medians of 40 scans x 32 beams: standard error 0.0008 m against a bias sigma of 0.005.
    np.testing.assert_allclose(first, bias, atol=0.003)  # the scan's error is its bias
    np.testing.assert_allclose(first, second, atol=0.003)  # ... all run long
    assert 0.6 * sigma < np.std(bias) < 1.5 * sigma  # ... and drawn anew per run


def test_the_mast_sector_is_empty_in_every_scan(flat):
    lidar, d = facing_wall(flat, 3.0)
    lidar.reset(np.random.default_rng(0))
    rng = np.random.default_rng(5)
    lo, hi = flat.config.lidar.occluded[0]
    inside = (lidar.angles > lo) & (lidar.angles < hi)
    beside = (lidar.angles > hi + 0.05) & (lidar.angles < hi + 0.3)
    for _ in range(20):
        r = lidar.scan(d, rng)
        assert (r[inside] == flat.config.lidar.r_inf).all()
        assert (r[beside] < flat.config.lidar.r_inf).mean() > 0.9


def test_mixed_pixels_appear_only_at_depth_edges():
    pillar = {"shape": "cylinder", "radius": 0.3, "pos": [HALF - 4.0, 0.0]}
    world = stretch_world({"speckle_probability": 0.0}, obstacles=[pillar],
                          obstacle_materials=["white_paint"])  # fmt: skip
    lidar, d = facing_wall(world, 6.0)
    lidar.reset(np.random.default_rng(0))
    pos, rot = lidar.origin(d)
    dirs = np.stack([np.cos(lidar.angles), np.sin(lidar.angles)], 1) @ rot[:2, :2].T
    walls = [((0.0, HALF + 0.05), (HALF + 0.1, 0.05), 0.0), ((0.0, -HALF - 0.05),
             (HALF + 0.1, 0.05), 0.0), ((HALF + 0.05, 0.0), (0.05, HALF), 0.0),
             ((-HALF - 0.05, 0.0), (0.05, HALF), 0.0)]  # fmt: skip
    bg = cast_scene(pos[:2], dirs, [(np.array(c), np.array(h), y) for c, h, y in walls], [])
    truth = cast_scene(pos[:2], dirs, [(np.array(c), np.array(h), y) for c, h, y in walls],
                       [(np.array(pillar["pos"]), 0.3)])  # fmt: skip
    edge = np.flatnonzero(np.abs(np.diff(truth)) > 0.1)
    near = np.zeros(len(truth), dtype=bool)
    for e in edge:  # the configured width, plus one beam for the azimuth jitter
        near[max(e - 2, 0) : e + 4] = True
    rng = np.random.default_rng(6)
    between = np.zeros(len(truth), dtype=bool)
    c = world.config.lidar
    tol = 5 * (c.noise_std + c.noise_per_m * truth)  # m: five sigma of the range's noise
    for _ in range(60):
        r = lidar.scan(d, rng)
        between |= (np.abs(r - truth) > tol) & (np.abs(r - bg) > tol) & (r < c.r_inf)
    assert between[near].any()  # mixed pixels happen ...
    assert not (between & ~near).any()  # ... and only beside the pillar's edges


def test_return_loss_rises_with_incidence_and_with_dark_surfaces():
    def returned(material, rng, lo, hi):
        world = stretch_world(wall_materials=[material])
        lidar, d = facing_wall(world, 2.0)
        lidar.reset(np.random.default_rng(0))
        a = np.abs(lidar.angles)
        beams = (a > lo) & (a < hi) & ~lidar._occluded
        hits = np.mean([lidar.scan(d, rng)[beams] < 20.0 for _ in range(30)])
        return hits

    rng = np.random.default_rng(7)
    # The +x wall seen at incidence a lies 2 / cos(a) m away; the far grazing beams hit it.
    white_normal = returned("white_paint", rng, 0.0, 0.5)
    white_grazing = returned("white_paint", rng, 1.40, 1.45)
    dark_far = returned("dark_fabric", rng, 1.2, 1.25)
    white_far = returned("white_paint", rng, 1.2, 1.25)
    assert white_normal > 0.99
    assert white_grazing < white_normal - 0.1
    assert dark_far < white_far - 0.5


@settings(deadline=None)  # the first example loads the compiled kernel (numba's import)
@given(
    r=st.floats(0.2, 11.0),
    a=st.floats(0.0, 1.5),
    da=st.floats(0.01, 0.07),
    rho=st.floats(0.05, 1.0),
)
def test_return_probability_falls_with_angle_range_and_darkness(r, a, da, rho):
    white = np.array([[rho, 0.0, 0.2]])
    darker = np.array([[rho * 0.5, 0.0, 0.2]])

    def p(rr, aa, s):
        return lm.return_probability(np.array([rr]), np.cos(np.array([aa])), s, 20.0, 0.2)[0]

    assert p(r, a + da, white) <= p(r, a, white)
    assert p(r * 1.1, a, white) <= p(r, a, white)
    assert p(r, a, darker) <= p(r, a, white)


def test_a_shiny_surface_returns_only_near_normal_incidence():
    shiny = np.array([[0.03, 3.0, 0.15]] * 2)
    p = lm.return_probability(np.array([5.0, 5.0]), np.cos(np.array([0.0, 0.8])), shiny, 20, 0.2)
    assert p[0] > 0.99 and p[1] < 0.2


def test_mixed_pixels_touch_only_beams_beside_the_edges():
    r = np.array([5.0] * 10 + [2.0] * 10 + [5.0] * 10)
    geom = np.array([0] * 10 + [1] * 10 + [0] * 10)
    edges = lm.depth_edges(r, geom, 0.1)
    assert edges.tolist() == [9, 19]
    out = lm.mixed_pixels(r, edges, 2, 1.0, 0.0, np.random.default_rng(0))
    changed = np.flatnonzero(out != r)
    assert set(changed) <= {8, 9, 10, 11, 18, 19, 20, 21}
    assert ((out[changed] >= 2.0) & (out[changed] <= 5.0)).all()


def test_a_scan_short_of_360_degrees_has_no_edge_across_its_gap():
    # Its last and first beams lie a blind sector apart: no depth edge between them, and no
    # mixed pixel spills past either end.
    r = np.array([2.0] * 10 + [5.0] * 10)
    geom = np.array([1] * 10 + [0] * 10)
    assert lm.depth_edges(r, geom, 0.1).tolist() == [9, 19]
    edges = lm.depth_edges(r, geom, 0.1, cyclic=False)
    assert edges.tolist() == [9]
    first = np.array([0])  # an edge between the first two beams, three beams wide, all dropped
    out = lm.mixed_pixels(r, first, 3, 1.0, 1.0, np.random.default_rng(0), cyclic=False)
    assert set(np.flatnonzero(np.isnan(out))) == {0, 1, 2, 3}
    wrapped = lm.mixed_pixels(r, first, 3, 1.0, 1.0, np.random.default_rng(0))
    assert set(np.flatnonzero(np.isnan(wrapped))) == {18, 19, 0, 1, 2, 3}


def test_surface_normals_of_a_plane_a_box_and_a_cylinder():
    spec = mujoco.MjSpec()
    w = spec.worldbody
    w.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1], pos=[3, 0, 0],
               quat=[0.7071068, 0, -0.7071068, 0])  # fmt: skip
    w.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5, 0.2, 0.5], pos=[0, 2, 0])
    w.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.3, 0.5, 0], pos=[0, -2, 0])
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    points = np.array([[3.0, 0.5, 0.0], [0.1, 1.8, 0.0], [0.5, 2.1, 0.0], [0.3, -2.0, 0.0]])
    n = lm.surface_normals(points, np.array([0, 1, 1, 2]), m.geom_type, d.geom_xpos,
                           d.geom_xmat.reshape(-1, 3, 3), m.geom_size)  # fmt: skip
    np.testing.assert_allclose(n, [[-1, 0], [0, -1], [1, 0], [1, 0]], atol=1e-6)


def test_beam_returns_is_the_two_models_on_the_cast():
    # A stretch room with obstacles, clutter and its materials: the compiled pass over a
    # cast equals surface_normals and return_probability composed by hand, bit for bit.
    world = make_world(load_sim_config(profile="stretch"))
    h = RobotHandles.from_model(world.model)
    lidar = Lidar(world, h, world.config.lidar)
    d = mujoco.MjData(world.model)
    place_robot(world.model, d, h, (0.3, -0.2, 0.7))
    lidar.scan(d, np.random.default_rng(0))
    pos, _ = lidar.origin(d)
    dirs, dist, geom = lidar._dirs.reshape(-1, 3), lidar._dist, lidar._geomid
    read = lidar.read[::3]
    rd, rays = lidar.ray_data, world.ray_model
    scene = (rays.geom_type, rd.geom_xpos, rd.geom_xmat.reshape(-1, 3, 3), rays.geom_size)
    hit, p = lm.beam_returns(pos, dirs, dist, geom, read, scene, world.surfaces, 20.0, 0.2)
    want = read[geom[read] >= 0]
    assert hit.tolist() == want.tolist() and len(want) > 100
    normals = lm.surface_normals(pos + dirs[want] * dist[want, None], geom[want], *scene)
    cos_inc = np.abs(normals[:, 0] * dirs[want, 0] + normals[:, 1] * dirs[want, 1])
    expected = lm.return_probability(dist[want], cos_inc, world.surfaces[geom[want]], 20.0, 0.2)
    np.testing.assert_array_equal(p, expected)
    kinds = set(rays.geom_type[geom[want]].tolist())
    assert kinds == {int(k) for k in (mujoco.mjtGeom.mjGEOM_PLANE, mujoco.mjtGeom.mjGEOM_BOX,
                                      mujoco.mjtGeom.mjGEOM_CYLINDER)}  # fmt: skip
