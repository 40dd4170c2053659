"""Detectability: each fault's F1 against its size, from predictions of runs the model never saw.

For each fault class, timing (from the start, or a mid-run onset) and size (a multiple of the
sensor's specification where the fault type has one, ``FaultType.spec``; else its magnitude in
its own unit, a size drawn per run counting as its scenario's), F1 of that class over the
windows of its runs and of every Normal run (whose windows it may wrongly claim), with a 95 %
interval from resampling whole runs. A bias present from the start at most ``SPREAD`` times
the units' own turn-on spread is what a healthy unit's calibration can be: no cross-check can
tell it from one, and it is marked undetectable in principle rather than counted as a miss.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from sklearn.metrics import f1_score

from fdd.faults.base import NORMAL
from fdd.learn.evaluate import run_bootstrap
from fdd.learn.magnitude import SPEC

FOUND = 0.9  # F1 at which a fault counts as found
SPREAD = 2.0  # spec multiples: a from-start bias within this is a unit's calibration
BIN_RUNS = 4  # runs per size bin at least, where a scenario draws its size per run
MAX_BINS = 4  # size bins of a drawn scenario at most


def size_of(record: dict) -> tuple[str, str, float, str, str]:
    """A single-fault run's class, timing, size, the size's unit (``SPEC`` or the fault type's
    name) and its group: the size, or for a size drawn per run the scenario (whose runs' mean
    size the table shows). The run's fault has at least one ON phase."""
    (fault,) = record["faults"]
    timing = "onset" if fault["phases"][0][0] > 0 else "from start"
    spec = "spec_multiple" in fault
    size = round(fault["spec_multiple"] if spec else fault["magnitude"], 6)
    group = f"{size:g}" if fault["fixed"] else record["scenario"]
    return fault["class"], timing, size, SPEC if spec else fault["type"], group


def detectability(pred: pd.DataFrame, runs: dict[str, dict]) -> pd.DataFrame:
    """One row per class, timing and size: runs, F1 with its run-bootstrap interval, the share
    of the fault's windows called it, and whether it is undetectable in principle. ``pred``:
    windows (run_id, label, predicted) each scored by a model that never saw its run."""
    seen = set(pred["run_id"])
    normal = [r for r, m in runs.items() if m["class"] == NORMAL and r in seen]
    groups: dict[tuple, list[str]] = {}
    sizes: dict[tuple, list[float]] = {}
    drawn: set[tuple] = set()  # groups of a scenario that draws its size per run
    for run_id, meta in runs.items():
        active = len(meta["faults"]) == 1 and meta["faults"][0]["phases"]
        # A run that ended before its fault's onset never had it: not one of its sizes.
        if run_id in seen and meta["class"] != NORMAL and active:
            cls, timing, size, unit, group = size_of(meta)
            key = (cls, timing, unit, group)
            groups.setdefault(key, []).append(run_id)
            sizes.setdefault(key, []).append(size)
            if not meta["faults"][0]["fixed"]:
                drawn.add(key)
    groups, sizes = _binned(groups, sizes, drawn)
    classes = sorted(set(pred["label"]) | set(pred["predicted"]))
    rows = []
    for key, ids in sorted(groups.items(), key=lambda kv: (*kv[0][:3], np.mean(sizes[kv[0]]))):
        cls, timing, unit, _ = key
        size = float(np.mean(sizes[key]))
        part = pred[pred["run_id"].isin(ids + normal)]
        y, p = part["label"].to_numpy(), part["predicted"].to_numpy()
        band = run_bootstrap(y, p, part["run_id"].to_numpy(), classes)["per_class"].get(cls)
        faulty = y == cls
        rows.append({
            "class": cls, "timing": timing, "size": size, "unit": unit, "runs": len(ids),
            "f1": f1_score(y, p, labels=[cls], average="macro", zero_division=0.0),
            "low": band[0] if band else np.nan, "high": band[1] if band else np.nan,
            "recall": float((p[faulty] == cls).mean()) if faulty.any() else np.nan,
            "undetectable": timing == "from start" and unit == SPEC and size <= SPREAD,
        })  # fmt: skip
    return pd.DataFrame(rows)


def _binned(
    groups: dict[tuple, list[str]], sizes: dict[tuple, list[float]], drawn: set[tuple]
) -> tuple[dict[tuple, list[str]], dict[tuple, list[float]]]:
    """A scenario that draws its size per run split into size bins of ``BIN_RUNS`` runs at
    least (``MAX_BINS`` at most; its runs sorted by size, cut into equal counts), so its runs
    give a curve and not one point at their mean."""
    out_g, out_s = {}, {}
    for key, ids in groups.items():
        n = min(MAX_BINS, len(ids) // BIN_RUNS) if key in drawn else 1
        if n < 2:
            out_g[key], out_s[key] = ids, sizes[key]
            continue
        order = np.argsort(sizes[key], kind="stable")
        for b, part in enumerate(np.array_split(order, n)):
            k = (*key[:3], f"{key[3]} bin {b + 1}")
            out_g[k] = [ids[i] for i in part]
            out_s[k] = [sizes[key][i] for i in part]
    return out_g, out_s


def smallest_found(t: pd.DataFrame) -> pd.DataFrame:
    """Per class and timing, the smallest size with F1 >= ``FOUND`` (NaN when none is)."""
    out = []
    for (cls, timing), g in t.groupby(["class", "timing"]):
        found = g[(g["f1"] >= FOUND) & ~g["undetectable"]]["size"]
        out.append({"class": cls, "timing": timing, "unit": g["unit"].iloc[0],
                    "smallest": float(found.min()) if len(found) else np.nan})  # fmt: skip
    return pd.DataFrame(out)


def smallest_text(smallest: float, unit: str) -> str:
    """A smallest size found (``smallest_found``), as the table and the report print it."""
    return "none of the sizes run" if np.isnan(smallest) else f"{smallest:g} {unit}"


def markdown(t: pd.DataFrame) -> str:
    """The table and the smallest sizes found, as markdown."""
    lines = ["| fault | timing | size | runs | F1 [95 % run bootstrap] | fault windows called it |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    for r in t.itertuples():
        size = f"{r.size:g} {r.unit}" if r.unit == SPEC else f"{r.size:.3g} ({r.unit})"
        f1 = f"{r.f1:.2f} [{r.low:.2f}, {r.high:.2f}]"
        if r.undetectable:
            f1 += " (inside the units' turn-on spread: undetectable in principle)"
        lines.append(f"| {r._1} | {r.timing} | {size} | {r.runs} | {f1} | {r.recall:.0%} |")
    lines += ["", f"| fault | timing | smallest size with F1 >= {FOUND} |", "|---|---|---|"]
    for r in smallest_found(t).itertuples():
        lines.append(f"| {r._1} | {r.timing} | {smallest_text(r.smallest, r.unit)} |")
    return "\n".join(lines)
