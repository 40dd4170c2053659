"""What a raw dataset folder holds, per scenario and class (``fdd info``)."""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

from fdd.dataset.schema import EARLY_ENDS
from fdd.dataset.store import INDEX_NAME, RunIndex, read_metadata, run_path
from fdd.errors import DataContractError


@dataclass
class ScenarioSummary:
    scenario: str
    cls: str
    runs: int = 0
    failed: int = 0
    samples: int = 0
    contact_samples: int = 0  # samples in contact with a wall or obstacle
    stopped: int = 0  # runs that ended stuck or in a collision, not at their time limit
    sim_hours: float = 0.0
    bytes: int = 0

    @property
    def contact_percent(self) -> float | None:
        """% of the samples in contact with a wall or obstacle (None without samples)."""
        return 100.0 * self.contact_samples / self.samples if self.samples else None


def total(rows: list[ScenarioSummary]) -> ScenarioSummary:
    """The sum of several scenarios' summaries."""
    out = ScenarioSummary(scenario="", cls="all")
    for r in rows:
        for f in fields(ScenarioSummary)[2:]:
            setattr(out, f.name, getattr(out, f.name) + getattr(r, f.name))
    return out


def summarize(out: Path) -> list[ScenarioSummary]:
    """Per-scenario counts from the run index, with file sizes from disk.

    Without an index (a folder copied without it) the run files' own metadata is used.
    """
    out = Path(out)
    table: dict[str, ScenarioSummary] = {}
    for r in _index_rows(out):
        s = table.setdefault(r["scenario"], ScenarioSummary(r["scenario"], r["class"]))
        if r["status"] != "ok":
            s.failed += 1
            continue
        path = run_path(out, r["scenario"], r["run_id"])
        if not path.exists():
            s.failed += 1  # listed as finished, but the file is gone
            continue
        s.runs += 1
        s.samples += int(r["rows"])
        s.contact_samples += int(r.get("contact_rows") or 0)
        s.stopped += r["end_reason"] in EARLY_ENDS
        s.sim_hours += float(r["duration_s"]) / 3600.0
        s.bytes += path.stat().st_size
    return sorted(table.values(), key=lambda s: (s.cls, s.scenario))


def profiles(out: Path) -> list[str]:
    """The simulation profiles of the finished runs in ``out``."""
    return sorted({r.get("profile") or "?" for r in finished_runs(out)})


def drawn_ranges(out: Path) -> list[tuple[str, int, float, float, float]]:
    """Per parameter a randomised profile drew: (path, runs, min, median, max) over the
    finished runs in ``out``, from the run index; empty for runs of fixed worlds."""
    import json

    import numpy as np

    values: dict[str, list[float]] = {}
    for r in finished_runs(out):
        for path, v in json.loads(r.get("drawn") or "{}").items():
            values.setdefault(path, []).append(float(v))
    return [(p, len(v), float(np.min(v)), float(np.median(v)), float(np.max(v)))
            for p, v in sorted(values.items())]  # fmt: skip


def finished_runs(out: Path) -> list[dict]:
    """Index rows of the finished runs in ``out`` (run_id, scenario, class, rows, config_hash)."""
    return [r for r in _index_rows(Path(out)) if r["status"] == "ok"]


def _index_rows(out: Path) -> list[dict]:
    if not out.is_dir():
        raise DataContractError(f"{out}: no such dataset folder")
    rows = list(RunIndex(out).rows.values())
    if not rows:
        rows = [_row_from_file(p) for p in sorted(out.glob("scenario=*/*.parquet"))]
    if not rows:
        raise DataContractError(f"{out}: no runs here (neither {INDEX_NAME} nor run files)")
    return rows


def _row_from_file(path: Path) -> dict:
    meta = read_metadata(path)
    return {
        "run_id": meta.run_id,
        "scenario": meta.scenario,
        "class": meta.cls,
        "profile": meta.profile,
        "status": "ok",
        "rows": meta.rows,
        "duration_s": meta.duration_s,
        "end_reason": meta.end_reason,
        "contact_rows": meta.contact_rows,
        "config_hash": meta.config_hash,
    }
