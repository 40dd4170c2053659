"""Feature extraction speed: windows per second on one core for the full pool."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from fdd.config.features import load_features_config
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, run_campaign
from fdd.features.extract import run_windows
from fdd.features.pool import pool

SCENARIOS = (
    "normal",
    "gaussian_noise",
    "radial_offset_20cm",
    "dropout_high",
    "beam_loss_high",
    "imu_drift",
)


def run(machine: str) -> str:
    sim = load_sim_config()
    specs = plan([(load_scenario(s), 2, 250.0) for s in SCENARIOS], sim, seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        assert run_campaign(specs, Path(tmp), workers=2).ok
        files = sorted(Path(tmp).glob("scenario=*/*.parquet"))
        window = load_features_config().window
        run_windows(files[0], window)  # warm up imports and caches
        start = time.perf_counter()
        windows = sum(len(run_windows(p, window)[0]["run_id"]) for p in files)
        seconds = time.perf_counter() - start
        cast = sum(_map_fit_seconds(p) for p in files)
    share = f"{cast / len(files) * 1e3:.0f} ms ({100 * cast / seconds:.0f} %)"
    return f"""## Feature extraction (`python benchmarks/run.py features`)

The full pool ({len(pool())} features) on {windows} windows of {len(files)} 250 s runs
({", ".join(SCENARIOS)}, 2 runs each), one process, reading included; {machine}.

| what | measured | target (DESIGN section 7) |
|---|---|---|
| windows per second, one core | **{windows / seconds:,.0f}** | >= 2,000 |
| time per run (about 82 windows) | {seconds / len(files) * 1e3:.0f} ms | |
| of which the scan against the map (residuals, fits) | {share} | must not dominate |
"""


def _map_fit_seconds(path: Path) -> float:
    """Seconds of the map family's per-scan work on one run (map built, residuals, fits)."""
    import numpy as np

    from fdd.dataset.store import read_metadata, read_run
    from fdd.features.extract import scan_map_of
    from fdd.features.scan_map import residuals

    table, meta = read_run(path), read_metadata(path)
    scans = table.column("ranges").combine_chunks().values.to_numpy().reshape(len(table), -1)
    poses = np.stack([table.column(c).to_numpy() for c in ("map_x", "map_y", "map_yaw")], 1)
    start = time.perf_counter()
    residuals(scan_map_of(meta), poses, scans, meta.range_max)
    return time.perf_counter() - start
