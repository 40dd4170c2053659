"""AMCL update cost: one full update (motion, likelihood field, KLD resampling, clusters)."""

from __future__ import annotations

import time

import mujoco
import numpy as np

from fdd.config.sim import load_sim_config
from fdd.localization.amcl import Amcl
from fdd.sim.lidar import Lidar, beam_angles
from fdd.sim.robot import RobotHandles, laser_pose, place_robot
from fdd.sim.world import make_world

N_UPDATES = 200
N_BEAMS = 350  # nav2's step rule keeps 70 of 350 beams at max_beams 60


def _time_updates(world, cfg, n_particles: int) -> tuple[float, int]:
    m, d = world.model, mujoco.MjData(world.model)
    h = RobotHandles.from_model(m)
    place_robot(m, d, h, cfg.room.start_pose)
    scan2000 = Lidar(world, h, cfg.lidar).scan(d)
    scan = scan2000[np.floor(np.linspace(0, cfg.lidar.n_beams - 1, N_BEAMS)).astype(int)]
    amcl_cfg = cfg.amcl.model_copy(
        update={"min_particles": n_particles, "max_particles": n_particles}
    )
    amcl = Amcl.for_map(
        amcl_cfg,
        world.grid,
        laser_pose(m, h),
        beam_angles(N_BEAMS),
        cfg.lidar.range_min,
        cfg.lidar.range_max,
        np.random.default_rng(0),
    )
    amcl.initialize(cfg.room.start_pose)
    best = np.inf
    for k in range(1, N_UPDATES + 1):
        odom = (0.0, 0.0, 0.21 * (k % 2))  # alternate past the yaw gate: every call updates
        t0 = time.perf_counter()
        est = amcl.update(odom, scan)
        best = min(best, time.perf_counter() - t0)
        assert est.updated
    return best, len(amcl.beams)


def run(machine: str) -> str:
    cfg = load_sim_config()
    world = make_world(cfg)
    rows = []
    for n in (500, 2000):
        seconds, beams = _time_updates(world, cfg, n)
        rows.append(f"| {n} x {beams} | {seconds * 1e3:.2f} ms |")
    table = "\n".join(rows)
    return f"""## AMCL update (`python benchmarks/run.py amcl`)

Best of {N_UPDATES} consecutive updates, each past the update gate (motion model, likelihood
field, KLD resampling, clusters and statistics), particle count pinned; {machine}.
Target (DESIGN section 7): <= 3 ms at 2000 particles x 70 beams.

| particles x beams | time per update |
|---|---|
{table}
"""
