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
    return f"""## Feature extraction (`python benchmarks/run.py features`)

The full pool ({len(pool())} features) on {windows} windows of {len(files)} 250 s runs
({", ".join(SCENARIOS)}, 2 runs each), one process, reading included; {machine}.

| what | measured | target (DESIGN section 7) |
|---|---|---|
| windows per second, one core | **{windows / seconds:,.0f}** | >= 2,000 |
| time per run (about 82 windows) | {seconds / len(files) * 1e3:.0f} ms | |
"""
