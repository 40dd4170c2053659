"""Many runs: plan them from scenarios or a campaign, run them in parallel, store them safely.

Each run is a pure function of its ``RunSpec`` (configs + seed), so a local process pool and a
dask.distributed cluster give the same files. Workers return Parquet bytes; only this process
writes, atomically, so a killed worker can leave nothing behind that looks complete.
"""

from __future__ import annotations

import hashlib
import re
import time
import traceback
import zlib
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fdd.cluster import map_unordered
from fdd.config.campaign import CampaignConfig, load_campaign
from fdd.config.randomise import draw_world
from fdd.config.scenario import ScenarioConfig, load_scenario
from fdd.config.sim import SimConfig, load_sim_config
from fdd.dataset.schema import (
    SCHEMA_VERSION,
    RunMetadata,
    SchemaVersionError,
    canonical_json,
    to_table,
)
from fdd.dataset.store import (
    RunIndex,
    clean_partials,
    parquet_bytes,
    read_metadata,
    run_path,
    write_bytes,
)
from fdd.errors import ConfigError, DataContractError
from fdd.provenance import provenance
from fdd.threads import default_workers, one_thread_per_child

BACKENDS = ("pool", "dask")
RUN_ID_PREFIX = re.compile(r"[A-Za-z0-9._-]*")


def run_seed(campaign_seed: int, scenario: str, index: int) -> int:
    """The seed of run ``index`` of ``scenario``: independent across scenarios and indices."""
    entropy = [campaign_seed, zlib.crc32(scenario.encode()), index]
    words = np.random.SeedSequence(entropy).generate_state(2, np.uint32)
    return int(words[0]) << 31 | int(words[1]) >> 1  # 62 bits: fits an int64 column


@dataclass(frozen=True)
class RunSpec:
    """Everything one run depends on; its hash decides whether a stored run is still valid."""

    run_id: str
    scenario: ScenarioConfig
    index: int
    seed: int
    duration: float
    layout_seed: int | None
    sim: SimConfig
    provenance: dict[str, str] = field(compare=False, hash=False)

    @property
    def config_hash(self) -> str:
        payload = {
            "schema_version": SCHEMA_VERSION,
            "scenario": self.scenario.model_dump(mode="json", by_alias=True),
            "sim": self.sim.model_dump(mode="json"),
            "duration": self.duration,
            "seed": self.seed,
            "layout_seed": self.layout_seed,
        }
        return hashlib.sha256(canonical_json(payload).encode()).hexdigest()[:16]


def plan(
    entries: Iterable[tuple[ScenarioConfig, int, float]],
    sim: SimConfig,
    *,
    seed: int,
    layout: str = "fixed",
    prefix: str = "",
) -> list[RunSpec]:
    """Run specs for (scenario, runs, duration) entries; run ids are
    ``<prefix><scenario>-<index>``.

    A randomised profile's parameters are drawn here, from each run's seed. The prefix is not
    part of what a run depends on (its seed and config hash): it keeps the runs of one
    campaign simulated under two profiles apart in one folder.
    """
    prov = provenance()
    specs = []
    for scenario, runs, duration in entries:
        for index in range(runs):
            s = run_seed(seed, scenario.name, index)
            specs.append(
                RunSpec(
                    run_id=f"{prefix}{scenario.name}-{index:04d}",
                    scenario=scenario,
                    index=index,
                    seed=s,
                    duration=float(duration),
                    layout_seed=s if layout == "per_run" else sim.room.layout_seed,
                    sim=draw_world(sim, s),
                    provenance=prov,
                )
            )
    return specs


