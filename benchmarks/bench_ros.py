"""ROS 2 bags: export and import of a 250 s run (both storages), and `fdd diagnose`'s windows
per second through the Diagnoser (in blocks, and one sample at a time as on the robot)."""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from fdd.config.campaign import load_campaign
from fdd.config.features import WindowConfig, load_features_config
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, plan_campaign, run_campaign
from fdd.features.extract import extract_features, run_batch, run_windows
from fdd.features.pool import compute
from fdd.features.table import read_table
from fdd.learn.alarms import run_alarms
from fdd.learn.diagnose import Diagnoser
from fdd.learn.models import load_train_config
from fdd.learn.train import train
from fdd.learn.verdicts import diagnose_columns, load_diagnoser, load_run
from fdd.paths import CONFIG_DIR
from fdd.ros.from_bag import read_bag
from fdd.ros.to_bag import export_run

REPEATS = 3
FEATURE_REPEATS = 9  # the extra features' time is small beside the run's: more repeats


def _median_seconds(fn) -> float:
    times = []
    for k in range(REPEATS):
        start = time.perf_counter()
        fn(k)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _layer_seconds(exp, blocks: Diagnoser, run_file: Path) -> float:
    """What the decision layer adds to diagnosing the run: the novelty scores, calibration,
    the class filter, hysteresis and the Unknown CUSUM on the run's windows, plus computing
    the features the novelty model reads beyond the model's own (``alarms.novelty_features``:
    the cross-checks by default), timed after the model's, on the same batch: what they add
    to it (a difference of two whole computations is lost in this machine's noise)."""
    every = WindowConfig.model_validate(exp.window | {"policy": "last"})  # as streamed
    batch, _ = run_windows(run_file, every)
    x = np.column_stack([batch[f] for f in blocks.features])
    scores, t_end = blocks.model.scores(x), np.asarray(batch["t_end"])
    novelty, layer = blocks.novelty, exp.decision("xgboost")
    xn = np.column_stack([batch[f] for f in novelty.features])
    seconds = _median_seconds(
        lambda _k: run_alarms(layer, t_end, scores, None, *novelty.assess(xn, scores))
    )
    extra = [f for f in novelty.features if f not in blocks.features]
    if extra:
        seconds += _extra_seconds(run_file, every, blocks.features, extra)
    return seconds


def _extra_seconds(run_file: Path, window: WindowConfig, first: list[str], extra: list[str]):
    """The median time of computing ``extra`` on the run's windows after ``first``, each
    repeat on a batch of its own (a batch keeps what its features computed, which ``extra``
    may share), built and given ``first`` outside the timing."""
    times = []
    for _ in range(FEATURE_REPEATS):
        batch = run_batch(run_file, window)[1]
        compute(batch, first)
        start = time.perf_counter()
        compute(batch, extra)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def run(machine: str) -> str:
    sim = load_sim_config()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        specs = plan([(load_scenario("radial_offset_20cm"), 1, 250.0)], sim, seed=7)
        assert run_campaign(specs, tmp / "long", workers=1).ok
        run_file = next((tmp / "long").glob("scenario=*/*.parquet"))
        rows = pq.read_metadata(run_file).num_rows
        lines = []
        for storage in ("mcap", "sqlite3"):
            export_run(run_file, tmp / "warm" / storage, storage=storage)
            out = tmp / storage
            export_s = _median_seconds(
                lambda k, s=storage, o=out: export_run(run_file, o / str(k), storage=s)
            )
            bag = next((out / "0").iterdir())
            import_s = _median_seconds(lambda _k, b=bag: read_bag(b))
            size = sum(f.stat().st_size for f in bag.iterdir()) / 1e6
            lines.append(
                f"| {storage} | {rows:,} | {export_s:.2f} s | {import_s:.2f} s | {size:.1f} MB |"
            )
        # A small experiment to diagnose with: the demo campaign, grouped XGBoost.
        camp = load_campaign(CONFIG_DIR / "campaigns" / "demo.yaml")
        assert run_campaign(plan_campaign(camp, sim), tmp / "demo", workers=2).ok
        extract_features(tmp / "demo", tmp / "w.parquet", load_features_config().window, workers=2)
        cfg = load_train_config(overrides={"models": ["xgboost"], "folds": 3, "trials": 3})
        exp = train(read_table(tmp / "w.parquet"), cfg, tmp / "exp")
        cols, meta = load_run(run_file)
        blocks = load_diagnoser(exp.path, meta, "xgboost")
        windows = len(diagnose_columns(blocks, cols))

        whole = _median_seconds(
            lambda _k: diagnose_columns(load_diagnoser(exp.path, meta, "xgboost"), cols)
        )
        block_rate = windows / whole
        layer_s = _layer_seconds(exp, blocks, run_file)
        single = load_diagnoser(exp.path, meta, "xgboost")
        samples = pq.read_table(run_file).to_pylist()
        start = time.perf_counter()
        pushed = sum(single.push(r) is not None for r in samples)
        single_rate = pushed / (time.perf_counter() - start)
        n_features = len(blocks.features)
    table = "\n".join(lines)
    return f"""## ROS 2 bags and `fdd diagnose` (`python benchmarks/run.py ros`)

One 250 s run (radial offset, ideal profile): `fdd export` (`to_bag.export_run`) and the read
of `fdd import` (`from_bag.read_bag`), median of {REPEATS}; 16 topics, about 11 messages per
scan. The diagnoser: grouped XGBoost trained on the demo campaign ({n_features} features),
over the same run's {windows} windows.

| storage | rows | export | import | bag size |
|---|---|---|---|---|
{table}

| diagnose | windows per second (one core) |
|---|---|
| in blocks of 20 windows (`fdd diagnose`, `Diagnoser.push_many`) | {block_rate:.0f} |
| one sample at a time (`Diagnoser.push`, as on the robot) | {single_rate:.0f} |

The decision layer (the novelty scores, and the features they read beyond the model's, then
calibration, the class filter, hysteresis and the Unknown CUSUMs) takes
{1000 * layer_s:.1f} ms of the run's {whole:.3f} s in `fdd diagnose`: {100 * layer_s / whole:.1f} %
(medians of {REPEATS}, the features' of {FEATURE_REPEATS}; target at most 5 %).

Target (issue 15): export and import well under a second; diagnose at least 200 windows per
second. Machine: {machine}.
"""
