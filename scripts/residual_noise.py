"""How noisy each cross-check residual is, and how far a fault's onset moves it
(docs/features.md, "Cross-checks between the sensors' estimates of the motion").

    python scripts/residual_noise.py data/physical/raw [--scenario normal ...]

Per scenario of a run folder, over its runs: each residual's spread over its valid rows
(median over the runs, from 10 s on, after AMCL and the first scans settle), and its shift:
the mean over the rows from 10 s after the fault's first onset minus the mean of the rows
between 10 s and the onset, median and range over the runs. A run without an onset after 10 s
(no fault, a fault from the start, or one that ended before its onset) is cut at 100 s, the
physical campaign's onset time, so Normal's shifts show how far a healthy run's residual
wanders on its own.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from fdd.dataset.store import read_metadata, read_run
from fdd.errors import FddError
from fdd.features.extract import READ, scan_map_of, signals_of
from fdd.features.motion import RESIDUALS, MotionState, column, motion_signals

SETTLE = 10.0  # s after the start, and after an onset, left out
CUT = 100.0  # s: where a run without an onset is cut


def residuals_of(path: Path) -> tuple[np.ndarray, dict[str, np.ndarray], float]:
    """A run's row times, its residuals by name, and the time its fault began (``CUT`` without
    one)."""
    meta = read_metadata(path)
    table = read_run(path, list(READ))
    scans = table.column("ranges").combine_chunks().values.to_numpy().reshape(len(table), -1)
    cols = signals_of(table)
    scan_map = scan_map_of(meta)
    out, _ = motion_signals(
        cols, scans, scan_map.angles, scan_map.laser, meta.range_max, MotionState()
    )
    onsets = [f["phases"][0][0] for f in meta.faults if f["phases"]]
    onset = min(onsets) if onsets and min(onsets) > SETTLE else CUT
    return cols["t"], {k: out[column(k)] for k in RESIDUALS}, onset


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("raw", type=Path, help="a folder of run files (scenario=*/...)")
    parser.add_argument("--scenario", action="append", help="only these (repeatable)")
    args = parser.parse_args()
    folders = sorted(args.raw.glob("scenario=*"))
    if args.scenario:
        folders = [f for f in folders if f.name.split("=", 1)[1] in args.scenario]
    if not folders:
        sys.exit(f"residual_noise: no scenario folders under {args.raw}")
    print("| scenario | residual | runs | row spread | shift: median [min, max] |")
    print("|---|---|---|---|---|")
    for folder in folders:
        spreads: dict[str, list[float]] = {k: [] for k in RESIDUALS}
        shifts: dict[str, list[float]] = {k: [] for k in RESIDUALS}
        for path in sorted(folder.glob("*.parquet")):
            try:
                t, residuals, onset = residuals_of(path)
            except FddError as exc:
                sys.exit(f"residual_noise: {path}: {exc}")
            for name, r in residuals.items():
                ok = np.isfinite(r) & (t >= SETTLE)
                before, after = ok & (t < onset), ok & (t >= onset + SETTLE)
                if before.sum() > 1:
                    spreads[name].append(float(r[before].std()))
                if before.any() and after.any():
                    shifts[name].append(float(r[after].mean() - r[before].mean()))
        scenario = folder.name.split("=", 1)[1]
        for name in RESIDUALS:
            s, d = np.array(spreads[name]), np.array(shifts[name])
            spread = f"{np.median(s):.4f}" if len(s) else "-"
            shift = f"{np.median(d):+.4f} [{d.min():+.4f}, {d.max():+.4f}]" if len(d) else "-"
            print(f"| {scenario} | {name} | {len(s)} | {spread} | {shift} |")


if __name__ == "__main__":
    main()