def plan_campaign(
    campaign: CampaignConfig,
    sim: SimConfig | None = None,
    *,
    runs: int | None = None,
    duration: float | None = None,
    seed: int | None = None,
    prefix: str = "",
) -> list[RunSpec]:
    """A campaign's runs; ``runs``, ``duration`` and ``seed`` override the file's, and
    ``sim`` the config of its profile (``configs/sim.yaml`` under ``campaign.profile``);
    ``prefix`` goes before every run id."""
    sim = sim or load_sim_config(profile=campaign.profile)
    entries = []
    for e in campaign.scenarios:
        scenario = load_scenario(e.scenario)
        d = duration or e.duration or campaign.duration or scenario.duration
        entries.append((scenario, runs or e.runs or scenario.runs, d))
    seed = campaign.seed if seed is None else seed
    return plan(entries, sim, seed=seed, layout=campaign.layout, prefix=prefix)


def plan_request(
    *,
    faults: list[str] | None = None,
    campaign: Path | None = None,
    runs: int | None = None,
    duration: float | None = None,
    seed: int | None = None,
    sim_config: Path | None = None,
    profile: str | None = None,
    prefix: str = "",
) -> list[RunSpec]:
    """The runs of a ``fdd simulate`` request: a campaign file, or named scenarios.

    ``profile`` overrides a campaign's; without a campaign it defaults to ``ideal``.
    ``prefix`` goes before every run id (which names its file).
    """
    if (campaign is None) == (not faults):
        raise ConfigError("--fault: give either --fault (one or more) or --campaign")
    if not RUN_ID_PREFIX.fullmatch(prefix):
        raise ConfigError(
            f"--id-prefix {prefix!r}: letters, digits, '.', '_' and '-' only (it starts every "
            "run id and so every run's file name)"
        )
    if campaign is not None:
        camp = load_campaign(campaign)
        sim = load_sim_config(sim_config, profile=profile or camp.profile)
        return plan_campaign(camp, sim, runs=runs, duration=duration, seed=seed, prefix=prefix)
    sim = load_sim_config(sim_config, profile=profile or "ideal")
    scenarios = [load_scenario(name) for name in faults]
    entries = [(s, runs or s.runs, duration or s.duration) for s in scenarios]
    return plan(entries, sim, seed=seed or 0, prefix=prefix)


def campaign_runs(campaign: Path, data: Path) -> list[str]:
    """The run ids of ``campaign``, each checked to be finished in ``data`` with the config
    hash the campaign plans today (same seed, duration, scenario, profile and sim config)."""
    from fdd.dataset.info import finished_runs

    specs = plan_campaign(load_campaign(campaign))
    stored = {r["run_id"]: r["config_hash"] for r in finished_runs(data)}
    missing = [s.run_id for s in specs if s.run_id not in stored]
    if missing:
        raise DataContractError(
            f"{campaign} plans {len(specs)} runs; {len(missing)} are not finished in {data} "
            f"({_some(missing)}); simulate the campaign into that folder first"
        )
    changed = [s.run_id for s in specs if stored[s.run_id] != s.config_hash]
    if changed:
        raise DataContractError(
            f"{campaign}: {len(changed)} of its {len(specs)} runs in {data} were simulated with "
            f"another seed, duration or config ({_some(changed)}); rerun `fdd simulate "
            f"--campaign {campaign} --out {data} --overwrite`, or train on another folder"
        )
    return [s.run_id for s in specs]


def _some(ids: list[str], n: int = 5) -> str:
    return ", ".join(ids[:n]) + (f" and {len(ids) - n} more" if len(ids) > n else "")


@dataclass(frozen=True)
class RunOutcome:
    run_id: str
    ok: bool
    data: bytes | None  # the Parquet file
    rows: int
    wall_time: float
    end_reason: str
    error: str  # a traceback summary when the run failed
    peak_rss_mb: float = 0.0  # the worker process's peak resident memory so far
    contact_rows: int = 0  # scans in contact with a wall or obstacle


_WORLDS: dict[tuple[str, int | None], object] = {}  # per worker process: compiled worlds
_KEPT_WORLDS = 4  # the most recent; per-run layouts and drawn worlds are each used once


