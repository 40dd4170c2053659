"""Bags for the Foxglove check (``scripts/foxglove/read.mjs``): one stretch run with full dropout
(every REP 117 code but "too close"), exported for Humble and Jazzy, and the /scan_filtered
ranges each scan must carry, as JSON.

    python scripts/foxglove/make_bags.py OUT
    cp scripts/foxglove/read.mjs OUT && cd OUT
    npm install @mcap/core @mcap/support @foxglove/rosmsg @foxglove/rosmsg2-serialization
    node read.mjs .
"""

from __future__ import annotations

import argparse
import json
import shutil
from pathlib import Path

import numpy as np

from fdd import rep117
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, run_campaign
from fdd.dataset.store import read_run
from fdd.ros.to_bag import export_run
from fdd.sim.lidar import logged_indices


def _text(v: float) -> float | str:
    return "nan" if np.isnan(v) else "inf" if v == np.inf else "-inf" if v == -np.inf else float(v)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path)
    out = parser.parse_args().out
    for sub in ("raw", "bags"):
        shutil.rmtree(out / sub, ignore_errors=True)
    sim = load_sim_config(profile="stretch")
    specs = plan([(load_scenario("dropout_full"), 1, 16.0)], sim, seed=3)
    if not run_campaign(specs, out / "raw", workers=1).ok:
        raise SystemExit("the run failed")
    (run,) = (out / "raw").glob("scenario=*/*.parquet")
    table = read_run(run)
    ranges = np.stack(table.column("ranges").to_numpy(zero_copy_only=False))
    codes = np.stack(table.column("range_code").to_numpy(zero_copy_only=False))
    published = rep117.published(ranges, codes)
    expected = {
        "logged": logged_indices(sim.lidar.n_beams, sim.lidar.n_logged).tolist(),
        "rows": [[_text(v) for v in row] for row in published],
        "codes": np.bincount(codes.ravel(), minlength=4).tolist(),
    }
    (out / "expected.json").write_text(json.dumps(expected))
    for distro in ("humble", "jazzy"):
        print(export_run(run, out / "bags" / distro, distro=distro))


if __name__ == "__main__":
    main()
