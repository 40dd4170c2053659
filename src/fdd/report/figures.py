"""Matplotlib figures (Agg backend, imported lazily so the CLI starts fast)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fdd.atomic import atomic_path
from fdd.preview import DriveTrace
from fdd.se2 import compose_many
from fdd.sim.world import World


def plot_drive(world: World, trace: DriveTrace, path: Path, title: str = "") -> Path:
    """Room, ground-truth and odometry paths and the last LiDAR scan, written atomically as PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    grid = world.grid
    h, w = grid.shape
    extent = (
        grid.origin[0],
        grid.origin[0] + w * grid.resolution,
        grid.origin[1],
        grid.origin[1] + h * grid.resolution,
    )
    fig, ax = plt.subplots(figsize=(6.4, 8.0), dpi=110)
    ax.imshow(grid.occupied, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.4)
    gt = trace.ground_truth
    ax.plot(gt[:, 0], gt[:, 1], color="tab:blue", lw=1.4, label="ground truth")
    od = compose_many(world.layout.start_pose, trace.odometry)  # odom frame = start pose
    ax.plot(od[:, 0], od[:, 1], color="tab:orange", lw=1.0, ls="--", label="wheel odometry")
    valid = trace.scan <= world.config.lidar.range_max
    bearing = trace.scan_yaw + trace.angles[valid]
    ends = trace.scan_origin[:2] + trace.scan[valid, None] * np.column_stack(
        [np.cos(bearing), np.sin(bearing)]
    )
    ax.scatter(ends[:, 0], ends[:, 1], s=1.5, color="tab:red", label="last scan (2000 beams)")
    ax.plot(*gt[0, :2], "o", color="tab:green", label="start")
    x, y, yaw = gt[-1]
    ax.arrow(x, y, 0.3 * np.cos(yaw), 0.3 * np.sin(yaw), width=0.03, color="k", label="robot")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title or f"{trace.t[-1]:.0f} s drive")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return Path(path)