def simulate_run(spec: RunSpec) -> RunOutcome:
    """Run one episode and encode it; exceptions become a failed outcome, never a crash."""
    from fdd.episode import run_episode
    from fdd.sim.world import make_world

    start = time.perf_counter()
    try:
        key = (canonical_json(spec.sim.model_dump(mode="json")), spec.layout_seed)
        if key not in _WORLDS:
            while len(_WORLDS) >= _KEPT_WORLDS:
                del _WORLDS[next(iter(_WORLDS))]
            _WORLDS[key] = make_world(spec.sim, spec.layout_seed)
        world = _WORLDS[key]
        result = run_episode(world, spec.duration, spec.seed, spec.scenario)
        contact = int(result.columns["collision"].sum())
        meta = RunMetadata(
            run_id=spec.run_id,
            scenario=spec.scenario.name,
            cls=spec.scenario.class_,
            seed=spec.seed,
            layout_seed=spec.layout_seed,
            duration_s=spec.duration,
            rows=result.n_rows,
            end_reason=result.end_reason,
            contact_rows=contact,
            goals=result.goals.tolist(),
            goals_reached=result.goals_reached,
            goals_abandoned=result.goals_abandoned,
            room=world.layout.summary() | {"people": result.people},
            config_hash=spec.config_hash,
            scenario_config=spec.scenario.model_dump(mode="json", by_alias=True),
            sim_config=spec.sim.model_dump(mode="json"),
            faults=result.faults,
            provenance=spec.provenance,
        )
        table = to_table(result.columns, meta)
        data = parquet_bytes(table)
        wall = time.perf_counter() - start
        return RunOutcome(spec.run_id, True, data, result.n_rows, wall, result.end_reason, "",
                          _peak_rss_mb(), contact)  # fmt: skip
    except Exception as exc:  # a failed run is reported and the batch goes on
        summary = "".join(traceback.format_exception(exc, limit=-4))[-2000:]
        wall = time.perf_counter() - start
        return RunOutcome(spec.run_id, False, None, 0, wall, "", summary, _peak_rss_mb())


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def _index_row(spec: RunSpec, out: Path, outcome: RunOutcome) -> dict:
    path = run_path(out, spec.scenario.name, spec.run_id)
    return {
        "run_id": spec.run_id,
        "scenario": spec.scenario.name,
        "class": spec.scenario.class_,
        "profile": spec.sim.profile,
        "index": spec.index,
        "seed": spec.seed,
        "duration_s": spec.duration,
        "rows": outcome.rows,
        "contact_rows": outcome.contact_rows,
        "status": "ok" if outcome.ok else "failed",
        "end_reason": outcome.end_reason,
        "wall_time_s": outcome.wall_time,
        "error": outcome.error,
        "config_hash": spec.config_hash,
        "path": str(path.relative_to(out)),
        "drawn": canonical_json(spec.sim.drawn) if spec.sim.drawn else None,
    }


def _stored_outcome(spec: RunSpec, out: Path) -> RunOutcome:
    """The outcome of a run already on disk, from the file's own metadata."""
    meta = read_metadata(run_path(out, spec.scenario.name, spec.run_id))
    return RunOutcome(spec.run_id, True, None, meta.rows, float("nan"), meta.end_reason, "",
                      contact_rows=meta.contact_rows)  # fmt: skip


@dataclass
class CampaignReport:
    planned: int = 0
    skipped: int = 0
    finished: int = 0
    failed: list[str] = field(default_factory=list)
    samples: int = 0
    sim_seconds: float = 0.0
    wall_time: float = 0.0
    interrupted: bool = False
    peak_worker_rss_mb: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.failed and not self.interrupted


