"""A fresh worker's first run against its second, in this process: the imports and any
compiled kernels' cache loads are what the first pays beyond the second. The startup
benchmark runs it once per code tree (``PYTHONPATH=<tree>/src``) in a new process each time,
as a batch worker starts.

Usage: python benchmarks/time_startup.py PROFILE SECONDS
Prints: first_simulate second_simulate first_features second_features (s)
"""

from __future__ import annotations

import time

START = time.perf_counter()  # before fdd is imported

import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402


def main(profile: str, seconds: float) -> list[float]:
    from fdd.config.features import load_features_config
    from fdd.config.scenario import load_scenario
    from fdd.config.sim import load_sim_config
    from fdd.dataset.batch import plan, simulate_run

    (spec,) = plan(
        [(load_scenario("normal"), 1, seconds)], load_sim_config(profile=profile), seed=0
    )
    times, begin = [], START
    for _ in range(2):
        outcome = simulate_run(spec)
        assert outcome.ok, outcome.error
        times.append(time.perf_counter() - begin)
        begin = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "run.parquet"
        path.write_bytes(outcome.data)
        window = load_features_config().window
        for _ in range(2):
            begin = time.perf_counter()
            from fdd.features.extract import run_windows  # the first pass pays its import

            run_windows(path, window)
            times.append(time.perf_counter() - begin)
    return times


if __name__ == "__main__":
    print(*(f"{t:.3f}" for t in main(sys.argv[1], float(sys.argv[2]))))
