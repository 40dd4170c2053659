"""Compile fdd's numba kernels into their on-disk cache (``make install`` runs it).

The kernels (the simulation's LiDAR, AMCL and navigation loops; the features' scan matching,
scan against the map, per-scan statistics and run baselines) compile on first use, about 30 s
on a 2-core machine, and every process after that loads them from the cache beside their
sources in well under a second. One short
run under the ideal profile and one under stretch, each taken through feature extraction,
reach every kernel with the argument types a campaign gives them, so a machine pays the
compilation once at install, not in the first campaign's workers or in each test worker.

Usage: python -m fdd.precompile
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

# Seven seconds at 10 Hz: one 60-sample window.
DURATION_S = 7.0


def main() -> None:
    from fdd.config.features import load_features_config
    from fdd.config.scenario import load_scenario
    from fdd.config.sim import load_sim_config
    from fdd.dataset.batch import plan, simulate_run
    from fdd.errors import FddError
    from fdd.features.extract import run_windows

    start = time.perf_counter()
    window = load_features_config().window
    with tempfile.TemporaryDirectory() as tmp:
        for profile in ("ideal", "stretch"):
            sim = load_sim_config(profile=profile)
            (spec,) = plan([(load_scenario("normal"), 1, DURATION_S)], sim, seed=0)
            outcome = simulate_run(spec)
            if not outcome.ok:
                raise FddError(f"precompile: the {profile} run failed:\n{outcome.error}")
            path = Path(tmp) / f"{profile}.parquet"
            path.write_bytes(outcome.data)
            run_windows(path, window)
    print(f"numba kernels compiled and cached in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
