"""Are two datasets the same data? Compares every run file's columns (values and types) and,
optionally, two features tables, ignoring key-value metadata (provenance, config hashes).

    python scripts/compare_datasets.py RAW_A RAW_B [--features WINDOWS_A WINDOWS_B]

Exit code 0 when identical, 1 otherwise; one line per difference. Used to prove that a
refactoring changed no data (the same seeds give the same rows).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pyarrow.parquet as pq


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
    args = parser.parse_args()
    diffs = compare_runs(args.raw_a, args.raw_b)
    if args.features:
        diffs += compare_features(*args.features)
    for d in diffs:
        print(d)
    print("identical" if not diffs else f"{len(diffs)} differences")
    return 1 if diffs else 0


if __name__ == "__main__":
    sys.exit(main())
