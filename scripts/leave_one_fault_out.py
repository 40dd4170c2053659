"""Unknown faults, leave one fault out: for each fault class of a campaign, train a diagnoser
without that class's runs (`fdd train --without`), score every window of the campaign's runs
with it (`fdd evaluate --unknown-classes`, labels of the last sample) and an unseen set of
Normal driving; tabulate, for the class it never saw, the share of its episodes raised as a
fault of any class, the share called Unknown, and the false alarms per hour on the Normal set;
beside them, the share raised by a diagnoser that knows the class (the next class's, on its
held-out runs), which bounds what a diagnoser that never saw it can be asked for, and the
feature the Unknown channel reads that best separates the class's windows from the hours of
Normal driving the thresholds are set on (window AUC): whether what would reveal the fault
is there at all. Diagnostics both: neither enters any decision.

    python scripts/leave_one_fault_out.py --data data/stretch/raw \\
        --campaign configs/campaigns/extended_stretch.yaml \\
        --normal data/gen/stretch/long/raw --alarm-data data/gen/stretch/calibration/raw \\
        --out reports/unknown_faults.md
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from sklearn.metrics import roc_auc_score

from fdd.atomic import atomic_path
from fdd.config.features import WindowConfig, load_features_config
from fdd.dataset.batch import campaign_runs
from fdd.dataset.info import finished_runs
from fdd.errors import FddError
from fdd.faults.catalog import CLASSES, NORMAL
from fdd.features.extract import default_features_path, features_name
from fdd.features.table import read_table
from fdd.learn.alarms import alarms_by_run
from fdd.learn.apply import evaluate_dataset
from fdd.learn.artifacts import read_experiment
from fdd.learn.evaluate import alarm_metrics, alarm_rate, fault_episodes
from fdd.learn.train import train_dataset


def row(cls: str, own: dict, normal: dict, separating: str, known_share: str) -> str:
    a = own["per_class"][cls]
    n = a["episodes"]
    known = a["raised"] - a["unknown"]  # episodes raised, none as Unknown
    cells = [cls, str(n), f"{a['raised']} ({a['raised'] / n:.0%})",
             f"{a['unknown']} ({a['unknown'] / n:.0%})", str(known),
             f"{n - a['raised']}", alarm_rate(normal), separating, known_share]  # fmt: skip
    return "| " + " | ".join(cells) + " |"


def separating_feature(exp_dir: Path, cls: str, alarm_data: Path | None) -> str:
    """The feature of the experiment's novelty model (``fdd.learn.novelty``) whose values best
    separate ``cls``'s windows in its campaign evaluation from the windows of ``alarm_data``
    (at the experiment's window settings): its name and window AUC, either direction."""
    exp = read_experiment(exp_dir)
    novelty = exp.final_model("xgboost")["novelty"]
    if alarm_data is None or novelty is None:
        return "-"
    evaluated = json.loads((exp_dir / "eval" / "campaign" / "dataset.json").read_text())
    table = read_table(Path(evaluated["features"]))
    fault = table.frame[table.frame["label"] == cls]
    named = features_name(WindowConfig.model_validate(exp.window), load_features_config().window)
    normal = read_table(default_features_path(alarm_data).with_name(named)).frame
    cols = list(novelty.features)
    x = np.vstack([fault[cols].to_numpy(dtype=float), normal[cols].to_numpy(dtype=float)])
    x = np.where(np.isfinite(x), x, np.nanmedian(x, axis=0))
    y = np.r_[np.ones(len(fault)), np.zeros(len(normal))]
    auc = np.array([roc_auc_score(y, x[:, j]) for j in range(len(cols))])
    auc = np.maximum(auc, 1.0 - auc)
    best = int(np.argmax(auc))
    return f"`{cols[best]}` ({auc[best]:.2f})"


def rows(
    results: dict[str, tuple[dict, dict, str]], classes: list[str], artifacts: Path
) -> list[str]:
    """The table's rows so far; a class's known share from the next class's diagnoser, or
    the nearest one before it while that is not trained yet."""
    out = []
    for cls in (c for c in classes if c in results):
        others = [classes[(classes.index(cls) + j) % len(classes)] for j in (1, -1)]
        ready = [artifacts / f"lofo-{o}" for o in others if o != cls]
        ready = [d for d in ready if (d / "predictions.parquet").exists()]
        known = raised_when_known(ready[0], cls) if ready else "-"
        out.append(row(cls, *results[cls], known))
    return out


def raised_when_known(exp_dir: Path, cls: str) -> str:
    """``cls``'s episodes raised by the experiment at ``exp_dir``, which trained on the class:
    its held-out predictions of the class's runs (the folds' and the test split's), through
    its decision layer with the Unknown channel, as the report counts them, but for the
    channel's per-feature CUSUMs: the stored predictions keep a window's novelty score, not
    its evidence per feature."""
    exp = read_experiment(exp_dir)
    p = exp.predictions
    runs = exp.runs
    p = p[(p["model"] == "xgboost") & p["split"].isin(["cv", "test"])]
    p = p[p["run_id"].map(lambda r: runs[r]["class"]) == cls]
    if p.empty:
        return "-"
    run_id, t_end = p["run_id"].to_numpy(dtype=object), p["t_end"].to_numpy(dtype=float)
    layer = exp.decision("xgboost")
    scores = p[[f"score_{c}" for c in exp.metrics["classes"]]].to_numpy(dtype=float)
    decision, _, raised = alarms_by_run(layer, scores, run_id, t_end, p["novelty"].to_numpy())
    window = exp.window
    window_s = layer.stride_s * window["size"] / window["stride"]
    metrics = alarm_metrics(raised, decision, run_id=run_id, t_end=t_end,
                            scenario=p["scenario"].to_numpy(dtype=object),
                            episodes=fault_episodes(runs, run_id, t_end), stride_s=layer.stride_s,
                            window_s=window_s)  # fmt: skip
    a = metrics["per_class"][cls]
    return f"{a['raised']} of {a['episodes']} ({a['raised'] / a['episodes']:.0%}, `{exp_dir.name}`)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, required=True, help="the campaign's run folder")
    parser.add_argument("--campaign", type=Path, required=True)
    parser.add_argument("--normal", type=Path, required=True, help="an unseen Normal set")
    parser.add_argument(
        "--alarm-data",
        type=Path,
        help="Normal runs that set the alarm thresholds (fdd train --alarm-data)",
    )
    parser.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    parser.add_argument("--trials", type=int, default=3, help="Optuna trials per study")
    parser.add_argument("--classes", help="comma-separated (default: every fault class)")
    parser.add_argument("--families", help="comma-separated feature families (default: the "
                        "train config's)")  # fmt: skip
    parser.add_argument("--out", type=Path, default=Path("reports/unknown_faults.md"))
    args = parser.parse_args()
    try:
        runs = finished_runs(args.data)
        wanted = set(campaign_runs(args.campaign, args.data))
        present = {r["class"] for r in runs if r["run_id"] in wanted}
        classes = args.classes.split(",") if args.classes else [
            c for c in CLASSES if c in present and c != NORMAL]  # fmt: skip
        thresholds = f"`{args.alarm_data}`" if args.alarm_data else "the held-out Normal runs"
        lines = ["# Unknown faults: leave one fault out", "",
                 f"Each row: grouped XGBoost ({args.trials} trials) trained on "
                 f"`{args.campaign}` without that class's runs, scored on every window of "
                 f"them (labels of the last sample) and on the Normal set `{args.normal}`; "
                 f"alarm thresholds set on {thresholds}. "
                 "An episode is a fault's scheduled span; raised: any alarm during it; "
                 "Unknown: an alarm of class Unknown; known: its alarms are all of known "
                 "classes. Made by `scripts/leave_one_fault_out.py`.", "",
                 "| left out | episodes | raised as a fault | called Unknown | raised as a "
                 "known class only | missed | false alarms / h, Normal set | most "
                 "separating feature read (AUC against the threshold hours) | raised when "
                 "known |",
                 "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
        results = {}
        for cls in classes:
            start = time.monotonic()
            name = f"lofo-{cls}"
            overrides = {"models": ["xgboost"], "trials": args.trials}
            if args.families:
                overrides["families"] = args.families.split(",")
            train_dataset(args.data, artifacts=args.artifacts, campaign=args.campaign,
                          exp=name, without=[cls], alarm_data=args.alarm_data,
                          overrides=overrides)  # fmt: skip
            exp = args.artifacts / name
            own = evaluate_dataset(exp, args.data, campaign=args.campaign, policy="last",
                                   label="campaign", unknown_classes=True)  # fmt: skip
            normal = evaluate_dataset(exp, args.normal, policy="last", label="normal")
            results[cls] = (own.metrics["models"]["xgboost"]["alarms"],
                            normal.metrics["models"]["xgboost"]["alarms"],
                            separating_feature(exp, cls, args.alarm_data))  # fmt: skip
            write(args.out, lines + rows(results, classes, args.artifacts))  # an interrupted
            print(f"{cls}: {time.monotonic() - start:.0f} s", file=sys.stderr)  # run keeps them
    except FddError as exc:
        sys.exit(f"error: {exc}")
    print(write(args.out, lines + rows(results, classes, args.artifacts)), end="")


def write(out: Path, lines: list[str]) -> str:
    text = "\n".join(lines) + "\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(out) as tmp:
        tmp.write_text(text)
    return text


if __name__ == "__main__":
    main()
