"""Run files -> one row per window with every feature of the pool (``fdd features``).

Runs are processed one per worker (memory stays at one run's windows per process), and the
windows of a run never mix with another's. Features read only the schema's ``input`` columns
(role ``input`` in ``fdd.dataset.schema``: the numeric ``SIGNALS`` and ``nav_state``,
reduced to ``nav_recovery``): never ground truth, the fault-free wheel odometry
(on the robot only the published TF exists, so using it would leak the ACC_Fault label), the
navigator's goals or the labels.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pyarrow as pa

from fdd.cluster import map_unordered
from fdd.config.features import WindowConfig
from fdd.config.sim import SimConfig
from fdd.dataset.schema import SIGNALS, RunMetadata, canonical_json
from fdd.dataset.store import read_metadata, read_run, run_files
from fdd.errors import ConfigError, DataContractError
from fdd.features.base import Batch
from fdd.features.pool import compute, pool
from fdd.features.scan_map import ScanMap
from fdd.features.table import (
    META,
    FeatureTable,
    read_header,
    read_table,
    write_table,
    written_by_fdd,
)
from fdd.features.windows import make_windows, scheduled_labels
from fdd.provenance import provenance
from fdd.sim.layout import make_layout
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.occupancy import OccupancyGrid, grid_from_record, rasterize
from fdd.sim.robot import mounted_laser
from fdd.threads import default_workers, one_thread_per_child

RECOVERY_MODES = ("spin", "backup")  # navigator modes that count as a recovery
# The columns extraction reads from a run file: the inputs, and the labels for the windows'.
READ = (*SIGNALS, "nav_state", "ranges", "label", "fault_active")


def signals_of(table: pa.Table) -> dict[str, np.ndarray]:
    """The feature inputs of a run's rows, by name: the numeric signals, and ``nav_recovery``
    (1 while the navigator recovers) from its mode."""
    cols = {name: table.column(name).to_numpy() for name in SIGNALS}
    cols["nav_recovery"] = np.isin(table.column("nav_state").to_numpy(), RECOVERY_MODES)
    return cols


def run_grid(meta: RunMetadata) -> OccupancyGrid:
    """The map the run's robot localised in: a recorded run's own (its bag's ``/map``), else
    its room's walls and obstacles rasterised as the simulator did."""
    if meta.recorded and "map" in meta.recorded:
        return grid_from_record(meta.recorded["map"])
    return _simulated_grid(SimConfig.model_validate(meta.sim_config), meta.layout_seed)


def _simulated_grid(cfg: SimConfig, layout_seed: int | None) -> OccupancyGrid:
    return rasterize(make_layout(cfg.room, layout_seed), cfg.map.resolution)


def scan_map_of(meta: RunMetadata) -> ScanMap:
    """The run's map (``run_grid``) with its laser's mount (a recorded run's from its bag's
    ``/tf_static``, else the robot description's) and logged beam angles.

    A simulated run's is a function of its config and layout seed alone, so the runs of one
    room (all of the paper's) share one, built once per process."""
    if meta.recorded:
        cfg = SimConfig.model_validate(meta.sim_config)
        return _scan_map(cfg, run_grid(meta), meta.recorded.get("laser"))
    return _simulated_scan_map(canonical_json(meta.sim_config), meta.layout_seed)


@functools.lru_cache(maxsize=4)
def _simulated_scan_map(sim_config: str, layout_seed: int | None) -> ScanMap:
    cfg = SimConfig.model_validate(json.loads(sim_config))
    return _scan_map(cfg, _simulated_grid(cfg, layout_seed), None)


def _scan_map(cfg: SimConfig, grid: OccupancyGrid, laser) -> ScanMap:
    n, logged = cfg.lidar.n_beams, cfg.lidar.n_logged
    angles = beam_angles(n)[logged_indices(n, logged)]
    return ScanMap.from_grid(grid, laser or mounted_laser(cfg.robot.mjcf), angles)


def run_windows(path: Path, window: WindowConfig) -> tuple[dict, RunMetadata]:
    """Feature columns (and window metadata) of one run file, and the run's metadata."""
    out, batch, meta = run_batch(path, window)
    if batch is None:
        return out | {name: np.zeros(0) for name in pool()}, meta
    return out | compute(batch), meta


def run_batch(path: Path, window: WindowConfig) -> tuple[dict, Batch | None, RunMetadata]:
    """One run file read into its windows: their metadata columns, the ``Batch`` the features
    are computed on (None without windows) and the run's metadata."""
    meta = read_metadata(path)
    if "label" in meta.missing:
        raise DataContractError(
            f"{path}: recorded without labels (imported from a bag without /fdd/label), so it "
            "has no windows to learn or score; fdd diagnose gives its verdicts"
        )
    table = read_run(path, list(READ))
    cols = signals_of(table)
    labels = table.column("label").to_numpy()  # str objects
    if window.policy == "fault_active":  # a recorded run's faults may come without configs
        specs = meta.scenario_config.get("faults") or [{} for _ in meta.faults]
        labels = scheduled_labels(cols["t"], labels, meta.faults, specs)
    size = window.size
    ws = make_windows(
        cols["t"],
        labels,
        table.column("fault_active").to_numpy(),
        size=size,
        stride=window.stride,
        policy=window.policy,
    )
    out = {
        "run_id": np.full(len(ws.start), meta.run_id, dtype=object),
        "scenario": np.full(len(ws.start), meta.scenario, dtype=object),
        "label": ws.label,
        "t_start": cols["t"][ws.start],
        "t_end": cols["t"][ws.start + size - 1],
        "fault_fraction": ws.fault_fraction,
        "window_start": ws.start,
    }
    if len(ws.start) == 0:
        return out, None, meta
    ranges = table.column("ranges").combine_chunks()
    scans = ranges.values.to_numpy().reshape(len(table), -1)
    batch = Batch(cols, scans, ws.rows(size), meta.start_pose, meta.range_max, scan_map_of(meta))
    return out, batch, meta


def _one(args) -> tuple[dict, RunMetadata]:
    return run_windows(*args)


def _single_threaded(path: Path, window: WindowConfig) -> tuple[dict, RunMetadata]:
    """``run_windows`` here with one BLAS thread, as a worker runs it."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        return run_windows(path, window)


def _remote(args) -> tuple[int, dict, RunMetadata]:
    """A run shipped as its file's bytes (workers need no shared file system), read from a
    private temporary copy."""
    import tempfile

    k, data, window = args
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.parquet"
        path.write_bytes(data)
        part, meta = run_windows(path, window)
    return k, part, meta


def extract_features(
    data: Path,
    out: Path,
    window: WindowConfig,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    on_run: Callable[[int, int], None] | None = None,
) -> pa.Table:
    """Features of every run file under ``data``, written atomically to ``out``; with
    ``scheduler`` (tcp://HOST:PORT) the runs go to a dask cluster's workers."""
    if Path(out).is_dir():
        raise ConfigError(f"{out}: is a directory; give the features table a file name")
    files = run_files(data)
    code = provenance()  # as extraction starts: the code that computes the features
    workers = max(1, min(workers or default_workers(), len(files)))
    one_thread_per_child()  # each worker one core, its Gram and eigh included
    executor = None
    if scheduler:
        jobs = ((k, p.read_bytes(), window) for k, p in enumerate(files))
        results = map_unordered(_remote, jobs, scheduler, workers)
    elif workers == 1:
        results = ((k, *_single_threaded(p, window)) for k, p in enumerate(files))
    else:
        import multiprocessing as mp

        executor = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))
        results = ((k, *r) for k, r in enumerate(executor.map(_one, [(p, window) for p in files])))
    parts: dict[int, dict] = {}
    records: dict[int, RunMetadata] = {}
    for done, (k, part, meta) in enumerate(results, 1):
        parts[k], records[k] = part, meta
        if on_run:
            on_run(done, len(files))
    if executor is not None:
        executor.shutdown()
    order = sorted(parts)  # the files' order, however the results arrived
    runs = {records[k].run_id: records[k].record() for k in order}
    names = [*META, *pool()]
    columns = {n: np.concatenate([parts[k][n] for k in order]) for n in names}
    return write_table(out, columns, window=window.model_dump(), runs=runs, provenance=code)


