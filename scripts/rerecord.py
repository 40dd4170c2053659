"""Record the byte-identity guards for the installed versions, and say what moved.

    python scripts/rerecord.py            # digests and feature reference, written
    python scripts/rerecord.py --check    # what would move, nothing written
    python scripts/rerecord.py --runs     # also simulate the reference runs again
    python scripts/rerecord.py --before data/paper/raw [--after DIR]

The guards (tests/guards.py) are digests of short simulated runs and every feature of the
stored reference runs, each under the library versions tests/data/guards.json names. After an
upgrade (`make lock UPGRADE=...`, `make install`) this prints which digests changed and, per
feature, the largest relative change, then records both for the new versions. The reference
runs are files: they stay as they are unless ``--runs`` (a schema or simulator change meant to
reach the features' inputs) simulates them again, so a simulator upgrade cannot move the feature
reference.

``--before RAW`` measures what the upgrade does to a campaign: RAW simulated under the old
versions (e.g. ``data/paper/raw`` from ``make paper``) against the same campaign simulated
here (``--after``, or simulated now into ``data/rerecord/raw``, emptied first), run by run:
where each run departs, the largest change of its pose and ranges, rows, contact rows and end
reasons (docs/dataset.md, "Upgrades").
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.atomic import atomic_path, write_text
from fdd.paths import CONFIG_DIR, REPO_ROOT

sys.path.insert(0, str(REPO_ROOT))  # tests.guards, beside this script's compare_datasets

from compare_datasets import print_sizes, run_changes

from tests.guards import (
    GUARD_RUNS,
    PACKAGES,
    RECORD,
    REFERENCE,
    REFERENCE_RUNS,
    covered,
    digest,
    installed,
    reference_frame,
    simulate,
    simulate_reference_runs,
)


def digest_changes(old: dict[str, str]) -> dict[str, str]:
    """Every guarded run's digest here, after printing which of them moved."""
    new = {}
    for run in GUARD_RUNS:
        result = simulate(run)
        if not covered(run, result):
            print(f"  {run.key}: no longer exercises {run.covers}: choose another run")
        new[run.key] = digest(result.columns)
        state = "new" if run.key not in old else "same" if old[run.key] == new[run.key] else "moved"
        print(f"  {run.key}: {state} ({new[run.key]}, {result.end_reason}, {result.n_rows} rows)")
    return new


def feature_changes(old: pd.DataFrame, new: pd.DataFrame) -> None:
    """Per feature, the largest change relative to the reference's value (or its scale)."""
    from fdd.features.pool import pool

    key = ["reference_run", "window_start"]
    both = (
        old[key]
        .reset_index(names="i_old")
        .merge(new[key].reset_index(names="i_new"), on=key, how="outer", indicator=True)
    )
    if (both["_merge"] != "both").any():
        print(f"  the windows changed: {len(old)} recorded, {len(new)} now; compared where both")
    both = both[both["_merge"] == "both"]
    old = old.loc[both["i_old"]].reset_index(drop=True)
    new = new.loc[both["i_new"]].reset_index(drop=True)
    rows = []
    for name in pool():
        if name not in old:
            rows.append((np.inf, name, "new"))
            continue
        a, b = old[name].to_numpy(float), new[name].to_numpy(float)
        diff = np.abs(a - b)
        rel = np.nanmax(diff / np.maximum(np.abs(a), 1e-12), initial=0.0)  # the guard's atol
        if np.any(np.isnan(a) != np.isnan(b)):
            rel = np.inf
        rows.append((rel, name, f"{rel:.3g} (absolute {np.nanmax(diff, initial=0.0):.3g})"))
    moved = sorted((r for r in rows if r[0] > 0), reverse=True)
    print(f"  {len(moved)} of {len(rows)} features moved" + (", the 25 largest:" if moved else ""))
    for _, name, text in moved[:25]:
        print(f"  {name}: largest relative change {text}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="say what moved, write nothing")
    parser.add_argument("--runs", action="store_true", help="simulate the reference runs again")
    parser.add_argument("--before", type=Path, help="a campaign simulated under the old versions")
    parser.add_argument("--after", type=Path, help="the same campaign under these versions")
    parser.add_argument("--campaign", type=Path, default=CONFIG_DIR / "campaigns" / "paper.yaml")
    args = parser.parse_args()
    for option, folder in (("--before", args.before), ("--after", args.after)):
        if folder is not None and not (folder / "runs.parquet").exists():
            parser.error(f"{option} {folder}: no simulated campaign there (no runs.parquet)")
    record = json.loads(RECORD.read_text())
    versions = installed(sorted(set().union(*PACKAGES.values())))
    print("installed:", ", ".join(f"{k} {v}" for k, v in versions.items()))

    print(f"simulation digests (recorded under {record['simulation']['versions']}):")
    digests = digest_changes(record["simulation"]["digests"])

    runs = REFERENCE_RUNS
    with tempfile.TemporaryDirectory() as tmp:
        if args.runs:
            runs = Path(tmp) / "runs"
            simulate_reference_runs(runs)
        print(f"features of {runs.name} (recorded under {record['features']['versions']}):")
        frame = reference_frame(runs)
        feature_changes(pd.read_parquet(REFERENCE), frame)
        if not args.check:
            if args.runs:
                shutil.rmtree(REFERENCE_RUNS, ignore_errors=True)
                shutil.copytree(runs, REFERENCE_RUNS)
            with atomic_path(REFERENCE) as tmp_reference:
                frame.to_parquet(tmp_reference, index=False)
            record = {
                part: {"versions": installed(PACKAGES[part])} for part in ("simulation", "features")
            }
            record["simulation"]["digests"] = digests
            write_text(RECORD, json.dumps(record, indent=2) + "\n")
            print(f"recorded: {RECORD.relative_to(REPO_ROOT)}, {REFERENCE.relative_to(REPO_ROOT)}")

    if args.before:
        after = args.after or REPO_ROOT / "data" / "rerecord" / "raw"
        if args.after is None:
            _simulate_campaign(args.campaign, after)
        changes = run_changes(args.before, after)
        print(f"{args.before} -> {after}: {len(changes)} runs differ")
        print_sizes(changes)
    return 0


def _simulate_campaign(campaign: Path, out: Path) -> None:
    from fdd.dataset.batch import plan_request, run_campaign

    specs = plan_request(campaign=campaign)
    print(f"simulating {campaign.name} ({len(specs)} runs) into {out}, emptied first")
    shutil.rmtree(out, ignore_errors=True)  # its runs' config hashes name no library version
    report = run_campaign(specs, out)
    if not report.ok:
        raise SystemExit(f"runs failed: {report.failed}")


if __name__ == "__main__":
    sys.exit(main())
