"""Feature extraction speed: windows per second on one core for the full pool."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from trees import run_under, short_commit

from fdd.config.features import load_features_config
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, run_campaign
from fdd.features.extract import run_windows
from fdd.features.pool import pool
from fdd.paths import REPO_ROOT

SCENARIOS = (
    "normal",
    "gaussian_noise",
    "radial_offset_20cm",
    "dropout_high",
    "beam_loss_high",
    "imu_drift",
)
MAP_PART = "scan against the map: residuals and fits per scan"
REPEATS = 3  # passes over the runs; the best counts (this machine's speed varies)
ROUNDS = 3  # with a commit to compare: each tree timed this often, in turns


def _timed(tree: Path, files: list[Path]) -> tuple[int, float]:
    """Windows and the best pass's seconds of ``tree``'s code (its ``src``) over ``files``."""
    windows, seconds = run_under(tree, "time_features.py", str(REPEATS), *map(str, files)).split()
    return int(windows), float(seconds)


def run(machine: str, before: Path | None = None) -> str:
    """``before``: another commit's checkout, timed in turns with this one's on the same runs."""
    sim = load_sim_config()
    specs = plan([(load_scenario(s), 2, 250.0) for s in SCENARIOS], sim, seed=1)
    trees = {"this": REPO_ROOT} | ({"before": before} if before else {})
    with tempfile.TemporaryDirectory() as tmp:
        assert run_campaign(specs, Path(tmp), workers=2).ok
        files = sorted(Path(tmp).glob("scenario=*/*.parquet"))
        best = {name: float("inf") for name in trees}
        for _ in range(ROUNDS if before else 1):  # in turns: a slow spell slows both
            for name, tree in trees.items():
                windows, seconds = _timed(tree, files)
                best[name] = min(best[name], seconds)
        seconds = best["this"]
        window = load_features_config().window
        run_windows(files[0], window)  # imports and numba's cache, before the parts are timed
        parts = [_parts(p, window) for p in files]
    per_run_ms = seconds / len(files) * 1e3
    per_run = {k: sum(p[k] for p in parts) / len(files) for k in parts[0]}
    total = sum(per_run.values())
    cast = per_run[MAP_PART]
    share = f"{cast * 1e3:.0f} ms ({cast / total:.0%} of the parts below)"
    budget = windows / len(files) / 2000
    compared = _before_row(before, windows / best["before"], windows / seconds) if before else ""
    breakdown = "\n".join(
        f"| {k} | {v * 1e3:.0f} ms | {v / total:.0%} |" for k, v in per_run.items()
    )
    return f"""## Feature extraction (`python benchmarks/run.py features`)

The full pool ({len(pool())} features) on {windows} windows of {len(files)} 250 s runs
({", ".join(SCENARIOS)}, 2 runs each), one process, reading included, best of
{REPEATS} passes; {machine}.

| what | measured | target (DESIGN section 7) |
|---|---|---|
| windows per second, one core | **{windows / seconds:,.0f}** | >= 2,000 |
{compared}| time per run ({windows / len(files):.0f} windows on average) | {per_run_ms:.0f} ms | |
| of which the scan against the map (residuals, fits) | {share} | must not dominate |

Where a run's time goes (the same runs, each part timed alone, in the order extraction
meets them; {total * 1e3:.0f} ms per run in all). At 2,000 windows per second a run of
{windows / len(files):.0f} windows has {budget * 1e3:.0f} ms for all of it:

| part | per run | share |
|---|---|---|
{breakdown}
"""


def _before_row(tree: Path, rate: float, now: float) -> str:
    return (
        f"| the same, at commit {short_commit(tree)} (timed in turns with this one, best of "
        f"{ROUNDS} x {REPEATS} passes each) | {rate:,.0f} (this one {now / rate:.2f}x) | |\n"
    )


def _parts(path: Path, window) -> dict[str, float]:
    """Seconds per part of one run's extraction: reading, the costly shared derivations of
    ``Batch`` (each computed once and then read by many features), and everything else."""
    from fdd.features.extract import run_batch
    from fdd.features.pool import compute

    clock = time.perf_counter
    start = clock()
    _, batch, _ = run_batch(path, window)
    out = {"reading the run file, windows, map (cached per room)": clock() - start}
    for label, part in (
        ("PCA of the scans: float64 T x T Gram per window", "gram"),
        ("PCA of the scans: eigh of the 60 x 60 Grams", "pca"),
        (MAP_PART, "map_fit"),
        ("sorted half-blocks (percentiles, histogram)", "halves"),
        ("per-beam window sums (beam mean and std)", "beam_stats"),
        ("second differences (noise estimates)", "second_diff"),
        ("sensor motion: LiDAR odometry, residuals, run baselines (redundancy)", "motion"),
    ):
        start = clock()
        getattr(batch, part)
        out[label] = clock() - start
    start = clock()
    compute(batch)
    out["every other feature (one numpy pass or a few each)"] = clock() - start
    return out
