"""One run: the closed loop of physics, sensors, faults, AMCL and navigation.

``sim/`` answers "what is the state"; this module decides what happens next and records one
row per LiDAR scan (DESIGN section 5). Faults enter in exactly one place: a ``FaultModel``
(``fdd.faults``) transforms the raw scan before AMCL sees it and the published
odom -> base_link before AMCL and the navigator use it, and labels every sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fdd.config import ScenarioConfig
from fdd.faults.base import NORMAL, FaultModel, NoFault
from fdd.faults.injector import ScenarioFaults
from fdd.localization.amcl import Amcl
from fdd.navigation.costmap import inflate
from fdd.navigation.navigator import Navigator, sample_goals
from fdd.navigation.planner import Planner
from fdd.seeding import run_streams
from fdd.sim.robot import laser_pose
from fdd.sim.simulator import Simulator
from fdd.sim.world import World


def fault_model(scenario: ScenarioConfig | None, rng, r_inf: float) -> FaultModel:
    """The run's fault model: the scenario's faults, or none."""
    if scenario is None or not scenario.faults:
        return NoFault()
    return ScenarioFaults(scenario, rng, r_inf)


_FLOAT_COLUMNS = (
    "t gt_x gt_y gt_yaw odom_x odom_y odom_yaw tf_x tf_y tf_yaw "
    "amcl_x amcl_y amcl_yaw amcl_cov_xx amcl_cov_xy amcl_cov_yy amcl_cov_yaw amcl_cov_trace "
    "map_x map_y map_yaw particle_mean_x particle_mean_y particle_mean_yaw "
    "particle_std_x particle_std_y particle_std_yaw n_eff "
    "cmd_v cmd_w cmd_wheel_left cmd_wheel_right wheel_rate_left wheel_rate_right "
    "imu_acc_x imu_acc_y imu_acc_z imu_gyro_z fault_magnitude goal_x goal_y"
).split()
_INT_COLUMNS = ("particle_count", "n_clusters", "goal_index", "goals_reached")
_BOOL_COLUMNS = ("amcl_updated", "fault_active", "collision")
_STR_COLUMNS = ("label", "nav_state")


@dataclass(frozen=True)
class EpisodeResult:
    columns: dict[str, np.ndarray]  # one row per LiDAR scan; ``ranges`` is (n, n_logged)
    labels: list[tuple[str, ...]]  # per row, every active class
    end_reason: str  # time_limit, stuck (no real progress for episode.stuck_time) or collision
    goals: np.ndarray  # (n_goals, 2) m, map frame
    goals_reached: int
    goals_abandoned: int
    seed: int

    @property
    def n_rows(self) -> int:
        return len(self.columns["t"])


def run_episode(
    world: World, duration: float, seed: int, scenario: ScenarioConfig | None = None
) -> EpisodeResult:
    """Simulate ``duration`` s from the layout's start pose, with ``scenario``'s faults.

    Every random draw follows ``seed``.
    """
    cfg = world.config
    rngs = run_streams(seed)
    fault = fault_model(scenario, rngs["faults"], cfg.lidar.r_inf)
    sim = Simulator(world)
    sim.reset()
    h = sim.handles
    amcl = Amcl.for_map(
        cfg.amcl,
        world.grid,
        laser_pose(world.model, h),
        sim.lidar.angles,
        cfg.lidar.range_min,
        cfg.lidar.range_max,
        rngs["amcl"],
    )
    start = np.asarray(world.layout.start_pose, dtype=float)
    amcl.initialize(start)
    planner = Planner(inflate(world.grid, cfg.navigation), cfg.navigation)
    goals = sample_goals(planner, start[:2], cfg.navigation, rngs["goals"])
    nav = Navigator(planner, goals, cfg.navigation, cfg.rates.control_hz)
    nav.reset(start, 0.0)

    n_steps = sim.clock.n_steps(duration)
    n_rows = n_steps // sim.clock.lidar_every + 1
    floats = np.zeros((n_rows, len(_FLOAT_COLUMNS)))
    ints = np.zeros((n_rows, len(_INT_COLUMNS)), dtype=np.int64)
    bools = np.zeros((n_rows, len(_BOOL_COLUMNS)), dtype=bool)
    strs = np.empty((n_rows, len(_STR_COLUMNS)), dtype=object)
    ranges = np.zeros((n_rows, cfg.lidar.n_logged), dtype=np.float32)
    labels: list[tuple[str, ...]] = []
    wl, wr = (int(i) for i in h.wheel_qvel)

    row = 0
    cmd = (0.0, 0.0)
    stuck_ref, stuck_t = start[:2].copy(), 0.0
    end_reason = "time_limit"
    for tick in sim.clock.ticks(n_steps):
        sim.advance(tick)
        if not (tick.lidar or tick.control):
            continue
        t = sim.time
        odom = sim.odometry.pose
        tf = fault.odometry(odom, t)
        if tick.lidar:
            raw = sim.lidar.scan(sim.data, rngs["lidar"])
            scan = fault.scan(raw, sim.lidar.angles, t)
            est = amcl.update(tf, scan)
        map_pose = amcl.map_pose(tf)
        if tick.control:
            cmd = nav.step(map_pose, t)
            sim.drive.command(*cmd)
        if not tick.lidar:
            continue
        gt = sim.ground_truth()
        lab = fault.label(t)
        collision = sim.touches_world()
        acc, gyro = sim.imu.read(sim.data, rngs["imu"])
        st = est.stats
        goal = nav.goal
        qvel = sim.data.qvel
        floats[row] = (
            t, *gt, *odom, *tf, *est.pose,
            st.cov_xx, st.cov_xy, st.cov_yy, st.cov_yaw, est.cov_trace,
            *map_pose, *st.mean, *st.std, est.n_eff,
            *cmd, *sim.drive.target, qvel[wl], qvel[wr],
            *acc, gyro[2], lab.magnitude, *goal,
        )  # fmt: skip
        ints[row] = (
            est.particle_count,
            st.n_clusters,
            nav.status.goal_index,
            nav.status.goals_reached,
        )
        bools[row] = (est.updated, lab.label != NORMAL, collision)
        strs[row] = (lab.label, nav.status.mode)
        ranges[row] = sim.lidar.downsample(scan)
        labels.append(lab.labels)
        row += 1
        if collision and cfg.episode.stop_on_collision:
            end_reason = "collision"
            break
        if math.dist(gt[:2], stuck_ref) > cfg.navigation.progress_distance:
            stuck_ref, stuck_t = gt[:2].copy(), t
        elif t - stuck_t > cfg.episode.stuck_time:
            end_reason = "stuck"
            break

    columns: dict[str, np.ndarray] = {}
    for block, names in (
        (floats, _FLOAT_COLUMNS),
        (ints, _INT_COLUMNS),
        (bools, _BOOL_COLUMNS),
        (strs, _STR_COLUMNS),
    ):
        columns.update({name: block[:row, i].copy() for i, name in enumerate(names)})
    columns["ranges"] = ranges[:row]
    return EpisodeResult(
        columns=columns,
        labels=labels,
        end_reason=end_reason,
        goals=goals,
        goals_reached=nav.status.goals_reached,
        goals_abandoned=nav.status.goals_abandoned,
        seed=seed,
    )
