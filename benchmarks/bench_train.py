"""`fdd train` at paper scale (grouped, 5 folds x 40 trials, XGBoost) and the Diagnoser's
latency per window."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from fdd.config.campaign import load_campaign
from fdd.config.features import load_features_config
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan_campaign, run_campaign
from fdd.features.extract import extract_features
from fdd.features.table import read_table
from fdd.learn.diagnose import Diagnoser
from fdd.learn.models import load_train_config
from fdd.learn.train import train
from fdd.paths import CONFIG_DIR

MODELS = ["xgboost"]
PAPER_F1 = {  # the paper's Table III (XGBoost, a random window split: leaky)
    "Normal": 0.74,
    "Dropout": 1.00,
    "G_Noise": 0.85,
    "Lidar_Offset": 0.89,
    "ACC_Fault": 0.86,
    "Beam_Loss": 1.00,
}


def run(machine: str) -> str:
    cfg = load_train_config(overrides={"models": MODELS})
    specs = plan_campaign(load_campaign(CONFIG_DIR / "campaigns" / "paper.yaml"), load_sim_config())
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw"
        assert run_campaign(specs, raw, workers=2).ok
        extract_features(raw, Path(tmp) / "w.parquet", load_features_config().window, workers=2)
        table = read_table(Path(tmp) / "w.parquet")
        start = time.perf_counter()
        exp = train(table, cfg, Path(tmp) / "exp")
        seconds = time.perf_counter() - start
        m = exp.metrics
        diag = Diagnoser.load(exp.path, start_pose=(0.0, 0.0, 0.0), range_max=12.0)
        rows = pq.read_table(next(raw.glob("scenario=imu_drift/*.parquet"))).to_pylist()
        latencies = []
        for r in rows:
            t0 = time.perf_counter()
            if diag.push(r) is not None:
                latencies.append(time.perf_counter() - t0)
    f, t = m["folds"]["xgboost"], m["test"]["xgboost"]
    latency_ms = 1e3 * sum(latencies) / len(latencies)
    per_class = "\n".join(
        f"| {c} | {t['per_class'][c]['f1']:.2f} | {PAPER_F1[c]:.2f} |" for c in m["classes"]
    )
    return f"""## Training at paper scale (`python benchmarks/run.py train`)

`train` (grouped protocol, {cfg.folds} outer folds + the final model, {cfg.trials} Optuna
trials each, XGBoost) on the paper campaign's {m["n_windows"]} windows of {m["n_runs"]} runs
(test: {m["n_test_runs"]} held-out runs); the campaign and its features are made first and
not timed; {machine}.

| what | measured | target (DESIGN section 7) |
|---|---|---|
| `fdd train` wall time, {", ".join(MODELS)} | **{seconds / 60:.1f} min** | <= 10 min |
| outer-fold macro-F1 | {f["macro_f1_mean"]:.3f} +- {f["macro_f1_std"]:.3f} | |
| test macro-F1 (held-out runs) | {t["macro_f1"]:.3f} | >= 0.95 at 20 cm |
| Diagnoser latency per window (features + prediction) | {latency_ms:.1f} ms | |

Test-set F1 per class, ours (grouped: held-out runs) beside the paper's Table III (leaky):

| class | ours | paper |
|---|---|---|
{per_class}
| **macro** | **{t["macro_f1"]:.2f}** | **0.89** |
"""
