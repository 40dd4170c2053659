"""Detectability: each fault's F1 against its size, from an experiment's held-out predictions.

Usage: python scripts/detectability.py EXP_DIR FEATURES... [--evaluation NAME]... [--model xgboost]
       [--figure PNG] [--table MD]

Every run is scored once by a model that never saw it: training runs by their cross-validation
fold's model, test runs and the runs of each ``--evaluation`` (``fdd evaluate --name NAME``) by
the final model (grouped protocol). FEATURES: the windows files holding those runs.

For each fault class, timing (from the start, or a mid-run onset) and size (a multiple of the
sensor's specification where the fault type has one, else its magnitude in its own unit), F1
of that class over the windows of its runs and of every Normal run (whose windows it may
wrongly claim), with a 95 % interval from resampling whole runs. A bias present from the
start at most twice the units' own turn-on spread is inside what a unit's calibration can
be: no cross-check can tell it from a healthy unit, and it is marked so rather than counted
as a miss.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from sklearn.metrics import f1_score

from fdd.faults.base import NORMAL
from fdd.features.table import read_header
from fdd.learn.artifacts import EVAL_DIR, read_evaluation, read_experiment
from fdd.learn.evaluate import run_bootstrap
from fdd.report import plots

FOUND = 0.9  # F1 at which a fault counts as found
SPREAD = 2.0  # spec multiples: a from-start bias within this is a unit's calibration


def size_of(record: dict) -> tuple[str, str, float, str]:
    """A fault run's class, timing, size and the size's unit; a size drawn per run counts as
    its scenario's (the unit names the scenario, the size is the runs' mean)."""
    (fault,) = record["faults"]
    timing = "onset" if fault["phases"] and fault["phases"][0][0] > 0 else "from start"
    if "spec_multiple" in fault:
        return fault["class"], timing, round(fault["spec_multiple"], 6), "x spec"
    if not fault["fixed"]:
        return fault["class"], timing, np.nan, record["scenario"]
    return fault["class"], timing, round(fault["magnitude"], 6), fault["type"]


def held_out(exp_dir: Path, model: str, names: list[str]) -> pd.DataFrame:
    """Every run's windows, each predicted by a model that did not see the run."""
    p = read_experiment(exp_dir).predictions
    parts = [p[p["split"].isin(["cv", "test"])]]
    parts += [read_evaluation(exp_dir / EVAL_DIR / name).predictions for name in names]
    p = pd.concat(parts)
    p = p[p["model"] == model]
    if p.empty:
        raise SystemExit(f"{exp_dir}: no held-out predictions of {model}")
    return p


def table(pred: pd.DataFrame, runs: dict[str, dict]) -> pd.DataFrame:
    normal = [r for r, m in runs.items() if m["class"] == NORMAL and r in set(pred["run_id"])]
    groups: dict[tuple, list[str]] = {}
    sizes: dict[tuple, list[float]] = {}
    for run_id, meta in runs.items():
        if meta["class"] != NORMAL and len(meta["faults"]) == 1:
            cls, timing, size, unit = size_of(meta)
            key = (cls, timing, unit, 0.0 if np.isnan(size) else size)
            groups.setdefault(key, []).append(run_id)
            sizes.setdefault(key, []).append(meta["faults"][0]["magnitude"])
    classes = sorted(set(pred["label"]) | set(pred["predicted"]))
    rows = []
    for key, ids in sorted(groups.items()):
        cls, timing, unit, size = key
        size = size if unit == "x spec" or size else float(np.mean(sizes[key]))
        part = pred[pred["run_id"].isin(ids + normal)]
        if part.empty:
            continue
        y, p = part["label"].to_numpy(), part["predicted"].to_numpy()
        boot = run_bootstrap(y, p, part["run_id"].to_numpy(), classes)["per_class"][cls]
        faulty = y == cls
        inside = timing == "from start" and unit == "x spec" and size <= SPREAD
        rows.append({
            "class": cls, "timing": timing, "size": size, "unit": unit, "runs": len(ids),
            "f1": f1_score(y, p, labels=[cls], average="macro", zero_division=0.0),
            "low": boot[0] if boot else np.nan, "high": boot[1] if boot else np.nan,
            "recall": float((p[faulty] == cls).mean()) if faulty.any() else np.nan,
            "undetectable": inside,
        })  # fmt: skip
    return pd.DataFrame(rows)


