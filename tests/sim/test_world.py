import numpy as np
import pytest

from fdd.config.sim import load_sim_config
from fdd.errors import ConfigError
from fdd.sim.layout import Box, Cylinder, make_layout
from fdd.sim.world import WORLD_GROUP, make_world


def inside(shape, pts):
    """Point-in-footprint, written out independently of the shapes' own methods."""
    rel = pts - np.asarray(shape.center)
    if isinstance(shape, Cylinder):
        return np.hypot(*rel.T) < shape.radius
    c, s = np.cos(shape.yaw), np.sin(shape.yaw)
    u = rel @ np.array([c, s])
    v = rel @ np.array([-s, c])
    return (np.abs(u) < shape.half[0]) & (np.abs(v) < shape.half[1])


def area_perimeter(shape):
    if isinstance(shape, Cylinder):
        return np.pi * shape.radius**2, 2 * np.pi * shape.radius
    hx, hy = shape.half
    return 4 * hx * hy, 4 * (hx + hy)


def test_grid_has_the_room_frame(world, cfg):
    g = world.grid
    assert g.resolution == cfg.map.resolution
    assert g.origin == pytest.approx((-3.1, -4.1))
    assert g.shape == (164, 124)
    rc = g.world_to_cell(np.array([[0.01, 0.01], [-3.09, -4.09]]))
    np.testing.assert_array_equal(rc, [[82, 62], [0, 0]])
    np.testing.assert_allclose(g.cell_to_world(rc[1:]), [[-3.075, -4.075]])


@pytest.mark.parametrize("layout_seed", [None, 11])
def test_grid_agrees_with_geometry(cfg, layout_seed):
    world = make_world(cfg, layout_seed)
    g, shapes = world.grid, world.layout.shapes
    rng = np.random.default_rng(0)
    xmin, ymin, xmax, ymax = world.layout.bounds
    pts = rng.uniform([xmin, ymin], [xmax, ymax], size=(200_000, 2))
    in_any = np.zeros(len(pts), dtype=bool)
    for s in shapes:
        in_any |= inside(s, pts)
    rc = g.world_to_cell(pts)
    occ = g.occupied[rc[:, 0], rc[:, 1]]
    assert np.all(occ[in_any]), "a point inside an obstacle lies in a free cell"
    # Occupied area: at least the shapes' area, at most that plus a one-cell band.
    area = g.occupied.sum() * g.resolution**2
    exact = sum(area_perimeter(s)[0] for s in shapes)
    band = sum(area_perimeter(s)[1] for s in shapes) * g.resolution
    assert exact - 1e-9 <= area <= exact + band


def test_default_layout_follows_config(cfg):
    layout = make_layout(cfg.room)
    assert len(layout.obstacles) == 3
    for spec, shape in zip(cfg.room.obstacles, layout.obstacles, strict=True):
        assert shape.center == pytest.approx(spec.pos)


def min_gap(a, b, n=400):
    """Smallest distance between points sampled on the two footprints' boundaries."""

    def boundary(s):
        t = np.linspace(0, 2 * np.pi, n, endpoint=False)
        if isinstance(s, Cylinder):
            return np.asarray(s.center) + s.radius * np.column_stack([np.cos(t), np.sin(t)])
        u = np.linspace(-1, 1, n // 4)
        hx, hy = s.half
        local = np.concatenate(
            [
                np.column_stack([u * hx, np.full_like(u, hy)]),
                np.column_stack([u * hx, np.full_like(u, -hy)]),
                np.column_stack([np.full_like(u, hx), u * hy]),
                np.column_stack([np.full_like(u, -hx), u * hy]),
            ]
        )
        c, sn = np.cos(s.yaw), np.sin(s.yaw)
        return np.asarray(s.center) + local @ np.array([[c, sn], [-sn, c]])

    pa, pb = boundary(a), boundary(b)
    return np.min(np.hypot(*(pa[:, None, :] - pb[None, :, :]).transpose(2, 0, 1)))


@pytest.mark.parametrize("seed", range(25))
def test_random_layouts_keep_clearance(cfg, seed):
    layout = make_layout(cfg.room, seed)
    rl = cfg.room.random_layout
    obs = layout.obstacles
    assert len(obs) == len(cfg.room.obstacles)
    for i in range(len(obs)):
        for j in range(i + 1, len(obs)):
            assert min_gap(obs[i], obs[j]) >= rl.clearance - 1e-6
        for wall in layout.walls:
            assert min_gap(obs[i], wall) >= rl.clearance - 0.02  # sampled boundary
        start = np.asarray(cfg.room.start_pose[:2])
        assert not inside(obs[i], start[None])[0]
        assert min_gap(obs[i], Cylinder(tuple(start), 1e-6, 1.0)) >= rl.start_clearance - 1e-3


def test_layout_seed_is_deterministic(cfg):
    assert make_layout(cfg.room, 5) == make_layout(cfg.room, 5)
    assert make_layout(cfg.room, 5) != make_layout(cfg.room, 6)


def test_impossible_layout_is_a_clear_error():
    cfg = load_sim_config(
        overrides={"room": {"random_layout": {"clearance": 2.5}, "layout_seed": 1}}
    )
    with pytest.raises(ConfigError, match="random_layout"):
        make_world(cfg)


def test_start_inside_obstacle_is_rejected():
    cfg = load_sim_config(overrides={"room": {"start_pose": [1.5, 2.0, 0.0]}})
    with pytest.raises(ConfigError, match="start_pose"):
        make_world(cfg)


def test_model_is_lean_and_grouped(world):
    m = world.model
    assert m.ngeom <= 16  # ray-casting cost grows with every geom
    names = [m.geom(i).name for i in range(m.ngeom)]
    world_geoms = [i for i, n in enumerate(names) if n.startswith(("wall_", "obstacle_"))]
    assert len(world_geoms) == 7
    assert np.all(m.geom_group[world_geoms] == WORLD_GROUP)
    robot = [i for i, n in enumerate(names) if n.startswith("robot/")]
    assert len(robot) + len(world_geoms) + 1 == m.ngeom  # + the floor, never cast against
    assert np.all(m.geom_group[robot] != WORLD_GROUP)
    assert m.geom_group[names.index("floor")] != WORLD_GROUP
    assert m.opt.timestep == world.config.physics.timestep


def test_box_and_cylinder_overlap_tests():
    box = Box((0.0, 0.0), (1.0, 0.5), np.pi / 4, 1.0)
    # The rotated box reaches x = cos45 * 1.0 + sin45 * 0.5 on the x axis.
    corner = np.array([[np.cos(np.pi / 4) * 1.0 + np.sin(np.pi / 4) * 0.5, 0.0]])
    assert not box.overlaps_squares(corner + [[0.2, 0.0]], 0.1)[0]
    assert box.overlaps_squares(corner - [[0.2, 0.0]], 0.1)[0]
    cyl = Cylinder((0.0, 0.0), 1.0, 1.0)
    assert cyl.overlaps_squares(np.array([[1.05, 0.0]]), 0.1)[0]
    assert not cyl.overlaps_squares(np.array([[0.8, 0.8]]), 0.05)[0]
