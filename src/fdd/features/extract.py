"""Run files -> one row per window with every feature of the pool (``fdd features``).

Runs are processed one per worker (memory stays at one run's windows per process), and the
windows of a run never mix with another's. Ground truth (``gt_*``), the fault-free wheel
odometry (``odom_*``: on the robot only the published TF exists, so using it would leak the
ACC_Fault label), the navigator's goals and the label columns are never feature inputs.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from fdd.atomic import atomic_path
from fdd.dataset.store import read_metadata, read_run
from fdd.errors import DataContractError
from fdd.features.base import Batch
from fdd.features.registry import compute, load_all
from fdd.features.windows import make_windows

SIGNALS = (
    "t tf_x tf_y tf_yaw amcl_x amcl_y amcl_yaw amcl_cov_xy amcl_cov_trace map_x map_y "
    "particle_count particle_mean_x particle_mean_y particle_mean_yaw particle_std_x "
    "particle_std_y particle_std_yaw n_eff n_clusters amcl_updated cmd_v cmd_w cmd_wheel_left "
    "cmd_wheel_right wheel_rate_left wheel_rate_right imu_acc_x imu_acc_y imu_acc_z imu_gyro_z "
    "amcl_cov_xx amcl_cov_yy map_yaw"
).split()
META = ("run_id", "scenario", "label", "t_start", "t_end", "fault_fraction", "window_start")


def run_windows(path: Path, *, size: int = 60, stride: int = 30, policy: str = "pure") -> dict:
    """Feature columns (and window metadata) of one run file."""
    table = read_run(path)
    meta = read_metadata(path)
    sim = json.loads(meta["sim_config"])
    cols = {name: table.column(name).to_numpy() for name in SIGNALS}
    cols["nav_recovery"] = np.isin(table.column("nav_state").to_numpy(), ["spin", "backup"])
    labels = np.asarray(table.column("label").to_pylist(), dtype=object)
    ws = make_windows(
        cols["t"],
        labels,
        table.column("fault_active").to_numpy(),
        size=size,
        stride=stride,
        policy=policy,
    )
    out = {
        "run_id": np.full(len(ws.start), meta["run_id"], dtype=object),
        "scenario": np.full(len(ws.start), meta["scenario"], dtype=object),
        "label": ws.label,
        "t_start": cols["t"][ws.start],
        "t_end": cols["t"][ws.start + size - 1],
        "fault_fraction": ws.fault_fraction,
        "window_start": ws.start,
    }
    if len(ws.start) == 0:
        return out | {name: np.zeros(0) for name in load_all()}
    ranges = table.column("ranges").combine_chunks()
    scans = ranges.values.to_numpy().reshape(len(table), -1)
    batch = Batch(cols, scans, ws.rows(size), sim["room"]["start_pose"], sim["lidar"]["range_max"])
    return out | compute(batch)


def _one(args) -> dict:
    path, size, stride, policy = args
    return run_windows(path, size=size, stride=stride, policy=policy)


def extract_features(
    data: Path,
    out: Path,
    *,
    size: int = 60,
    stride: int = 30,
    policy: str = "pure",
    workers: int | None = None,
    on_run: Callable[[int, int], None] | None = None,
) -> pa.Table:
    """Features of every run file under ``data``, written atomically to ``out``."""
    files = sorted(Path(data).glob("scenario=*/*.parquet"))
    if not files:
        raise DataContractError(f"{data}: no run files (scenario=*/*.parquet); run fdd simulate")
    workers = max(1, min(workers or os.cpu_count() or 1, len(files)))
    jobs = [(p, size, stride, policy) for p in files]
    parts = []
    if workers == 1:
        results = map(_one, jobs)
    else:
        import multiprocessing as mp

        pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))
        results = pool.map(_one, jobs)
    for k, part in enumerate(results, 1):
        parts.append(part)
        if on_run:
            on_run(k, len(files))
    if workers > 1:
        pool.shutdown()
    names = list(parts[0])
    table = pa.table({n: np.concatenate([p[n] for p in parts]) for n in names})
    window = {"size": size, "stride": stride, "policy": policy}
    table = table.replace_schema_metadata({"fdd.window": json.dumps(window, sort_keys=True)})
    with atomic_path(out) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    return table
