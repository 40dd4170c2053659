"""Scale: the paper campaign at 1x and 3x its runs on 1 and 2 workers (local pool), the
scheduler's cost per run (a dask LocalCluster against the pool), features at 1x and 3x, and
a projection to 100x on 32 and 256 cores from the measured per-run costs."""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path

from fdd.config.campaign import load_campaign
from fdd.config.features import load_features_config
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan_campaign, run_campaign
from fdd.dataset.store import write_bytes
from fdd.features.extract import extract_features
from fdd.paths import CONFIG_DIR


def multiplied(factor: int):
    """The paper campaign's runs with every scenario's count multiplied by ``factor`` (the
    first runs of each scenario are the campaign's own: run seeds follow the run index)."""
    camp = load_campaign(CONFIG_DIR / "campaigns" / "paper.yaml")
    entries = [
        e.model_copy(update={"runs": factor * (e.runs or load_scenario(e.scenario).runs)})
        for e in camp.scenarios
    ]
    return plan_campaign(camp.model_copy(update={"scenarios": entries}), load_sim_config())


def _children_peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def run(machine: str) -> str:
    rows, sims = [], {}
    window = load_features_config().window
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for factor in (1, 3):
            specs = multiplied(factor)
            for workers in (1, 2):
                out = tmp / f"x{factor}-w{workers}"
                report = run_campaign(specs, out, workers=workers)
                assert report.ok, report
                sims[(factor, workers)] = report
                per_worker = report.samples / report.wall_time / workers
                rows.append(
                    f"| simulate | {factor}x ({len(specs)} runs, {report.samples:,} samples) "
                    f"| {workers} | {report.wall_time:.0f} s | {per_worker:,.0f} samples/s "
                    f"| {report.peak_worker_rss_mb:.0f} MB |"
                )
        one = multiplied(1)
        dask_report = run_campaign(one, tmp / "dask", workers=2, backend="dask")
        assert dask_report.ok
        overhead = (dask_report.wall_time - sims[(1, 2)].wall_time) / len(one)
        files = sorted((tmp / "x3-w2").glob("scenario=*/*.parquet"))
        start = time.perf_counter()
        for k, f in enumerate(files):  # what the parent does per finished run
            write_bytes(tmp / "copy" / f"{k}.parquet", f.read_bytes())
        write_s = (time.perf_counter() - start) / len(files)
        run_mb = sum(f.stat().st_size for f in files) / len(files) / 1e6
        for factor in (1, 3):
            data = tmp / f"x{factor}-w2"
            start = time.perf_counter()
            table = extract_features(data, tmp / f"w{factor}.parquet", window, workers=2)
            seconds = time.perf_counter() - start
            rows.append(
                f"| features | {factor}x ({table.num_rows:,} windows) | 2 | "
                f"{seconds:.0f} s | {table.num_rows / seconds / 2:,.0f} windows/s | "
                f"{_children_peak_mb():.0f} MB (largest child so far) |"
            )
    base = sims[(1, 2)]
    per_run_core_s = base.wall_time * 2 / base.finished  # core-seconds per run, measured
    runs_100x = 100 * base.finished
    projection = []
    for cores in (32, 256):
        compute = runs_100x * per_run_core_s / cores
        parent = runs_100x * write_s  # one process writes every run file
        wall = max(compute, parent) + max(overhead, 0.0) * base.finished  # + start-up
        limit = "the workers" if compute >= parent else "the parent's writes"
        projection.append(
            f"| 100x ({runs_100x:,} runs) | {cores} | {compute / 60:.1f} min | "
            f"{parent / 60:.1f} min | {wall / 60:.1f} min ({limit}) |"
        )
    table = "\n".join(rows)
    proj = "\n".join(projection)
    return f"""## Scale (`python benchmarks/run.py scale`)

The paper campaign (`configs/campaigns/paper.yaml`, 68 runs x 250 s) with every scenario's
runs multiplied; local process pool; {machine}. Memory is the peak RSS of a simulation
worker (`getrusage` in each) and, for features, of the largest child process so far: it
stays flat as the campaign grows, since a worker holds one run and the parent one run's
windows at a time (the features table itself, a few hundred bytes per window, is the only
thing that grows).

| stage | size | workers | wall | per worker | peak memory |
|---|---|---|---|---|---|
{table}

Scheduler cost: the 1x campaign on a dask LocalCluster of 2 workers took
{dask_report.wall_time:.0f} s against {base.wall_time:.0f} s on the pool:
{overhead * 1e3:.0f} ms per run (task submission, pickling the spec, returning the run's
Parquet bytes, cluster start-up spread over the runs).

Projection for 100x the paper campaign from these measurements: {per_run_core_s:.2f}
core-seconds per 250 s run on a worker, and {write_s * 1e3:.0f} ms for the parent to write a
{run_mb:.1f} MB run file (atomically, measured on this disk), which one process does for
every run while the workers simulate, so the slower of the two sets the pace (plus the
scheduler's start-up, taken as the 1x overhead above). Assumed: one core per worker, runs
spread evenly (6,800 runs keep 256 cores busy), the workers' results reaching the parent as
fast as it writes (a dask cluster ships each run's Parquet bytes, {run_mb:.1f} MB, to it), the
run index rewritten at most once a second (9 ms at 7,000 runs), and room for
{base.samples * 100 * 1.36e3 / 1e9:.0f} GB of run files at 1.36 kB per sample.

| campaign | cores | workers' share | parent's writes | wall (projected) |
|---|---|---|---|---|
{proj}

Features and training at 10x the paper's windows: the next section
(`python benchmarks/run.py scale10`).
"""
