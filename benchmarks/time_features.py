"""Feature extraction timed over run files in this process: the best of PASSES passes, one
BLAS thread, after one untimed run (imports, numba's cache). The features benchmark runs it
once per code tree (``PYTHONPATH=<tree>/src``), so two commits are timed the same way.

Usage: python benchmarks/time_features.py PASSES FILE [FILE ...]
Prints: windows seconds
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from threadpoolctl import threadpool_limits

from fdd.config.features import load_features_config
from fdd.features.extract import run_windows


def main(passes: int, files: list[Path]) -> tuple[int, float]:
    window = load_features_config().window
    with threadpool_limits(1):
        run_windows(files[0], window)
        best, windows = float("inf"), 0
        for _ in range(passes):
            start = time.perf_counter()
            windows = sum(len(run_windows(p, window)[0]["run_id"]) for p in files)
            best = min(best, time.perf_counter() - start)
    return windows, best


if __name__ == "__main__":
    n, seconds = main(int(sys.argv[1]), [Path(p) for p in sys.argv[2:]])
    print(n, seconds)