def default_features_path(data: Path) -> Path:
    """Where the features of the run folder ``data`` go by default: ``<data>/../features``."""
    return Path(data).parent / "features" / "windows.parquet"


def features_name(window: WindowConfig, default: WindowConfig) -> str:
    """The file name of a features table cut with ``window``: ``windows.parquet`` for the
    ``default`` settings (configs/features.yaml's), else one naming each setting that differs
    (``windows-pure.parquet``, ``windows-stride10.parquet``), so a table of other windows sits
    beside the default one instead of replacing it."""
    parts = [window.policy] if window.policy != default.policy else []
    parts += [f"{k}{getattr(window, k)}" for k in ("size", "stride")
              if getattr(window, k) != getattr(default, k)]  # fmt: skip
    return "-".join(["windows", *parts]) + ".parquet"


def ensure_features(
    data: Path,
    path: Path,
    window: WindowConfig,
    *,
    on_run: Callable[[int, int], None] | None = None,
) -> FeatureTable:
    """The features table of ``data`` at ``path``, extracted again when missing or stale (a
    run file newer than it, a run added or removed, features other than the pool's, or other
    window settings)."""
    runs = sorted(Path(data).glob("scenario=*/*.parquet"))
    if path.is_file() and runs:
        try:
            stored_window, stored_runs, names = read_header(path)
        except DataContractError as exc:
            if not written_by_fdd(path):
                raise DataContractError(
                    f"{exc}; fdd replaces only its own features tables: remove the file or "
                    "give another --features"
                ) from None
            stored_window, stored_runs, names = None, {}, []  # an older fdd's: extract again
        fresh = (
            stored_window == window.model_dump()
            and max(p.stat().st_mtime for p in runs) <= path.stat().st_mtime
            and set(stored_runs) == {p.stem for p in runs}
            and set(names) == {*META, *pool()}
        )
        if fresh:
            return read_table(path)
    extract_features(data, path, window, on_run=on_run)
    return read_table(path)
