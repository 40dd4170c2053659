"""Physics and LiDAR speed on one core: scan cost, physics alone, physics + 10 Hz scans."""

from __future__ import annotations

import time

import mujoco
import numpy as np

from fdd.config import load_sim_config
from fdd.preview import drive_preview
from fdd.sim.simulator import Simulator
from fdd.sim.world import make_world

SIM_SECONDS = 250.0  # one paper-length run
REPEATS = 3


def _best(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _physics_and_scans(world, with_scans: bool) -> None:
    """Drive a fixed arc: physics stepped to each 10 Hz tick, a 2000-beam scan at each."""
    sim = Simulator(world)
    sim.reset()
    rng = np.random.default_rng(0)
    sim.drive.command(0.15, 0.3)
    every = sim.clock.lidar_every
    for _ in range(sim.clock.n_steps(SIM_SECONDS) // every):
        sim.drive.apply(sim.data, every * sim.clock.dt)
        mujoco.mj_step(sim.model, sim.data, every)
        if with_scans:
            sim.lidar.scan(sim.data, rng)


def run(machine: str) -> str:
    world = make_world(load_sim_config())
    sim = Simulator(world)
    sim.reset()
    n_scans = 2000
    scan_s = _best(lambda: [sim.lidar.scan(sim.data) for _ in range(n_scans)]) / n_scans
    physics_s = _best(lambda: _physics_and_scans(world, with_scans=False))
    combined_s = _best(lambda: _physics_and_scans(world, with_scans=True))
    preview_s = _best(lambda: drive_preview(world, SIM_SECONDS, 0))
    rows = [
        ("one 2000-beam scan (`mj_multiRay`, ray model of 7 geoms)", f"{scan_s * 1e3:.3f} ms", ""),
        (
            f"physics alone, {SIM_SECONDS:.0f} s at dt {world.model.opt.timestep} s",
            f"{physics_s:.2f} s wall",
            f"{SIM_SECONDS / physics_s:.0f}x",
        ),
        (
            "physics + 10 Hz 2000-beam scans",
            f"{combined_s:.2f} s wall",
            f"**{SIM_SECONDS / combined_s:.0f}x**",
        ),
        (
            "`fdd preview` loop (+ 50 Hz encoders, odometry, 20 Hz wander control)",
            f"{preview_s:.2f} s wall",
            f"{SIM_SECONDS / preview_s:.0f}x",
        ),
    ]
    table = "\n".join(f"| {a} | {b} | {c} |" for a, b, c in rows)
    return f"""## Simulation: physics and LiDAR (`python benchmarks/run.py sim`)

One process, `OMP_NUM_THREADS=1`, best of {REPEATS}; {machine}. Target (DESIGN section 7):
physics + ray casting about 200x real time per core.

| what | time | real-time factor |
|---|---|---|
{table}
"""
