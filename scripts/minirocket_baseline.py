"""MiniRocket on the raw window signals under an experiment's grouped protocol (same windows,
test runs and folds), written to <artifacts>/<exp>/baseline-minirocket.json: Table IV's row
for a general time-series classifier, with its fit and inference times
(`fdd.learn.baseline`)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from fdd.atomic import atomic_path
from fdd.errors import FddError
from fdd.features.extract import default_features_path
from fdd.features.table import META, read_table
from fdd.learn.artifacts import read_experiment
from fdd.learn.baseline import run_baseline

OUT = "baseline-minirocket.json"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--exp", required=True, help="experiment name in --artifacts")
    parser.add_argument("--data", type=Path, required=True, help="its run files")
    parser.add_argument("--features", type=Path, help="its features table (default: beside data)")
    parser.add_argument("--artifacts", type=Path, default=Path("artifacts"))
    args = parser.parse_args()
    start = time.perf_counter()
    try:
        exp = read_experiment(args.artifacts / args.exp)
        table = read_table(args.features or default_features_path(args.data))
        if table.window != exp.window:
            raise FddError(f"the features table's windows {table.window} are not the "
                           f"experiment's {exp.window}")  # fmt: skip
        frame = table.frame[list(META)]
        result = run_baseline(exp, frame, args.data, on_step=lambda s: print(s, flush=True))
    except FddError as exc:
        sys.exit(f"error: {exc}")
    result["wall_s"] = time.perf_counter() - start
    path = args.artifacts / args.exp / OUT
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(result, indent=1, sort_keys=True))
    t, f = result["test"], result["folds"]
    lo, hi = t["intervals"]["macro_f1"]
    print(f"MiniRocket on {args.exp}: CV {f['macro_f1_mean']:.2f} ± {f['macro_f1_std']:.2f}, "
          f"test {t['macro_f1']:.2f} [{lo:.2f}, {hi:.2f}]; final fit {result['fit_s']:.0f} s, "
          f"{result['predict_ms_per_window']:.2f} ms per window -> {path}")  # fmt: skip


if __name__ == "__main__":
    main()
