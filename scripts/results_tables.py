"""Print the README's result tables (ours beside the paper's, by protocol) as Markdown, from
the experiments that `make paper` and `make sensitivity` write; with --realism, the table of
grouped XGBoost under the ideal and stretch profiles, from those `make realism` writes; with
--extended, the extended stretch campaign's with and without the redundancy family, from
those `make extended` writes."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from sklearn.metrics import f1_score

from fdd.errors import FddError
from fdd.faults.catalog import CLASSES
from fdd.learn.artifacts import read_experiment as load
from fdd.learn.evaluate import run_bootstrap
from fdd.learn.models import display_name
from fdd.report.paper import TABLE_III, TABLE_IV, TABLE_V

OFFSETS = {20.0: "paper-grouped", 10.0: "offset-10cm-grouped", 5.0: "offset-5cm-grouped",
           2.5: "offset-2p5cm-grouped"}  # fmt: skip


def _f(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    parser.add_argument("--realism", action="store_true", help="the profiles' table only")
    parser.add_argument("--ablation", action="store_true", help="the drop-one-family table only")
    parser.add_argument("--extended", action="store_true", help="the extended campaign's only")
    args = parser.parse_args()
    if args.realism:
        realism(args.artifacts)
        return
    if args.extended:
        extended(args.artifacts)
        return
    if args.ablation:
        ablation(args.artifacts)
        return
    try:
        grouped = load(args.artifacts / "paper-grouped")
        leaky = load(args.artifacts / "paper-paper")
    except FddError as exc:
        sys.exit(f"error: {exc}")
    g, p = grouped.metrics["test"]["xgboost"], leaky.metrics["test"]["xgboost"]
    print("| class | grouped (ours) | paper protocol, leaky (ours) | paper (leaky) |")
    print("|---|---|---|---|")
    for c in TABLE_III:
        print(f"| {c} | {_f(g['per_class'][c]['f1'])} | {_f(p['per_class'][c]['f1'])} "
              f"| {_f(TABLE_III[c][2])} |")  # fmt: skip
    print(f"| **macro F1** | **{_f(g['macro_f1'])}** | **{_f(p['macro_f1'])}** | **0.89** |")
    print(_source(grouped, leaky))
    print()
    print("| model | grouped: CV | grouped: test | paper protocol: CV | paper protocol: test "
          "| paper |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for m in grouped.models:
        cells = [display_name(m)]
        for e in (grouped, leaky):
            f, t = e.metrics["folds"].get(m), e.metrics["test"].get(m)
            cells += [f"{f['macro_f1_mean']:.2f} ± {f['macro_f1_std']:.2f}" if f else "-",
                      _f(t["macro_f1"]) if t else "-"]  # fmt: skip
        cells.append(_f(TABLE_IV.get(m)))
        print("| " + " | ".join(cells) + " |")
    rocket = args.artifacts / "paper-grouped" / "baseline-minirocket.json"
    r = json.loads(rocket.read_text()) if rocket.is_file() else None
    if r is not None and r.get("experiment_commit") != grouped.versions.get("git_commit"):
        print("| MiniRocket | (baseline-minirocket.json is of an earlier training; rerun "
              "scripts/minirocket_baseline.py) | | | | |")  # fmt: skip
    elif r is not None:
        f, t = r["folds"], r["test"]
        print(f"| MiniRocket + ridge (raw windows) | {f['macro_f1_mean']:.2f} ± "
              f"{f['macro_f1_std']:.2f} | {_f(t['macro_f1'])} | - | - | - |")  # fmt: skip
    print(_source(grouped, leaky))
    print()
    try:
        offsets = {o: load(args.artifacts / name) for o, name in OFFSETS.items()}
    except FddError as exc:
        sys.exit(f"no offsets table: {exc} (`make sensitivity` trains them)")
    print(
        "| offset | grouped: CV macro-F1 | grouped: test macro-F1 | grouped: test Lidar_Offset F1 "
        "| paper (leaky): macro-F1 | paper: Lidar_Offset F1 |"
    )
    print("|---|---|---|---|---|---|")
    for o, e in offsets.items():
        t, f = e.metrics["test"]["xgboost"], e.metrics["folds"]["xgboost"]
        print(f"| {o:g} cm | {f['macro_f1_mean']:.2f} ± {f['macro_f1_std']:.2f} "
              f"| {_f(t['macro_f1'])} | {_f(t['per_class']['Lidar_Offset']['f1'])} "
              f"| {_f(TABLE_V[o]['macro'])} | {_f(TABLE_V[o]['Lidar_Offset'])} |")  # fmt: skip
    print(_source(*offsets.values()))


REALISM = {"ideal, paper campaign": "paper-grouped",
           "stretch, paper campaign": "stretch-paper-grouped",
           "stretch, extended campaign": "stretch-extended-grouped"}  # fmt: skip


def realism(artifacts: Path) -> None:
    """Per class, the grouped XGBoost's CV F1 (mean ± std over the outer folds) and test F1
    under each profile; the test macro-F1 with its 95 % run-bootstrap interval."""
    try:
        exps = {label: load(artifacts / name) for label, name in REALISM.items()}
    except FddError as exc:
        sys.exit(f"error: {exc}")
    print("| class | " + " | ".join(f"{k}: CV | {k}: test" for k in exps) + " |")
    print("|---" * (1 + 2 * len(exps)) + "|")
    present = [c for c in CLASSES if any(c in e.metrics["classes"] for e in exps.values())]
    for c in [*present, "macro"]:
        cells = ["**macro F1**" if c == "macro" else c]
        for e in exps.values():
            folds = e.metrics["folds"]["xgboost"]
            test = e.metrics["test"]["xgboost"]
            if c == "macro":
                lo, hi = e.test_intervals("xgboost")["macro_f1"]
                cells += [_cv(folds, c), f"{_f(test['macro_f1'])} [{lo:.2f}, {hi:.2f}]"]
            elif c in e.metrics["classes"]:
                cells += [_cv(folds, c), _f(test["per_class"][c]["f1"])]
            else:
                cells += ["-", "-"]
        print("| " + " | ".join(cells) + " |")
    print(_source(*exps.values()))


EXTENDED = {"every family": "extended-grouped",
            "without redundancy": "extended-five-grouped"}  # fmt: skip


def extended(artifacts: Path) -> None:
    """Per class, the grouped XGBoost's CV F1 (mean ± std over the outer folds) and its F1
    over every run, each window scored by a model that never saw its run (its fold's, or the
    final model on test runs), with a 95 % run-bootstrap interval; with and without the
    redundancy family."""
    try:
        exps = {label: load(artifacts / name) for label, name in EXTENDED.items()}
    except FddError as exc:
        sys.exit(f"error: {exc}")
    print("| class | " + " | ".join(f"{k}: CV | {k}: every run held out" for k in exps) + " |")
    print("|---" * (1 + 2 * len(exps)) + "|")
    held = {}
    for label, e in exps.items():
        p = e.predictions
        p = p[(p["model"] == "xgboost") & p["split"].isin(["cv", "test"])]
        y, pred = p["label"].to_numpy(), p["predicted"].to_numpy()
        classes = e.metrics["classes"]
        f1 = f1_score(y, pred, labels=classes, average=None, zero_division=0.0)
        band = run_bootstrap(y, pred, p["run_id"].to_numpy(), classes)
        held[label] = (dict(zip(classes, f1, strict=True)), band, float(np.mean(f1)))
    classes = next(iter(exps.values())).metrics["classes"]
    for c in [*classes, "macro"]:
        cells = ["**macro F1**" if c == "macro" else c]
        for label, e in exps.items():
            folds = e.metrics["folds"]["xgboost"]
            per, band, macro = held[label]
            lo, hi = band["macro_f1"] if c == "macro" else band["per_class"][c]
            value = macro if c == "macro" else per[c]
            cells += [_cv(folds, c), f"{value:.2f} [{lo:.2f}, {hi:.2f}]"]
        print("| " + " | ".join(cells) + " |")
    print(_source(*exps.values()))


def _cv(folds: dict, c: str) -> str:
    """A class's CV F1 (or "macro") as mean ± std over the outer folds."""
    if c == "macro":
        return f"{folds['macro_f1_mean']:.2f} ± {folds['macro_f1_std']:.2f}"
    f1 = [fold["per_class"][c]["f1"] for fold in folds["per_fold"]]
    return f"{np.mean(f1):.2f} ± {np.std(f1):.2f}"


