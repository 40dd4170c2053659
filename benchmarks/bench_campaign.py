"""The paper campaign on 2 workers: wall time, throughput and worker memory."""

from __future__ import annotations

import tempfile
from pathlib import Path

from fdd.config.campaign import load_campaign
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan_campaign, run_campaign
from fdd.paths import CONFIG_DIR

WORKERS = 2


def run(machine: str) -> str:
    campaign_file = CONFIG_DIR / "campaigns" / "paper.yaml"
    specs = plan_campaign(load_campaign(campaign_file), load_sim_config())
    with tempfile.TemporaryDirectory() as tmp:
        report = run_campaign(specs, Path(tmp), workers=WORKERS)
        disk = sum(p.stat().st_size for p in Path(tmp).glob("scenario=*/*.parquet"))
    assert report.ok and report.finished == len(specs), report
    per_core = report.sim_seconds / (report.wall_time * WORKERS)
    return f"""## Paper campaign (`python benchmarks/run.py campaign`)

`configs/campaigns/paper.yaml` simulated from scratch into a temporary folder by
`run_campaign` with a local pool of {WORKERS} worker processes; {machine}.

| what | measured | target (DESIGN section 7) |
|---|---|---|
| runs x simulated time | {report.finished} x 250 s = {report.sim_seconds / 3600:.2f} h | |
| samples | {report.samples:,} | >= 165,052 |
| wall time, {WORKERS} workers | **{report.wall_time:.1f} s** | <= 90 s |
| throughput | {report.samples / report.wall_time:,.0f} samples/s | |
| real-time factor per core | {per_core:.0f}x | >= 150x |
| peak worker RSS (getrusage in each worker) | **{report.peak_worker_rss_mb:.0f} MB** | <= 250 MB |
| disk | {disk / 1e6:.0f} MB ({disk / report.samples / 1e3:.2f} kB per sample) | |
"""
