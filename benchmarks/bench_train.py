"""`make paper`'s two trainings at paper scale (grouped and the paper's leaky protocol, all
four models, 5 outer folds x 40 trials, the default workers: one per core), on `make paper`'s
windows and families (pure windows, the paper's five families: ``PURE`` and ``FIVE`` in the
Makefile), and the Diagnoser's latency per window."""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

import pyarrow.parquet as pq

from fdd.config.campaign import load_campaign
from fdd.config.features import load_features_config
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan_campaign, run_campaign
from fdd.dataset.store import read_metadata
from fdd.features.extract import extract_features, scan_map_of
from fdd.features.table import read_table
from fdd.learn.diagnose import Diagnoser
from fdd.learn.models import load_train_config
from fdd.learn.train import train
from fdd.paths import CONFIG_DIR

PROTOCOLS = ("grouped", "paper")
POLICY = "pure"  # make paper's PURE
FAMILIES = ["lidar", "pose", "residual", "temporal", "map"]  # make paper's FIVE
PAPER_F1 = {  # the paper's Table III (XGBoost, a random window split: leaky)
    "Normal": 0.74,
    "Dropout": 1.00,
    "G_Noise": 0.85,
    "Lidar_Offset": 0.89,
    "ACC_Fault": 0.86,
    "Beam_Loss": 1.00,
}


def trial_seconds(journal: Path) -> dict[str, tuple[int, int, float]]:
    """Per model: the trials run (complete or pruned), of them pruned, and the wall seconds
    they ran, summed over its studies."""
    import optuna
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    from fdd.learn.tune import ran

    storage = JournalStorage(JournalFileBackend(str(journal)))
    out: dict[str, tuple[int, int, float]] = {}
    for summary in optuna.get_all_study_summaries(storage):
        model = summary.study_name.rsplit(".", 1)[-1].split("-")[0]
        study = optuna.load_study(study_name=summary.study_name, storage=storage)
        done = ran(study.trials)
        pruned = sum(t.state == optuna.trial.TrialState.PRUNED for t in done)
        seconds = sum((t.datetime_complete - t.datetime_start).total_seconds() for t in done)
        n, k, s = out.get(model, (0, 0, 0.0))
        out[model] = (n + len(done), k + pruned, s + seconds)
    return out


def run(machine: str) -> str:
    specs = plan_campaign(load_campaign(CONFIG_DIR / "campaigns" / "paper.yaml"), load_sim_config())
    walls, exps, cpu = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw"
        assert run_campaign(specs, raw, workers=2).ok
        window = load_features_config(overrides={"window": {"policy": POLICY}}).window
        extract_features(raw, Path(tmp) / "w.parquet", window, workers=2)
        table = read_table(Path(tmp) / "w.parquet")
        for protocol in PROTOCOLS:
            cfg = load_train_config(overrides={"protocol": protocol, "families": FAMILIES})
            start, cpu0 = time.perf_counter(), cpu_seconds()
            exps[protocol] = train(table, cfg, Path(tmp) / f"paper-{protocol}")
            walls[protocol] = time.perf_counter() - start
            cpu[protocol] = cpu_seconds() - cpu0
        trials = {p: trial_seconds(exps[p].path / "optuna.journal") for p in PROTOCOLS}
        drift = next(raw.glob("scenario=imu_drift/*.parquet"))
        # The first pass loads the compiled kernels from their cache; a deployed diagnoser
        # runs for hours, so the second pass is its latency.
        latencies = [diagnoser_latencies(exps["grouped"].path, drift) for _ in range(2)]
    return summary(exps, walls, cpu, trials, latencies, cfg, machine)


def summary(exps, walls, cpu, trials, latencies, cfg, machine: str) -> str:
    """The section's Markdown."""
    m = exps["grouped"].metrics
    f, t = m["folds"]["xgboost"], m["test"]["xgboost"]
    first_ms, latency_ms = (1e3 * sum(pass_) / len(pass_) for pass_ in latencies)
    latency = f"{latency_ms:.1f} ms (the first pass, loading the kernels: {first_ms:.1f} ms)"
    budget = (cfg.folds + 1) * cfg.trials
    models = "\n".join(
        f"| {p} | {name} | {exps[p].metrics['folds'][name]['macro_f1_mean']:.3f} | "
        f"{exps[p].metrics['test'][name]['macro_f1']:.3f} | {trials[p][name][0]} of {budget} | "
        f"{trials[p][name][1]} | {trials[p][name][2] / 60:.1f} | "
        f"{trials[p][name][2] / max(trials[p][name][0], 1):.2f} |"
        for p in PROTOCOLS
        for name in cfg.models
    )
    per_class = "\n".join(
        f"| {c} | {t['per_class'][c]['f1']:.2f} | {PAPER_F1[c]:.2f} |" for c in m["classes"]
    )
    total = sum(walls.values())
    return f"""## Training at paper scale (`python benchmarks/run.py train`)

`make paper`'s two trainings, one after the other: `train` with the grouped and the paper's
(leaky) protocol, {", ".join(cfg.models)} on the {", ".join(cfg.families)} families and
{POLICY} windows, {cfg.folds} outer folds + the final model,
{cfg.trials} Optuna trials per study, {os.cpu_count()} worker processes (the default), on the
paper campaign's {m["n_windows"]} windows of {m["n_runs"]} runs (grouped test: {m["n_test_runs"]}
held-out runs); the campaign and its features are made first and not timed; {machine}.

| what | measured | target |
|---|---|---|
| both trainings, wall | **{total / 60:.1f} min** | `make paper` <= 20 min (issue 16) |
| grouped / paper protocol, wall | {walls["grouped"] / 60:.1f} / {walls["paper"] / 60:.1f} min | |
| CPU of both (this process and its workers) | {sum(cpu.values()) / 60:.1f} CPU-min | |
| XGBoost outer-fold macro-F1 (grouped) | {f["macro_f1_mean"]:.3f} +- {f["macro_f1_std"]:.3f} | |
| XGBoost test macro-F1 (held-out runs) | {t["macro_f1"]:.3f} | >= 0.95 at 20 cm |
| Diagnoser latency per window (features + prediction; a second pass over one run) | {latency} | |

Per model: the trials its six studies ran (a study ends at a perfect validation macro-F1,
which no later trial can beat), of them the ones the median rule pruned (`pruning` in
configs/train.yaml), and their minutes, start to finish (one core each).

| protocol | model | CV macro-F1 | test macro-F1 | trials run | pruned | trial min | s per trial |
|---|---|---|---|---|---|---|---|
{models}

XGBoost's test-set F1 per class, ours (grouped: held-out runs) beside the paper's Table III
(leaky):

| class | ours | paper |
|---|---|---|
{per_class}
| **macro** | **{t["macro_f1"]:.2f}** | **0.89** |
"""


def diagnoser_latencies(exp_dir: Path, run: Path) -> list[float]:
    """Seconds of each ``Diagnoser.push`` that completed a window, over one run's samples."""
    meta = read_metadata(run)
    diag = Diagnoser.load(
        exp_dir, start_pose=meta.start_pose, range_max=meta.range_max, scan_map=scan_map_of(meta)
    )
    latencies = []
    for r in pq.read_table(run).to_pylist():
        t0 = time.perf_counter()
        if diag.push(r) is not None:
            latencies.append(time.perf_counter() - t0)
    return latencies


def cpu_seconds() -> float:
    """CPU seconds of this process and its finished children (the training's workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system
