"""How a feature is distributed in each scenario's windows (docs/features.md quotes these).

    python scripts/feature_quantiles.py data/stretch/features/windows.parquet \
        --feature lidar_dead_beams [--feature ...] [--scenario normal ...]

Per feature and scenario, over the windows wholly inside the scenario's class (a fault run's
windows with the fault active throughout, a Normal run's all): the count, the minimum, the
1st, 5th, 50th, 95th and 99th percentiles and the maximum.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

QUANTILES = (1, 5, 50, 95, 99)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("features", type=Path, help="a windows file of fdd features")
    parser.add_argument("--feature", action="append", required=True, help="repeatable")
    parser.add_argument("--scenario", action="append", help="only these (repeatable)")
    args = parser.parse_args()
    try:
        columns = pq.read_schema(args.features).names
    except (OSError, ValueError) as exc:
        sys.exit(f"feature_quantiles: {args.features}: {exc}")
    unknown = sorted(set(args.feature) - set(columns))
    if unknown:
        sys.exit(f"feature_quantiles: not in {args.features}: {', '.join(unknown)}")
    meta = ["scenario", "label", "fault_fraction"]
    table = pq.read_table(args.features, columns=meta + args.feature).to_pandas()
    normal = table.label == "Normal"
    pure = np.where(normal, table.fault_fraction == 0.0, table.fault_fraction == 1.0)
    table = table[pure]
    scenarios = args.scenario or sorted(table.scenario.unique())
    head = " | ".join(f"p{q}" for q in QUANTILES)
    print(f"| feature | scenario | windows | min | {head} | max |")
    print("|---|---|---|---|" + "---|" * len(QUANTILES) + "---|")
    for name in args.feature:
        for scenario in scenarios:
            v = table.loc[table.scenario == scenario, name].to_numpy(dtype=float)
            v = v[np.isfinite(v)]
            if not len(v):
                print(f"| {name} | {scenario} | 0 | - |" + " - |" * len(QUANTILES) + " - |")
                continue
            qs = " | ".join(f"{x:.4g}" for x in np.percentile(v, QUANTILES))
            print(f"| {name} | {scenario} | {len(v)} | {v.min():.4g} | {qs} | {v.max():.4g} |")


if __name__ == "__main__":
    main()
