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

from fdd.config.scenario import ScenarioConfig
from fdd.faults.base import NORMAL, FaultModel, NoFault
from fdd.faults.catalog import fault_specs
from fdd.faults.injector import ScenarioFaults
from fdd.faults.registry import FaultContext
from fdd.localization.amcl import Amcl
from fdd.navigation.costmap import inflate
from fdd.navigation.navigator import Navigator, sample_goals
from fdd.navigation.planner import Planner
from fdd.navigation.safety import CollisionMonitor
from fdd.recorder import Recorder
from fdd.rep117 import after_faults
from fdd.seeding import run_streams
from fdd.sim.people import Walkers
from fdd.sim.robot import OdometryErrors, laser_pose
from fdd.sim.simulator import Simulator
from fdd.sim.world import World


def fault_model(scenario: ScenarioConfig | None, rng, ctx: FaultContext) -> FaultModel:
    """The run's fault model: the scenario's faults, or none."""
    if scenario is None or not scenario.faults:
        return NoFault()
    return ScenarioFaults(scenario.faults, rng, ctx)


def initial_estimate(start: np.ndarray, cfg, rng: np.random.Generator) -> np.ndarray:
    """The pose AMCL starts from: the true start (the paper's), or one drawn within
    ``initial_cov`` of it, as a user's "2D pose estimate" click is (``amcl.initial_pose``)."""
    if cfg.initial_pose == "true":
        return start
    return start + rng.normal(size=3) * np.sqrt(np.asarray(cfg.initial_cov))


def _pose(prefix: str, pose) -> dict[str, float]:
    x, y, yaw = pose
    return {f"{prefix}_x": x, f"{prefix}_y": y, f"{prefix}_yaw": yaw}


