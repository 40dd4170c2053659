"""Where a diagnoser trained on randomised worlds holds (issue 29, docs/realism.md "Its
envelope"): one evaluation's runs split by each parameter their world drew (thirds of the
runs in the order of the drawn value), macro F1 and Normal F1 in each third with 95 %
run-bootstrap intervals. A parameter whose thirds differ is one the diagnoser's accuracy
depends on inside its range.

Usage: python scripts/envelope.py --exp artifacts/randomised-grouped --name world-randomised
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fdd.atomic import atomic_path
from fdd.learn.artifacts import read_evaluation, read_experiment
from fdd.learn.evaluate import classification_metrics, run_bootstrap

MODEL = "xgboost"
PARTS = 3


def _f1(windows, classes: list[str]) -> tuple[float, list[float], float | None]:
    """Macro F1, its interval, and Normal's F1 over ``windows`` (predictions rows)."""
    truth, pred = windows["label"].to_numpy(), windows["predicted"].to_numpy()
    scores = windows[[f"score_{c}" for c in classes]].to_numpy()
    m = classification_metrics(truth, pred, scores, classes)
    ci = run_bootstrap(truth, pred, windows["run_id"].to_numpy(), classes)["macro_f1"]
    normal = m["per_class"].get("Normal", {})
    return m["macro_f1"], ci, normal.get("f1") if normal.get("support") else None


def envelope(exp_dir: Path, name: str) -> list[str]:
    exp = read_experiment(exp_dir)
    ev = read_evaluation(exp.path / "eval" / name)
    classes = ev.metrics["classes"]
    p = ev.predictions
    p = p[p["model"] == MODEL]
    drawn = {r["run_id"]: r.get("drawn", {}) for r in ev.dataset["runs"]}
    paths = sorted({k for d in drawn.values() for k in d})
    if not paths:
        raise SystemExit(f"error: {ev.path}: its runs drew nothing (not a randomised profile)")
    runs = np.array(sorted(drawn))
    head = ["| parameter | " + " | ".join(f"{k + 1}/3 of the runs: drawn, macro F1, Normal F1"
                                           for k in range(PARTS)) + " |",
            "|---" * (1 + PARTS) + "|"]  # fmt: skip
    rows = []
    for path in paths:
        values = np.array([drawn[r].get(path, np.nan) for r in runs])
        order = np.argsort(values, kind="stable")
        cells = []
        for part in np.array_split(order, PARTS):
            ids = set(runs[part])
            f1, ci, normal = _f1(p[p["run_id"].isin(ids)], classes)
            lo, hi = values[part].min(), values[part].max()
            nf = "-" if normal is None else f"{normal:.2f}"
            cells.append(f"{lo:.3g}-{hi:.3g}: {f1:.2f} [{ci[0]:.2f}, {ci[1]:.2f}], {nf}")
        rows.append(f"| `{path}` | " + " | ".join(cells) + " |")
    f1, ci, normal = _f1(p, classes)
    return [f"# Envelope of {exp.path.name} on {name}", "",
            f"{len(runs)} runs, {len(p)} windows; all of them: macro F1 {f1:.2f} "
            f"[{ci[0]:.2f}, {ci[1]:.2f}], Normal F1 {normal:.2f}. Each parameter's runs in "
            f"thirds by the value their world drew (`python scripts/envelope.py --exp "
            f"{exp_dir} --name {name}`); F1 with 95 % run-bootstrap intervals.", "",
            *head, *rows, ""]  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--exp", type=Path, required=True, help="experiment folder")
    parser.add_argument("--name", required=True, help="evaluation name (fdd evaluate --name)")
    parser.add_argument("--out", type=Path, default=None, help="Markdown file (default: print)")
    args = parser.parse_args()
    text = "\n".join(envelope(args.exp, args.name))
    if args.out:
        with atomic_path(args.out) as tmp:
            tmp.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
