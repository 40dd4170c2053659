"""Scale at 10x the paper's windows: the paper campaign with ten times its runs simulated and
its features extracted, then grouped XGBoost (5 outer folds x 40 trials, the default workers)
trained on its first 1x of runs (the paper campaign itself) and on all of it."""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path

from bench_scale import multiplied
from bench_train import cpu_seconds, trial_seconds

from fdd.config.features import load_features_config
from fdd.dataset.batch import run_campaign
from fdd.features.extract import extract_features
from fdd.features.table import read_table
from fdd.learn.models import load_train_config
from fdd.learn.train import train

FACTOR = 10
MODEL = "xgboost"  # the SVM's fit grows with the square of the windows: not run at 10x


def _peak_mb(who: int) -> float:
    return resource.getrusage(who).ru_maxrss / 1024


def run(machine: str) -> str:
    specs = multiplied(FACTOR)
    paper_runs = [s.run_id for s in multiplied(1)]
    window = load_features_config().window
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        report = run_campaign(specs, tmp / "raw", workers=2)
        assert report.ok, report
        rows.append(
            f"| simulate | {FACTOR}x ({len(specs)} runs, {report.samples:,} samples) | "
            f"{report.wall_time / 60:.1f} min | {report.samples / report.wall_time / 2:,.0f} "
            f"samples/s per worker | {report.peak_worker_rss_mb:.0f} MB per worker | |"
        )
        start = time.perf_counter()
        extract_features(tmp / "raw", tmp / "w.parquet", window, workers=2)
        seconds = time.perf_counter() - start
        end_to_end = report.wall_time + seconds
        table = read_table(tmp / "w.parquet")
        windows = len(table.frame)
        rows.append(
            f"| features | {FACTOR}x ({windows:,} windows) | {seconds / 60:.1f} min | "
            f"{windows / seconds / 2:,.0f} windows/s per worker | "
            f"{_peak_mb(resource.RUSAGE_CHILDREN):.0f} MB (largest child so far) | |"
        )
        cfg = load_train_config(overrides={"protocol": "grouped", "models": [MODEL]})
        budget = (cfg.folds + 1) * cfg.trials
        for size, run_ids in (("1x", paper_runs), (f"{FACTOR}x", None)):
            used = windows if run_ids is None else int(table.frame["run_id"].isin(run_ids).sum())
            start, cpu = time.perf_counter(), cpu_seconds()
            exp = train(table, cfg, tmp / f"xgb-{size}", run_ids=run_ids)
            wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu
            if run_ids is None:
                end_to_end += wall
            trials, pruned, trial_s = trial_seconds(exp.path / "optuna.journal")[MODEL]
            test = exp.metrics["test"][MODEL]["macro_f1"]
            rows.append(
                f"| train grouped XGBoost | {size} ({used:,} windows) | {wall / 60:.1f} min "
                f"| {cpu / 60:.1f} CPU-min; {trials} of {budget} trials ({pruned} pruned), "
                f"{trial_s / trials:.1f} s each | "
                f"{_peak_mb(resource.RUSAGE_SELF):.0f} MB parent, "
                f"{_peak_mb(resource.RUSAGE_CHILDREN):.0f} MB largest child so far "
                f"| {test:.3f} |"
            )
    table_md = "\n".join(rows)
    return f"""## Scale: 10x the paper's windows (`python benchmarks/run.py scale10`)

The paper campaign with {FACTOR} times its runs ({len(specs)} runs x 250 s; the first runs of
each scenario are the paper campaign's own), simulated and extracted on 2 workers, then
`train` with grouped XGBoost ({cfg.folds} outer folds + the final model, {cfg.trials} trials
per study, 2 workers) on the paper campaign's runs (1x) and on all of them; {machine}.
Memory: peak RSS of a simulation worker; for the other stages the peak of this process and
of the largest child process so far (the stages run in this order, so a later stage's child
figure includes the earlier ones'). The other models are not run at 10x: the SVM's fit
grows with the square of the windows, the MLP's epochs with the windows.

| stage | size | wall | throughput, CPU | peak memory | test macro-F1 |
|---|---|---|---|---|---|
{table_md}

End to end at {FACTOR}x (simulate, features, the {FACTOR}x training): **{end_to_end / 60:.1f} min**
(issue 30: <= 20 min on 2 cores).
"""