def _pending(specs: list[RunSpec], out: Path, overwrite: bool) -> tuple[list[RunSpec], list]:
    """Specs still to run, and the finished ones (same config hash) that are skipped."""
    todo, skipped = [], []
    for spec in specs:
        path = run_path(out, spec.scenario.name, spec.run_id)
        if not path.exists():
            todo.append(spec)
            continue
        try:
            meta = read_metadata(path)
            stored = meta.config_hash
            if meta.schema_version != SCHEMA_VERSION and not overwrite:
                raise ConfigError(
                    f"{path}: written under schema version {meta.schema_version}, this fdd "
                    f"writes {SCHEMA_VERSION}; pass --overwrite to simulate it again, or use "
                    "another --out"
                )
        except SchemaVersionError as exc:
            if not overwrite:
                raise ConfigError(f"{exc}, or use another --out") from None
            stored = None
        except DataContractError:
            stored = None  # unreadable: run it again
        if stored == spec.config_hash:
            skipped.append(spec)
        elif stored is not None and not overwrite:
            raise ConfigError(
                f"{path}: stored with another configuration (hash {stored}, now "
                f"{spec.config_hash}); pass --overwrite to replace it, or use another --out"
            )
        else:
            todo.append(spec)
    return todo, skipped


def _pool_results(specs: list[RunSpec], workers: int) -> Iterator[RunOutcome]:
    """Outcomes as runs finish; on interruption, queued runs are cancelled, not awaited."""
    import multiprocessing as mp

    pool = ProcessPoolExecutor(workers, mp_context=mp.get_context("spawn"))
    futures = {}
    try:
        futures = {pool.submit(simulate_run, s): s for s in specs}
        while futures:
            done, _ = wait(futures, return_when=FIRST_COMPLETED)
            for fut in done:
                spec = futures.pop(fut)
                try:
                    yield fut.result()
                except BrokenProcessPool:
                    died = "worker process died (killed or out of memory)"
                    yield RunOutcome(spec.run_id, False, None, 0, 0.0, "", died)
    finally:
        # Every run done: join the workers, or the executor's exit hook writes to a closed
        # pipe and prints a traceback after a successful batch ("Bad file descriptor").
        pool.shutdown(wait=not futures, cancel_futures=True)


def check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise ConfigError(f"--backend must be one of {set(BACKENDS)}; got {backend!r}")


def run_campaign(
    specs: list[RunSpec],
    out: Path,
    *,
    workers: int | None = None,
    backend: str = "pool",
    scheduler: str | None = None,
    overwrite: bool = False,
    on_progress: Callable[[RunOutcome | None, CampaignReport], None] | None = None,
) -> CampaignReport:
    """Run every spec not already stored; write each finished run and the index atomically."""
    check_backend(backend)
    out = Path(out)
    clean_partials(out)
    todo, skipped = _pending(specs, out, overwrite)
    report = CampaignReport(planned=len(specs), skipped=len(skipped))
    index = RunIndex(out)
    for spec in skipped:  # finished, but interrupted before the index was written
        if index.rows.get(spec.run_id, {}).get("status") != "ok":
            index.record(_index_row(spec, out, _stored_outcome(spec, out)))
    by_id = {s.run_id: s for s in todo}
    workers = max(1, min(workers or default_workers(), len(todo) or 1))
    one_thread_per_child()  # the workers: one core each
    if on_progress:
        on_progress(None, report)
    start = time.perf_counter()
    if scheduler or backend == "dask":
        results = map_unordered(simulate_run, todo, scheduler, workers)
    else:
        results = _pool_results(todo, workers)
    try:
        for outcome in results:
            spec = by_id[outcome.run_id]
            path = run_path(out, spec.scenario.name, spec.run_id)
            report.peak_worker_rss_mb = max(report.peak_worker_rss_mb, outcome.peak_rss_mb)
            if outcome.ok:
                write_bytes(path, outcome.data)
                report.finished += 1
                report.samples += outcome.rows
                report.sim_seconds += spec.duration
            else:
                report.failed.append(spec.run_id)
            index.record(_index_row(spec, out, outcome))
            if on_progress:
                on_progress(outcome, report)
    except KeyboardInterrupt:
        report.interrupted = True
    finally:
        index.flush()
        report.wall_time = time.perf_counter() - start
    return report
