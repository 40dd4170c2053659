import math

import numpy as np
import pytest

from fdd.navigation.controller import PurePursuit
from fdd.navigation.costmap import INSCRIBED, LETHAL, inflate
from fdd.navigation.navigator import sample_goals
from fdd.navigation.planner import Planner
from fdd.sim.world import make_world


@pytest.fixture(scope="module")
def planner(world, cfg):
    return Planner(inflate(world.grid, cfg.navigation), cfg.navigation)


def test_costmap_follows_the_inflation_law(world, cfg):
    nav = cfg.navigation
    cm = inflate(world.grid, nav)
    assert np.all(cm.cost[world.grid.occupied] == LETHAL)
    inscribed = ~world.grid.occupied & (cm.distance < nav.robot_radius)
    assert np.all(cm.cost[inscribed] == INSCRIBED)
    band = (cm.distance >= nav.robot_radius) & (cm.distance <= nav.inflation_radius)
    expected = np.round(252 * np.exp(-3.0 * (cm.distance[band] - nav.robot_radius)))
    np.testing.assert_array_equal(cm.cost[band], expected)
    assert np.all(cm.cost[cm.distance > nav.inflation_radius] == 0)


@pytest.mark.parametrize("layout_seed", [None, 4])
def test_paths_never_enter_blocked_cells(cfg, layout_seed):
    world = make_world(cfg, layout_seed)
    cm = inflate(world.grid, cfg.navigation)
    planner = Planner(cm, cfg.navigation)
    rng = np.random.default_rng(0)
    free = world.grid.cell_to_world(np.argwhere(~cm.blocked))
    for _ in range(5):
        field = planner.field(free[rng.integers(len(free))])
        for start in free[rng.integers(len(free), size=40)]:
            path = field.path(start)
            if path is None:
                continue
            rc = world.grid.world_to_cell(path)
            assert np.all(cm.cost[rc[:, 0], rc[:, 1]] < INSCRIBED)
            steps = np.hypot(*np.diff(path, axis=0).T)
            assert np.all(steps <= world.grid.resolution * math.sqrt(2) + 1e-9)
            assert math.dist(path[-1], field.goal) <= world.grid.resolution


def test_path_is_shortest_in_open_space(planner, world):
    field = planner.field((-1.0, 1.0))
    path = field.path((-2.0, 1.0))
    length = np.hypot(*np.diff(path, axis=0).T).sum()
    assert length == pytest.approx(1.0, abs=0.06)


def test_a_robot_believed_inside_inflation_gets_a_way_out(planner, world, cfg):
    field = planner.field((0.0, 0.0))
    near_wall = (2.9, 0.0)  # 0.1 m from the east wall: inscribed
    path = field.path(near_wall)
    assert path is not None
    rc = world.grid.world_to_cell(path[3:])
    assert np.all(planner.costmap.cost[rc[:, 0], rc[:, 1]] < INSCRIBED)


def test_goal_in_an_obstacle_is_refused(planner):
    with pytest.raises(ValueError, match="free space"):
        planner.field((1.5, 2.0))


def test_goals_are_clear_reachable_and_spread(planner, cfg):
    nav = cfg.navigation
    for seed in range(10):
        goals = sample_goals(planner, (0.0, 0.0), nav, np.random.default_rng(seed))
        assert goals.shape == (nav.n_goals, 2)
        rc = planner.costmap.grid.world_to_cell(goals)
        assert np.all(planner.costmap.distance[rc[:, 0], rc[:, 1]] >= nav.goal_clearance)
        pts = np.vstack([[0.0, 0.0], goals])
        d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
        assert np.all(d[np.triu_indices(len(pts), 1)] >= nav.goal_separation)
        for g in goals:
            assert planner.field(g).reachable((0.0, 0.0))
    same = [sample_goals(planner, (0.0, 0.0), nav, np.random.default_rng(1)) for _ in range(2)]
    np.testing.assert_array_equal(*same)


def test_pure_pursuit_straight_turn_and_rotate(cfg):
    pp = PurePursuit(cfg.navigation)
    straight = np.column_stack([np.linspace(0, 3, 61), np.zeros(61)])
    v, w = pp.command((0.0, 0.0, 0.0), straight)
    assert v == pytest.approx(cfg.navigation.max_linear) and w == pytest.approx(0.0)
    v, w = pp.command((0.0, 0.0, math.pi), straight)  # path behind: turn in place
    assert v == 0.0 and abs(w) == cfg.navigation.max_angular
    arc = np.column_stack([np.linspace(0, 1, 21), np.linspace(0, 1, 21) ** 2])
    v, w = pp.command((0.0, 0.0, 0.0), arc)
    assert v > 0 and w > 0
    assert abs(w) <= cfg.navigation.max_angular
    near_end = pp.command((2.8, 0.0, 0.0), straight)[0]
    assert near_end < cfg.navigation.max_linear  # approach slow-down