@dataclass(frozen=True)
class EpisodeResult:
    columns: dict[str, np.ndarray]  # by schema name, one row per LiDAR scan; ``ranges`` is
    # (n, n_logged) and ``labels`` holds per row the tuple of every active class
    faults: list[dict]  # per fault: type, class, magnitude and ON phases (FaultModel.episodes)
    end_reason: str  # time_limit, stuck (no real progress for episode.stuck_time) or collision
    goals: np.ndarray  # (n_goals, 2) m, map frame
    goals_reached: int
    goals_abandoned: int
    seed: int
    people: int  # people walking in the room during the run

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
    errors = OdometryErrors.draw(cfg.odometry, cfg.robot.max_wheel_speed, rngs["odometry"])
    sim = Simulator(world, errors, rngs["odometry"])
    ctx = FaultContext(cfg.lidar.r_inf, sim.handles.wheel_separation, fault_specs(cfg))
    fault = fault_model(scenario, rngs["faults"], ctx)
    sim.reset()
    sim.lidar.reset(rngs["lidar_bias"])
    sim.imu.reset(rngs["imu_bias"])
    h = sim.handles
    laser = laser_pose(world.model, h)
    amcl = Amcl.for_map(
        cfg.amcl,
        world.grid,
        laser,
        sim.lidar.angles,
        cfg.lidar.range_min,
        cfg.lidar.range_max,
        rngs["amcl"],
    )
    # Nobody reads the other raw beams: no need to cast (ideal) or model (stretch) them.
    sim.lidar.read_only(np.union1d(sim.lidar.logged, amcl.beams))
    start = np.asarray(world.layout.start_pose, dtype=float)
    amcl.initialize(initial_estimate(start, cfg.amcl, rngs["amcl_init"]))
    monitor = None
    if cfg.safety.enabled:
        monitor = CollisionMonitor(cfg.safety, laser, sim.lidar.logged_angles,
                                   cfg.lidar.r_inf, cfg.robot.max_wheel_speed)  # fmt: skip
    people = None
    if cfg.room.people is not None:
        people = Walkers(cfg.room.people, world.grid, world.ray_model, rngs["people"], start[:2])
    scan_dt = 1.0 / cfg.rates.lidar_hz
    planner = Planner(inflate(world.grid, cfg.navigation), cfg.navigation)
    goals = sample_goals(planner, start[:2], cfg.navigation, rngs["goals"])
    nav = Navigator(planner, goals, cfg.navigation, cfg.rates.control_hz)
    nav.reset(start, 0.0)

    n_steps = sim.clock.n_steps(duration)
    per_row = cfg.rates.scans_per_row  # a faster laser: every scan to AMCL, every k-th logged
    rec = Recorder(n_steps // sim.clock.lidar_every // per_row + 1)
    wl, wr = (int(i) for i in h.wheel_qvel)
    scans = 0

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
            if people is not None:
                people.step(scan_dt, sim.ground_truth()[:2], sim.lidar.ray_data)
            raw = sim.lidar.scan(sim.data, rngs["lidar"])
            scan = fault.scan(raw, sim.lidar.angles, t)
            est = amcl.update(tf, scan)
            seen = sim.lidar.logged_scan(scan)
            if monitor is not None:  # the logged beams: the scan a robot's monitor would get
                monitor.observe(seen)
        map_pose = amcl.map_pose(tf)
        if tick.control:
            cmd = nav.step(map_pose, t)
            if monitor is not None:
                cmd = monitor.filter(*cmd)
            sim.drive.command(*cmd)
        if not tick.lidar:
            continue
        scans += 1
        if (scans - 1) % per_row:
            continue
        gt = sim.ground_truth()
        lab = fault.label(t)
        collision = sim.touches_world()
        acc, gyro = fault.imu(*sim.imu.read(sim.data, rngs["imu"]), t)
        st = est.stats
        goal = nav.goal
        qvel = sim.data.qvel
        rec.append(
            t=t, **_pose("gt", gt), **_pose("odom", odom), **_pose("tf", tf),
            **_pose("amcl", est.pose), amcl_cov_xx=st.cov_xx, amcl_cov_xy=st.cov_xy,
            amcl_cov_yy=st.cov_yy, amcl_cov_yaw=st.cov_yaw, amcl_cov_trace=est.cov_trace,
            **_pose("map", map_pose), **_pose("particle_mean", st.mean),
            **_pose("particle_std", st.std), n_eff=est.n_eff,
            cmd_v=cmd[0], cmd_w=cmd[1], cmd_wheel_left=sim.drive.target[0],
            cmd_wheel_right=sim.drive.target[1], wheel_rate_left=qvel[wl],
            wheel_rate_right=qvel[wr], imu_acc_x=acc[0], imu_acc_y=acc[1], imu_acc_z=acc[2],
            imu_gyro_z=gyro[2], fault_magnitude=lab.magnitude, goal_x=goal[0], goal_y=goal[1],
            particle_count=est.particle_count, n_clusters=st.n_clusters,
            goal_index=nav.status.goal_index, goals_reached=nav.status.goals_reached,
            amcl_updated=est.updated, fault_active=lab.label != NORMAL, collision=collision,
            label=lab.label, nav_state=nav.status.mode, labels=lab.labels,
            ranges=seen.astype(np.float32),
            range_code=after_faults(sim.lidar.logged_codes(), seen, cfg.lidar.r_inf),
        )  # fmt: skip
        if collision and cfg.episode.stop_on_collision:
            end_reason = "collision"
            break
        if math.dist(gt[:2], stuck_ref) > cfg.navigation.progress_distance:
            stuck_ref, stuck_t = gt[:2].copy(), t
        elif t - stuck_t > cfg.episode.stuck_time:
            end_reason = "stuck"
            break

    return EpisodeResult(
        columns=rec.columns(),
        faults=fault.episodes(sim.time),
        end_reason=end_reason,
        goals=goals,
        goals_reached=nav.status.goals_reached,
        goals_abandoned=nav.status.goals_abandoned,
        seed=seed,
        people=0 if people is None else people.count,
    )
