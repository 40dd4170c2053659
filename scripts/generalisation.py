"""Write the generalisation table `make generalisation` ends with: for each trained diagnoser,
its own held-out test runs beside every shifted test set it was evaluated on (`fdd evaluate`),
per class and macro F1 with 95 % run-bootstrap intervals, the windows of Normal driving
flagged per hour, and at the alarm level (the experiment's decision layer, fitted on its
training runs) false alarms per hour, detection delay, missed and isolated fault episodes;
with the commands that made each column."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fdd.atomic import atomic_path
from fdd.errors import FddError
from fdd.faults.catalog import CLASSES
from fdd.learn.artifacts import Evaluation, Experiment, evaluations, read_experiment
from fdd.learn.evaluate import alarm_rate

DIAGNOSERS = {
    "paper-grouped": "ideal profile, trained on the paper campaign (one room)",
    "magnitudes-grouped": "ideal profile, trained on faults of drawn sizes (magnitudes.yaml; "
    "its 'unseen magnitudes' draw from the same size ranges: new seeds, not new sizes)",
    "paper-perrun-grouped": "ideal profile, trained on the paper campaign in per-run rooms",
    "stretch-paper-grouped": "stretch profile, trained on the paper campaign (per-run rooms)",
    "stretch-robot-grouped": "stretch profile, the paper campaign under the default window "
    "policy (fault_active), a window every second: the diagnoser for a robot (make alarms)",
}
SETS = {
    "fresh": "fresh seeds",
    "layouts": "unseen layouts",
    "magnitudes": "unseen magnitudes",
    "onsets": "mid-run onsets",
    "long": "hours of Normal",
}
MODEL = "xgboost"
# The transfer matrix (make transfer): a diagnoser per training world, each scored unchanged
# on randomised_fresh.yaml's runs simulated in every world.
TRAINED_IN = {
    "ideal-worlds-grouped": "ideal",
    "stretch-worlds-grouped": "stretch",
    "randomised-grouped": "randomised",
    "randomised4x-grouped": "randomised, four times the runs",
    "mixed-worlds-grouped": "randomised plus ideal",
}
WORLDS = {
    "world-ideal": "ideal",
    "world-stretch": "stretch",
    "world-randomised": "randomised (fresh draws)",
    "world-unseen_lidar": "unseen LiDAR (UST-10LX)",
    "world-unseen_base": "unseen base (loaded)",
}


def _cell(value, interval) -> str:
    if value is None:
        return "-"
    if interval is None:
        return f"{value:.2f}"
    return f"{value:.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"


ROWS = ("macro F1", "flagged windows / h", "alarms / h of Normal", "alarm delay (s), median",
        "alarm delay (s), 90th pct", "missed episodes", "isolated episodes")  # fmt: skip


def _column(metrics: dict, intervals: dict, classes: list[str]) -> dict[str, str]:
    """Cells of one column, by row: every class, then ``ROWS``."""
    cells = {}
    for c in classes:
        pc = metrics["per_class"].get(c)
        present = pc is not None and pc.get("support", 1) > 0
        cells[c] = _cell(pc["f1"], intervals["per_class"].get(c)) if present else "-"
    truth = [c for c, pc in metrics["per_class"].items() if pc.get("support", 0) > 0]
    # A set of one true class (hours of Normal) has no meaningful macro-F1.
    cells["macro F1"] = _cell(metrics["macro_f1"], intervals["macro_f1"]) if len(truth) > 1 else "-"
    fa = metrics.get("false_alarms_per_hour")
    cells["flagged windows / h"] = "-" if fa is None else f"{fa:.0f}"
    a = metrics.get("alarms")
    if a is None:  # trained by an fdd without the decision layer
        return cells | dict.fromkeys(ROWS[2:], "-")
    n = a["episodes"]
    cells["alarms / h of Normal"] = alarm_rate(a)
    cells["alarm delay (s), median"] = _f(a["delay_median_s"])
    cells["alarm delay (s), 90th pct"] = _f(a["delay_p90_s"])
    cells["missed episodes"] = f"{a['missed']} of {n}" if n else "-"
    cells["isolated episodes"] = f"{a['isolated']} of {n}" if n else "-"
    return cells


def _f(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


def table(exp: Experiment, evals: dict[str, Evaluation]) -> list[str]:
    classes = [c for c in CLASSES if c in exp.metrics["classes"]]
    test = exp.metrics["test"][MODEL]
    columns = {f"own test ({exp.metrics['n_test_runs']} runs)": _column(
        test, exp.test_intervals(MODEL), classes)}  # fmt: skip
    for label, title in SETS.items():
        if label in evals:
            m = evals[label].metrics["models"][MODEL]
            runs = evals[label].dataset["n_runs"]
            policy = evals[label].dataset["window"]["policy"]
            name = f"{title} ({runs} runs{', every window' if policy != 'pure' else ''})"
            columns[name] = _column(m, m["intervals"], classes)
    rows = [*classes, *ROWS]
    out = ["| | " + " | ".join(columns) + " |", "|---" * (1 + len(columns)) + "|"]
    for r in rows:
        name = f"**{r}**" if r == "macro F1" else r
        out.append(f"| {name} | " + " | ".join(col[r] for col in columns.values()) + " |")
    return out


def sizes(exp: Experiment, evals: dict[str, Evaluation]) -> list[str]:
    """The fault-size regressors' errors (given the true class) on the own test runs and on
    every evaluation that scored them."""
    own = exp.metrics.get("magnitude") or {}
    if not own:
        return []
    scored = {title: evals[label].metrics["magnitude"] for label, title in SETS.items()
              if label in evals and "magnitude" in evals[label].metrics}  # fmt: skip
    head = ["class", "unit", "trained on", "own test: MAE (relative)"]
    head += [f"{t}: MAE (relative)" for t in scored]
    out = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]

    def err(m: dict | None) -> str:
        if not m or "mae" not in m:
            return "-"
        lo, hi = m["scored_on"]
        return f"{m['mae']:.3g} ({100 * m['relative_mae']:.0f} %) on {lo:.3g}-{hi:.3g}"

    for c, m in own.items():
        lo, hi = m["trained_on"]
        cells = [c, m["unit"] or "-", f"{lo:.3g}-{hi:.3g}", err(m)]
        cells += [err(s.get(c)) for s in scored.values()]
        out.append("| " + " | ".join(cells) + " |")
    return ["Fault size (mean absolute error given the true class):", "", *out, ""]


def transfer(artifacts: Path) -> list[str]:
    """The transfer matrix (macro F1 [interval], Normal F1, alarms per hour of Normal driving)
    and the randomised diagnoser per class in every world."""
    found = {}
    for name in TRAINED_IN:
        try:
            found[name] = read_experiment(artifacts / name)
        except FddError:
            continue
    if not found:
        return []
    out = ["## Transfer across worlds (make transfer)", "",
           "Each diagnoser is grouped XGBoost trained on `configs/campaigns/randomised.yaml`'s "
           "scenarios and seeds simulated in its world (`--profile`), its alarm thresholds on "
           "four hours of Normal driving in that world, and scored unchanged with `fdd "
           "evaluate --name world-<profile>` on `randomised_fresh.yaml`'s runs (campaign seed "
           "11000, fault sizes drawn, rooms per run) simulated in every world. Each cell: "
           "macro F1 [95 % run-bootstrap interval]; Normal F1; alarms per hour of Normal "
           "driving.", "",
           "| trained in | " + " | ".join(WORLDS.values()) + " |",
           "|---" * (1 + len(WORLDS)) + "|"]  # fmt: skip
    for name, exp in found.items():
        evals = {e.label: e for e in evaluations(exp)}
        cells = []
        for label in WORLDS:
            if label not in evals:
                cells.append("-")
                continue
            m = evals[label].metrics["models"][MODEL]
            normal = _cell(m["per_class"].get("Normal", {}).get("f1"), None)
            alarms = alarm_rate(m["alarms"]) if m.get("alarms") else "-"
            macro = _cell(m["macro_f1"], m["intervals"]["macro_f1"])
            cells.append(f"{macro}; {normal}; {alarms}")
        out.append(f"| {TRAINED_IN[name]} (`{name}`) | " + " | ".join(cells) + " |")
    rand = found.get("randomised-grouped")
    if rand is not None:
        evals = {e.label: e for e in evaluations(rand)}
        classes = [c for c in CLASSES if c in rand.metrics["classes"]]
        columns = {title: _column(evals[label].metrics["models"][MODEL],
                                  evals[label].metrics["models"][MODEL]["intervals"], classes)
                   for label, title in WORLDS.items() if label in evals}  # fmt: skip
        out += ["", "The randomised diagnoser per class, F1 [95 % interval]:", "",
                "| | " + " | ".join(columns) + " |", "|---" * (1 + len(columns)) + "|"]  # fmt: skip
        for r in (*classes, *ROWS):
            out.append(f"| {r} | " + " | ".join(col[r] for col in columns.values()) + " |")
    return [*out, ""]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    parser.add_argument("--out", type=Path, default=Path("reports/generalisation.md"))
    args = parser.parse_args()
    lines = ["# Does the diagnoser generalise?", "",
             "Grouped XGBoost, F1 per class and macro with 95 % intervals from 2000 bootstrap "
             "resamples of whole runs. Made by `make generalisation`; each column is "
             "`fdd evaluate --exp EXP --data data/gen/<profile>/<set>/raw --name <set>` on a "
             "campaign of `configs/campaigns/` (fresh: paper_fresh, layouts: unseen_layouts, "
             "magnitudes: unseen_magnitudes, onsets: mid_run_onsets, long: long_normal), "
             "simulated with `--profile` of the diagnoser's world. Flagged windows per hour: "
             "windows of the set's Normal runs called a fault, per hour of those runs. Alarms: "
             "the experiment's decision layer (fitted on its training runs, docs/protocol.md) "
             "over every run's windows; false alarms are raises in Normal driving (Normal runs, "
             "and fault runs before the fault), per hour of it, with a run-bootstrap interval, "
             "or with none the rule of three's bound; a fault episode is its scheduled span; "
             "delay from its start to the first alarm of its class; missed: no such alarm; "
             "isolated: its first alarm is of its class.", ""]  # fmt: skip
    found = 0
    for name, what in DIAGNOSERS.items():
        try:
            exp = read_experiment(args.artifacts / name)
        except FddError:
            continue
        found += 1
        evals = {e.label: e for e in evaluations(exp)}
        commit = exp.versions.get("git_commit", "unknown")[:12]
        lines += [f"## {name}: {what}", "", *table(exp, evals), "",
                  f"(trained at commit {commit}; {exp.metrics['n_runs']} runs)", "",
                  *sizes(exp, evals)]  # fmt: skip
    matrix = transfer(args.artifacts)
    lines += matrix
    if not found and not matrix:
        sys.exit(f"error: none of {', '.join([*DIAGNOSERS, *TRAINED_IN])} in "
                 f"{args.artifacts}; run make generalisation or make transfer")  # fmt: skip
    text = "\n".join(lines) + "\n"
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main()
