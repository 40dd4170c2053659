"""Simulation speed on one core: scans, physics, physics + scans, and the whole closed loop,
under the ideal profile and, side by side, the stretch profile (docs/realism.md)."""

from __future__ import annotations

import time

import mujoco
import numpy as np

from fdd.config.sim import load_sim_config
from fdd.episode import run_episode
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


def _amcl_beams(world) -> np.ndarray:
    from fdd.localization.amcl import beam_subset

    cfg = world.config
    return beam_subset(cfg.lidar.n_beams, cfg.amcl.max_beams)


def _breakdown(world) -> str:
    """Where one closed-loop run spends its time, by cProfile's cumulative time per part."""
    profile = world.config.profile
    import cProfile
    import pstats

    profiler = cProfile.Profile()
    profiler.runcall(run_episode, world, SIM_SECONDS, 0)
    stats = pstats.Stats(profiler).stats
    parts = {
        "mj_multiRay": "mj_multiRay",
        "mj_step": "mj_step",
        "AMCL update": "update' of amcl",
        "navigator step": "step' of navigator",
        "odometry update": "update' of robot",
        "LiDAR models (stretch)": "_realistic_scan' of lidar",
        "collision monitor (stretch)": "filter' of safety",
        "people (stretch)": "step' of people",
    }
    cumulative = {}
    for (file, _, name), (_, _, _, ct, _) in stats.items():
        key = f"{name}' of {file.rsplit('/', 1)[-1].removesuffix('.py')}"
        for label, pattern in parts.items():
            if pattern in key or pattern == name:
                cumulative[label] = cumulative.get(label, 0.0) + ct
    total = sum(ct for (_, _, name), (_, _, _, ct, _) in stats.items() if name == "run_episode")
    seconds = {label: cumulative.get(label, 0.0) for label in parts}
    rows = "\n".join(
        f"| {k} | {v:.2f} s | {v / total:.0%} |" for k, v in seconds.items() if v or "(" not in k
    )
    return f"""Where a closed-loop run's time goes, {profile} profile (one {SIM_SECONDS:.0f} s run
under cProfile, which inflates the Python parts; total {total:.2f} s):

| part | cumulative | share |
|---|---|---|
{rows}
"""


def run(machine: str) -> str:
    world = make_world(load_sim_config())
    sim = Simulator(world)
    sim.reset()
    n_scans = 2000
    scan_s = _best(lambda: [sim.lidar.scan(sim.data) for _ in range(n_scans)]) / n_scans
    physics_s = _best(lambda: _physics_and_scans(world, with_scans=False))
    combined_s = _best(lambda: _physics_and_scans(world, with_scans=True))
    episode_s = _best(lambda: run_episode(world, SIM_SECONDS, 0))
    stretch = make_world(load_sim_config(profile="stretch"))
    st = Simulator(stretch)
    st.reset()
    st.lidar.reset(np.random.default_rng(0))
    rng = np.random.default_rng(1)
    stretch_scan_s = _best(lambda: [st.lidar.scan(st.data, rng) for _ in range(n_scans)])
    stretch_scan_s /= n_scans
    stretch_s = _best(lambda: run_episode(stretch, SIM_SECONDS, 0))
    rows = [
        (
            "ideal profile: one 2000-beam scan (`mj_multiRay` into the 7-geom ray model)",
            f"{scan_s * 1e3:.3f} ms",
            "",
        ),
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
            "ideal profile: closed loop (`run_episode`: + 50 Hz odometry, AMCL, 20 Hz navigator, "
            "logging)",
            f"{episode_s:.2f} s wall",
            f"**{SIM_SECONDS / episode_s:.0f}x**",
        ),
        (
            "stretch profile: one scan, every beam modelled (docs/realism.md; a run models "
            f"only the {len(np.union1d(st.lidar.logged, _amcl_beams(stretch)))} beams it "
            f"reads), {stretch.ray_model.ngeom}-geom ray model",
            f"{stretch_scan_s * 1e3:.3f} ms",
            "",
        ),
        (
            "stretch profile: closed loop (+ collision monitor, people, odometry and IMU errors)",
            f"{stretch_s:.2f} s wall",
            f"**{SIM_SECONDS / stretch_s:.0f}x** ({episode_s / stretch_s:.0%} of ideal's)",
        ),
    ]
    table = "\n".join(f"| {a} | {b} | {c} |" for a, b, c in rows)
    return f"""## Simulation: physics and LiDAR (`python benchmarks/run.py sim`)

One process, `OMP_NUM_THREADS=1`, best of {REPEATS}; {machine}. Targets (DESIGN section 7):
the whole closed loop >= 200x real time per core under ideal, and the stretch profile's
>= 80 % of ideal's (issue 30). Timings on this
shared virtual machine vary by up to 30 % between runs of the same command.

| what | time | real-time factor |
|---|---|---|
{table}

{_breakdown(world)}
{_breakdown(stretch)}"""
