"""Detectability: each fault's F1 against its size (``fdd.learn.detectability``), from an
experiment's held-out predictions, as a markdown table and a figure (`make detectability`).

Usage: python scripts/detectability.py EXP_DIR [--evaluation NAME]... [--model xgboost]
       [--figure PNG] [--table MD]

Every run is scored once by a model that never saw it: training runs by their cross-validation
fold's model, test runs and the runs of each ``--evaluation`` (``fdd evaluate --name NAME``) by
the final model (grouped protocol).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import pandas as pd

from fdd.learn.artifacts import EVAL_DIR, read_evaluation, read_experiment
from fdd.learn.detectability import detectability, markdown
from fdd.report import plots


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("exp", type=Path)
    ap.add_argument("--evaluation", action="append", default=[], help="an fdd evaluate --name")
    ap.add_argument("--model", default="xgboost")
    ap.add_argument("--figure", type=Path)
    ap.add_argument("--table", type=Path)
    args = ap.parse_args()
    exp = read_experiment(args.exp)
    p = exp.predictions
    parts, runs = [p[p["split"].isin(["cv", "test"])]], dict(exp.runs)
    for name in args.evaluation:
        ev = read_evaluation(args.exp / EVAL_DIR / name)
        parts.append(ev.predictions)
        runs |= {r["run_id"]: r for r in ev.dataset["runs"]}
    pred = pd.concat(parts)
    pred = pred[pred["model"] == args.model]
    if pred.empty:
        raise SystemExit(f"{args.exp}: no held-out predictions of {args.model}")
    t = detectability(pred, runs)
    text = markdown(t)
    print(text)
    if args.table:
        args.table.write_text(text + "\n")
    if args.figure:
        title = exp.name + (": circled, a from-start bias inside the units' turn-on spread"
                            if t["undetectable"].any() else "")  # fmt: skip
        print(plots.save(plots.detectability(t, title), args.figure))


if __name__ == "__main__":
    main()