FAMILY_NAMES = ("lidar", "pose", "residual", "temporal", "map")


def ablation(artifacts: Path) -> None:
    """Grouped XGBoost on the paper campaign with one feature family left out of selection
    (``fdd train --families``), beside all five: CV and test macro-F1, and per class CV F1."""
    names = {"all five": "paper-grouped"} | {f"without {f}": f"ablation-no-{f}"
                                              for f in FAMILY_NAMES}  # fmt: skip
    try:
        exps = {label: load(artifacts / name) for label, name in names.items()}
    except FddError as exc:
        sys.exit(f"error: {exc}")
    classes = next(iter(exps.values())).metrics["classes"]
    print("| features | CV macro-F1 | test macro-F1 | " + " | ".join(f"{c}: CV" for c in classes)
          + " |")  # fmt: skip
    print("|---" * (3 + len(classes)) + "|")
    for label, e in exps.items():
        folds, test = e.metrics["folds"]["xgboost"], e.metrics["test"]["xgboost"]
        lo, hi = e.test_intervals("xgboost")["macro_f1"]
        per = [np.mean([fold["per_class"][c]["f1"] for fold in folds["per_fold"]])
               for c in classes]  # fmt: skip
        print(f"| {label} | {folds['macro_f1_mean']:.2f} ± {folds['macro_f1_std']:.2f} | "
              f"{test['macro_f1']:.2f} [{lo:.2f}, {hi:.2f}] | "
              + " | ".join(f"{v:.2f}" for v in per) + " |")  # fmt: skip
    print(_source(*exps.values()))


def _short(commit: str) -> str:
    return commit[:12] + ("+dirty" if commit.endswith("+dirty") else "")


def _source(*exps) -> str:
    """Which code trained the experiments behind a table: their commits (``+dirty`` when the
    checkout had uncommitted changes)."""
    commits = sorted({_short(e.versions.get("git_commit", "unknown")) for e in exps})
    return f"\n(experiments {', '.join(e.name for e in exps)}; commit {', '.join(commits)})"


if __name__ == "__main__":
    main()
