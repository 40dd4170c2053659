"""Re-score leave-one-fault-out experiments with this fdd's novelty model and decision layer,
without training again: for each experiment (`scripts/leave_one_fault_out.py`'s lofo-*), the
novelty models are refitted on its stored fold assignment (the folds' for the held-out scores,
the training part's for the final one, on the final model's novelty columns), the layer on
its held-out predictions and the hours of Normal driving, and the left-out class's runs and
an unseen Normal set are scored. A change to the Unknown channel is measured in a minute per
class, where `make unknown-faults` trains nine diagnosers; the models are the stored ones, so
only the channel differs. The fold novelty models read the final model's selection, not each
fold's own, so held-out scores can differ a little from what training stores.

    python scripts/rescore_unknown.py artifacts/lofo-Lidar_Offset artifacts/lofo-Dropout \\
        --alarm-data data/gen/stretch/calibration/raw --normal data/gen/stretch/long/raw
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.config.features import WindowConfig, load_features_config
from fdd.errors import FddError
from fdd.features.extract import default_features_path, features_name
from fdd.features.table import FeatureTable, read_table
from fdd.learn.alarms import alarms_by_run, driving_runs, fit_from_predictions
from fdd.learn.artifacts import Experiment, read_experiment
from fdd.learn.evaluate import alarm_metrics, alarm_rate, fault_episodes
from fdd.learn.novelty import Novelty, cross_checked


def table(exp: Experiment, data: Path, policy: str | None = None) -> FeatureTable:
    window = WindowConfig.model_validate(exp.window | ({"policy": policy} if policy else {}))
    named = features_name(window, load_features_config().window)
    return read_table(default_features_path(data).with_name(named))


def rescore(exp_dir: Path, alarm_data: Path, normal: Path) -> str:
    """One table row: the left-out classes' episodes raised and called Unknown, the false
    alarms on ``normal``, and the per-feature part's fitted factor."""
    exp = read_experiment(exp_dir)
    classes, saved = exp.metrics["classes"], exp.final_model("xgboost")
    cols = list(saved["novelty"].features)
    training = table(exp, Path(exp.dataset["data"])).frame
    p = exp.predictions
    cv = p[(p["model"] == "xgboost") & (p["split"] == "cv")].reset_index(drop=True)
    index = training.set_index(["run_id", "window_start"]).index
    rows = index.get_indexer(pd.MultiIndex.from_frame(cv[["run_id", "window_start"]]))
    X = training[cols].to_numpy(dtype=float)[rows]
    y = np.array([classes.index(c) for c in cv["label"]])
    runs, seed = cv["run_id"].to_numpy(dtype=object), exp.config["seed"]
    novelty = np.empty(len(cv))
    for k in np.unique(cv["fold"]):
        held = (cv["fold"] == k).to_numpy()
        fold = Novelty.fit(X[~held], y[~held], runs[~held], cols, seed)
        novelty[held] = fold.score(X[held])
    cv["novelty"] = novelty
    final = Novelty.fit(X, y, runs, cols, seed)

    def scored(t: pd.DataFrame):
        scores = saved["model"].scores(t[saved["features"]].to_numpy(dtype=float))
        return (scores, *final.assess(t[cols].to_numpy(dtype=float), scores))

    hours = table(exp, alarm_data).frame
    scores, novel, evidence = scored(hours)
    driving = driving_runs(scores, hours["run_id"].to_numpy(dtype=object),
                           hours["t_end"].to_numpy(dtype=float), novel, evidence,
                           hours[cols].to_numpy(dtype=float))  # fmt: skip
    window, stride_s = exp.window, exp.metrics["stride_s"]
    window_s = stride_s * window["size"] / window["stride"]
    alarms = exp.config["alarms"]
    layer = fit_from_predictions(
        cv, exp.runs, classes, stride_s=stride_s, window_s=window_s,
        normal_weight=exp.config["normal_weight"],
        budget_per_hour=alarms["false_alarms_per_hour"], clear_at=alarms["clear_at"],
        unknown_share=alarms["unknown_share"], driving=driving, summable=cross_checked(cols),
    )  # fmt: skip
    left = exp.config["left_out"]
    out = {}
    for name, data in (("own", Path(exp.dataset["data"])), ("normal", normal)):
        full = table(exp, data, "last")
        t = full.frame
        if name == "own":
            of_run = {r: record["class"] for r, record in full.runs.items()}
            t = t[t["run_id"].map(of_run).isin(left)]
        t = t.reset_index(drop=True)
        scores, novel, evidence = scored(t)
        run_id, t_end = t["run_id"].to_numpy(dtype=object), t["t_end"].to_numpy(dtype=float)
        decision, _, raised = alarms_by_run(layer, scores, run_id, t_end, novel, evidence)
        out[name] = alarm_metrics(
            raised, decision, run_id=run_id, t_end=t_end,
            scenario=t["scenario"].to_numpy(dtype=object),
            episodes=fault_episodes(full.runs, run_id, t_end), stride_s=stride_s,
            window_s=window_s,
        )  # fmt: skip
    per = out["own"]["per_class"]
    cells = [f"{per[c]['raised']} of {per[c]['episodes']} ({per[c]['unknown']} Unknown)"
             for c in left if c in per]  # fmt: skip
    factor = layer.fitted.get("features", {}).get("factor")
    unsummed = sum(lv is None for lv in layer.feature_levels)
    part = "none" if not layer.feature_levels else f"factor {factor:g}, {unsummed} not summed"
    return (f"| {', '.join(left)} | {'; '.join(cells)} | {alarm_rate(out['normal'])} | "
            f"{part} |")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("experiments", type=Path, nargs="+", help="lofo-* experiment folders")
    parser.add_argument("--alarm-data", type=Path, required=True, help="the hours of Normal "
                        "driving the thresholds are set on (fdd train --alarm-data)")  # fmt: skip
    parser.add_argument("--normal", type=Path, required=True, help="an unseen Normal set")
    args = parser.parse_args()
    print("| left out | raised | false alarms / h, Normal set | per-feature part |")
    print("|---|---|---|---|")
    try:
        for exp_dir in args.experiments:
            print(rescore(exp_dir, args.alarm_data, args.normal), flush=True)
    except FddError as exc:
        sys.exit(f"error: {exc}")


if __name__ == "__main__":
    main()
