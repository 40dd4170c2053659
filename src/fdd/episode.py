"""One run: the closed loop of physics, sensors, faults, AMCL and navigation.

``sim/`` answers "what is the state"; this module decides what happens next and records one
row per LiDAR scan (DESIGN section 5). Faults enter in exactly one place: a ``FaultModel``
transforms the raw scan before AMCL sees it and the published odom -> base_link before AMCL
and the navigator use it, and labels every sample.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from fdd.localization.amcl import Amcl
from fdd.navigation.costmap import inflate
from fdd.navigation.navigator import Navigator, sample_goals
from fdd.navigation.planner import Planner
from fdd.seeding import run_streams
from fdd.sim.robot import yaw_from_quat
from fdd.sim.simulator import Simulator
from fdd.sim.world import World

NORMAL = "Normal"
END_REASONS = ("time_limit", "stuck", "collision")


@dataclass(frozen=True)
class SampleLabel:
    label: str  # the class of the sample
    labels: tuple[str, ...]  # every class active at the sample (empty when Normal)
    magnitude: float  # the active fault's magnitude in its own unit, 0 when Normal


class FaultModel(Protocol):
    """What the episode asks of a fault: transform scans and odometry, and label samples."""

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray: ...

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray: ...

    def label(self, t: float) -> SampleLabel: ...


class NoFault:
    """The Normal class: sensors and odometry pass through unchanged."""

    def __init__(self, rng: np.random.Generator | None = None):
        self._label = SampleLabel(NORMAL, (), 0.0)

    def scan(self, ranges: np.ndarray, angles: np.ndarray, t: float) -> np.ndarray:
        return ranges

    def odometry(self, pose: np.ndarray, t: float) -> np.ndarray:
        return pose

    def label(self, t: float) -> SampleLabel:
        return self._label


FaultFactory = Callable[[np.random.Generator], FaultModel]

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
    end_reason: str
    goals: np.ndarray  # (n_goals, 2) m, map frame
    goals_reached: int
    goals_abandoned: int
    seed: int

    @property
    def n_rows(self) -> int:
        return len(self.columns["t"])


def run_episode(
    world: World, duration: float, seed: int, make_fault: FaultFactory = NoFault
) -> EpisodeResult:
    """Simulate ``duration`` s from the layout's start pose; every random draw follows ``seed``."""
    cfg = world.config
    rngs = run_streams(seed)
    fault = make_fault(rngs["faults"])
    sim = Simulator(world)
    sim.reset()
    h = sim.handles
    laser = (
        float(world.model.site_pos[h.lidar_site][0]),
        float(world.model.site_pos[h.lidar_site][1]),
        yaw_from_quat(world.model.site_quat[h.lidar_site]),
    )
    amcl = Amcl.for_map(
        cfg.amcl,
        world.grid,
        laser,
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
    cols: dict[str, np.ndarray] = {c: np.zeros(n_rows) for c in _FLOAT_COLUMNS}
    cols.update({c: np.zeros(n_rows, dtype=np.int64) for c in _INT_COLUMNS})
    cols.update({c: np.zeros(n_rows, dtype=bool) for c in _BOOL_COLUMNS})
    cols.update({c: np.empty(n_rows, dtype=object) for c in _STR_COLUMNS})
    cols["ranges"] = np.zeros((n_rows, cfg.lidar.n_logged), dtype=np.float32)
    labels: list[tuple[str, ...]] = []

    row = 0
    cmd = (0.0, 0.0)
    tf = np.zeros(3)
    stuck_ref, stuck_t = start[:2].copy(), 0.0
    end_reason = "time_limit"
    for tick in sim.clock.ticks(n_steps):
        sim.advance(tick)
        t = sim.time
        tf = fault.odometry(sim.odometry.pose.copy(), t)
        if tick.lidar:
            raw = sim.lidar.scan(sim.data, rngs["lidar"])
            scan = fault.scan(raw, sim.lidar.angles, t)
            est = amcl.update(tf, scan)
        if tick.control:
            cmd = nav.step(amcl.map_pose(tf), t)
            sim.drive.command(*cmd)
        if not tick.lidar:
            continue
        gt = sim.ground_truth()
        lab = fault.label(t)
        collision = sim.touches_world()
        acc, gyro = sim.imu.read(sim.data, rngs["imu"])
        map_pose = amcl.map_pose(tf)
        st = est.stats
        values = {
            "t": t,
            "gt_x": gt[0],
            "gt_y": gt[1],
            "gt_yaw": gt[2],
            "odom_x": sim.odometry.pose[0],
            "odom_y": sim.odometry.pose[1],
            "odom_yaw": sim.odometry.pose[2],
            "tf_x": tf[0],
            "tf_y": tf[1],
            "tf_yaw": tf[2],
            "amcl_x": est.pose[0],
            "amcl_y": est.pose[1],
            "amcl_yaw": est.pose[2],
            "amcl_cov_xx": st.cov_xx,
            "amcl_cov_xy": st.cov_xy,
            "amcl_cov_yy": st.cov_yy,
            "amcl_cov_yaw": st.cov_yaw,
            "amcl_cov_trace": est.cov_trace,
            "map_x": map_pose[0],
            "map_y": map_pose[1],
            "map_yaw": map_pose[2],
            "particle_mean_x": st.mean[0],
            "particle_mean_y": st.mean[1],
            "particle_mean_yaw": st.mean[2],
            "particle_std_x": st.std[0],
            "particle_std_y": st.std[1],
            "particle_std_yaw": st.std[2],
            "n_eff": est.n_eff,
            "cmd_v": cmd[0],
            "cmd_w": cmd[1],
            "cmd_wheel_left": sim.drive.target[0],
            "cmd_wheel_right": sim.drive.target[1],
            "wheel_rate_left": sim.data.qvel[h.wheel_qvel[0]],
            "wheel_rate_right": sim.data.qvel[h.wheel_qvel[1]],
            "imu_acc_x": acc[0],
            "imu_acc_y": acc[1],
            "imu_acc_z": acc[2],
            "imu_gyro_z": gyro[2],
            "fault_magnitude": lab.magnitude,
            "goal_x": nav.goal[0],
            "goal_y": nav.goal[1],
            "particle_count": est.particle_count,
            "n_clusters": st.n_clusters,
            "goal_index": nav.status.goal_index,
            "goals_reached": nav.status.goals_reached,
            "amcl_updated": est.updated,
            "fault_active": lab.label != NORMAL,
            "collision": collision,
            "label": lab.label,
            "nav_state": nav.status.mode,
        }
        for name, value in values.items():
            cols[name][row] = value
        cols["ranges"][row] = sim.lidar.downsample(scan)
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

    return EpisodeResult(
        columns={k: v[:row] for k, v in cols.items()},
        labels=labels,
        end_reason=end_reason,
        goals=goals,
        goals_reached=nav.status.goals_reached,
        goals_abandoned=nav.status.goals_abandoned,
        seed=seed,
    )
