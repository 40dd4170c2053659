"""Matplotlib figures (Agg backend, imported lazily so the CLI starts fast)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fdd.atomic import atomic_path
from fdd.episode import EpisodeResult
from fdd.se2 import compose, compose_many
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.robot import RobotHandles, laser_pose
from fdd.sim.world import World


def plot_episode(world: World, result: EpisodeResult, path: Path, scenario: str = "") -> Path:
    """Room, goals, ground-truth / odometry / AMCL paths, unmapped clutter and the last
    logged scan, as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cfg = world.config
    c = result.columns
    grid = world.grid
    h, w = grid.shape
    extent = (
        grid.origin[0],
        grid.origin[0] + w * grid.resolution,
        grid.origin[1],
        grid.origin[1] + h * grid.resolution,
    )
    fig, ax = plt.subplots(figsize=(6.6, 8.0), dpi=110)
    ax.imshow(grid.occupied, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.4)
    ax.plot(c["gt_x"], c["gt_y"], color="tab:blue", lw=1.6, label="ground truth")
    odom_poses = np.column_stack([c["odom_x"], c["odom_y"], c["odom_yaw"]])
    odom = compose_many(world.layout.start_pose, odom_poses)  # the odom frame is the start pose
    ax.plot(odom[:, 0], odom[:, 1], color="tab:orange", lw=1.0, ls="--", label="wheel odometry")
    ax.plot(c["map_x"], c["map_y"], color="tab:purple", lw=1.2, ls=":", label="AMCL map pose")
    for i, (gx, gy) in enumerate(result.goals):
        ax.plot(gx, gy, marker="*", ms=14, color="gold", mec="k", label="goals" if i == 0 else None)
        ax.annotate(str(i + 1), (gx, gy), xytext=(6, 6), textcoords="offset points", fontsize=8)
    laser = compose(
        (c["gt_x"][-1], c["gt_y"][-1], c["gt_yaw"][-1]),
        laser_pose(world.model, RobotHandles.from_model(world.model)),
    )
    angles = beam_angles(cfg.lidar.n_beams)[logged_indices(cfg.lidar.n_beams, cfg.lidar.n_logged)]
    ranges = c["ranges"][-1].astype(float)
    valid = ranges <= cfg.lidar.range_max
    bearing = laser[2] + angles[valid]
    ax.scatter(
        laser[0] + ranges[valid] * np.cos(bearing),
        laser[1] + ranges[valid] * np.sin(bearing),
        s=2,
        color="tab:red",
        label=f"last scan ({cfg.lidar.n_logged} logged beams)",
    )
    for i, shape in enumerate(world.layout.clutter):  # in the room, not in the map
        label = "unmapped clutter" if i == 0 else None
        ax.add_patch(plt.Circle(shape.center, shape.bounding_radius, fill=False, lw=1,
                                color="tab:green", label=label))  # fmt: skip
    ax.plot(c["gt_x"][0], c["gt_y"][0], "o", color="tab:green", label="start")
    x, y, yaw = c["gt_x"][-1], c["gt_y"][-1], c["gt_yaw"][-1]
    ax.arrow(x, y, 0.3 * np.cos(yaw), 0.3 * np.sin(yaw), width=0.03, color="k")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    prefix = f"{scenario}: " if scenario else ""
    ax.set_title(
        f"{prefix}{c['t'][-1]:.0f} s run, seed {result.seed}, {result.goals_reached} goals reached"
    )
    ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return Path(path)


def preview_run(
    out: Path,
    *,
    fault: str,
    duration: float,
    seed: int,
    layout_seed: int | None,
    sim_config: Path | None,
    profile: str = "ideal",
) -> str:
    """``fdd preview``: one navigated episode of scenario ``fault``, plotted to ``out``;
    returns a one-line summary of the run."""
    import math

    from fdd.config.randomise import draw_world
    from fdd.config.scenario import load_scenario
    from fdd.config.sim import load_sim_config
    from fdd.episode import run_episode
    from fdd.sim.world import make_world

    scenario = load_scenario(fault)
    sim = draw_world(load_sim_config(sim_config, profile=profile), seed)
    world = make_world(sim, layout_seed)
    result = run_episode(world, duration, seed, scenario)
    plot_episode(world, result, out, scenario.name)
    c = result.columns
    err_m = math.dist((c["map_x"][-1], c["map_y"][-1]), (c["gt_x"][-1], c["gt_y"][-1]))
    return (
        f"simulated {c['t'][-1]:.1f} s of {scenario.name}: {result.goals_reached} goals "
        f"reached, {result.goals_abandoned} abandoned, {int(c['collision'].sum())} scans in "
        f"contact, final AMCL error {err_m:.3f} m; end: {result.end_reason}"
    )
