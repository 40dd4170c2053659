"""Are two datasets the same data? Compares every run file's columns (values and types) and,
optionally, two features tables, ignoring key-value metadata (provenance, config hashes).

    python scripts/compare_datasets.py RAW_A RAW_B [--features WINDOWS_A WINDOWS_B] [--sizes]

Exit code 0 when identical, 1 otherwise; one line per difference. Used to prove that a
refactoring changed no data (the same seeds give the same rows). ``--sizes`` also says, per run
that differs, by how much: where it first departs and first touches a wall, the largest change
of the ground-truth pose and of the ranges over the rows both have, and rows, contact rows and
end reasons on each side (how `scripts/rerecord.py --before` measures an upgrade).
"""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from fdd.dataset.store import read_metadata


def _table(path: Path):
    table = pq.read_table(path)
    return table.replace_schema_metadata(None)


def compare_runs(a: Path, b: Path) -> list[str]:
    files_a = {p.relative_to(a) for p in a.glob("scenario=*/*.parquet")}
    files_b = {p.relative_to(b) for p in b.glob("scenario=*/*.parquet")}
    out = [f"only in {a}: {p}" for p in sorted(files_a - files_b)]
    out += [f"only in {b}: {p}" for p in sorted(files_b - files_a)]
    for rel in sorted(files_a & files_b):
        ta, tb = _table(a / rel), _table(b / rel)
        if ta.schema != tb.schema:
            out.append(f"{rel}: schemas differ")
        elif not ta.equals(tb):
            bad = [n for n in ta.column_names if not ta.column(n).equals(tb.column(n))]
            out.append(f"{rel}: columns differ: {', '.join(bad)}")
    print(f"{len(files_a & files_b)} run files compared", file=sys.stderr)
    return out


def run_changes(a: Path, b: Path) -> list[dict]:
    """How far each run file present in both folders moved from ``a`` to ``b`` (identical runs
    are left out)."""
    out = []
    for rel in sorted({p.relative_to(a) for p in a.glob("scenario=*/*.parquet")}):
        if not (b / rel).exists() or _table(a / rel).equals(_table(b / rel)):
            continue
        ta, tb = pq.read_table(a / rel), pq.read_table(b / rel)
        ma, mb = read_metadata(a / rel), read_metadata(b / rel)
        n = min(ta.num_rows, tb.num_rows)
        col = functools.partial(_head, n=n)
        step = np.hypot(col(ta, "gt_x") - col(tb, "gt_x"), col(ta, "gt_y") - col(tb, "gt_y"))
        yaw = np.abs(np.angle(np.exp(1j * (col(ta, "gt_yaw") - col(tb, "gt_yaw")))))
        ra, rb = (t.column("ranges").combine_chunks().values.to_numpy() for t in (ta, tb))
        width = len(ra) // ta.num_rows
        dr = np.abs(ra[: n * width] - rb[: n * width]).reshape(n, width)
        differs = dr.max(axis=1) > 0
        for name in ta.column_names:
            if name not in ("ranges", "labels"):
                x, y = col(ta, name), col(tb, name)
                differs |= (x != y) & ~(_isnan(x) & _isnan(y))
        rows = np.flatnonzero(differs)
        touch = np.flatnonzero(col(ta, "collision") | col(tb, "collision"))
        out.append(
            {
                "run": str(rel.stem),
                "departs_s": float(col(ta, "t")[rows[0]]) if len(rows) else None,
                "contact_s": float(col(ta, "t")[touch[0]]) if len(touch) else None,
                "pose_m": float(step.max()),
                "yaw_rad": float(yaw.max()),
                "ranges_m": float(dr.max()),
                "rows": (ta.num_rows, tb.num_rows),
                "contact_rows": (ma.contact_rows, mb.contact_rows),
                "end": (ma.end_reason, mb.end_reason),
            }
        )
    return out


def _head(table, name: str, n: int) -> np.ndarray:
    return table.column(name).to_numpy()[:n]


def _isnan(x: np.ndarray) -> np.ndarray:
    return np.isnan(x) if x.dtype.kind == "f" else np.zeros(len(x), dtype=bool)


def print_sizes(changes: list[dict]) -> None:
    print(
        "run | departs at (s) | first contact (s) | max pose change (m) | max yaw change (rad) "
        "| max range change (m) | rows | contact rows | end"
    )
    for c in changes:
        departs, contact = (
            "-" if c[k] is None else f"{c[k]:.1f}" for k in ("departs_s", "contact_s")
        )
        pair = " -> ".join
        print(
            f"{c['run']} | {departs} | {contact} | {c['pose_m']:.3g} | {c['yaw_rad']:.3g} | "
            f"{c['ranges_m']:.3g} | {pair(map(str, c['rows']))} | "
            f"{pair(map(str, c['contact_rows']))} | {pair(c['end'])}"
        )


def compare_features(a: Path, b: Path) -> list[str]:
    ta, tb = _table(a), _table(b)
    if ta.column_names != tb.column_names:
        return [f"features: columns differ ({set(ta.column_names) ^ set(tb.column_names)})"]
    bad = [n for n in ta.column_names if not ta.column(n).equals(tb.column(n))]
    print(f"features: {ta.num_rows} windows x {ta.num_columns} columns compared", file=sys.stderr)
    return [f"features: columns differ: {', '.join(bad)}"] if bad else []


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("raw_a", type=Path)
    parser.add_argument("raw_b", type=Path)
    parser.add_argument("--features", nargs=2, type=Path, metavar=("WINDOWS_A", "WINDOWS_B"))
    parser.add_argument("--sizes", action="store_true", help="how far each differing run moved")
    args = parser.parse_args()
    diffs = compare_runs(args.raw_a, args.raw_b)
    if args.sizes:
        print_sizes(run_changes(args.raw_a, args.raw_b))
    if args.features:
        diffs += compare_features(*args.features)
    for d in diffs:
        print(d)
    print("identical" if not diffs else f"{len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