def smallest_found(t: pd.DataFrame) -> pd.DataFrame:
    """Per class and timing, the smallest size with F1 >= FOUND (None when none is)."""
    out = []
    for (cls, timing), g in t.groupby(["class", "timing"]):
        found = g[(g["f1"] >= FOUND) & ~g["undetectable"]]["size"]
        unit = g["unit"].iloc[0]
        out.append({"class": cls, "timing": timing, "unit": unit,
                    "smallest": float(found.min()) if len(found) else np.nan})  # fmt: skip
    return pd.DataFrame(out)


def markdown(t: pd.DataFrame, found: pd.DataFrame) -> str:
    lines = ["| fault | timing | size | runs | F1 [95 % run bootstrap] | fault windows called it |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for r in t.itertuples():
        size = f"{r.size:g} {r.unit}" if r.unit == "x spec" else f"{r.size:.3g} ({r.unit})"
        f1 = f"{r.f1:.2f} [{r.low:.2f}, {r.high:.2f}]"
        if r.undetectable:
            f1 += " (inside the units' turn-on spread: undetectable in principle)"
        lines.append(f"| {r._1} | {r.timing} | {size} | {r.runs} | {f1} | {r.recall:.0%} |")
    lines += ["", f"| fault | timing | smallest size with F1 >= {FOUND} |", "|---|---|---|"]
    for r in found.itertuples():
        size = "none of the sizes run" if np.isnan(r.smallest) else f"{r.smallest:g} {r.unit}"
        lines.append(f"| {r._1} | {r.timing} | {size} |")
    return "\n".join(lines)


def figure(t: pd.DataFrame, path: Path) -> None:
    classes = list(dict.fromkeys(t["class"]))
    fig, axes = plt.subplots(1, len(classes), figsize=(3.6 * len(classes), 3.2), squeeze=False)
    for ax, cls in zip(axes[0], classes, strict=True):
        for timing, style in (("onset", "-o"), ("from start", "--s")):
            g = t[(t["class"] == cls) & (t["timing"] == timing)].sort_values("size")
            if g.empty:
                continue
            err = [g["f1"] - g["low"], g["high"] - g["f1"]]
            ax.errorbar(g["size"], g["f1"], yerr=err, fmt=style, capsize=3, label=timing)
            hidden = g[g["undetectable"]]
            ax.scatter(hidden["size"], hidden["f1"], s=120, facecolors="none",
                       edgecolors="grey", zorder=3)  # fmt: skip
        ax.axhline(FOUND, color="grey", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_ylim(-0.02, 1.02)
        unit = t[t["class"] == cls]["unit"].iloc[0]
        ax.set_xlabel("size (x the sensor's spec)" if unit == "x spec" else f"size ({unit})")
        ax.set_title(cls)
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel("F1 (held-out runs)")
    fig.suptitle("Detectability: circled, a from-start bias inside the units' turn-on spread",
                 fontsize=9)  # fmt: skip
    fig.tight_layout()
    print(plots.save(fig, path))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("exp", type=Path)
    ap.add_argument("features", type=Path, nargs="+")
    ap.add_argument("--evaluation", action="append", default=[], help="an fdd evaluate --name")
    ap.add_argument("--model", default="xgboost")
    ap.add_argument("--figure", type=Path)
    ap.add_argument("--table", type=Path)
    args = ap.parse_args()
    runs = {}
    for path in args.features:
        runs |= read_header(path)[1]
    t = table(held_out(args.exp, args.model, args.evaluation), runs)
    text = markdown(t, smallest_found(t))
    print(text)
    if args.table:
        args.table.write_text(text + "\n")
    if args.figure:
        figure(t, args.figure)


if __name__ == "__main__":
    main()
