"""The byte-identity guards and their record (tests/data/guards.json): digests of short
simulated runs and the feature reference, each with the versions of the libraries it was
recorded under.

A guard whose recorded versions differ from the installed ones cannot say whether the code
changed: it skips with that reason, and under ``FDD_STRICT=1`` (set by CI, whose install is the
lock's) the skip fails. ``python scripts/rerecord.py`` records them again and says what moved.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

DATA = Path(__file__).resolve().parent / "data"
RECORD = DATA / "guards.json"
REFERENCE = DATA / "feature_reference.parquet"
REFERENCE_RUNS = DATA / "reference_runs"
# What a run's bytes and a feature's bits can depend on beside fdd's own code.
PACKAGES = {
    "simulation": ("mujoco", "numpy", "scipy"),
    "features": ("numpy", "scipy", "pandas", "pyarrow"),
}
RERECORD = "python scripts/rerecord.py"


@dataclass(frozen=True)
class GuardRun:
    """A short run whose every column is digested: the paper's scenarios under ``ideal``, and
    the parts of the loop a version change moves first (wall contact, people and clutter)."""

    profile: str
    scenario: str
    duration: float  # s
    seed: int
    covers: str = ""  # what the run must exercise, checked with its digest

    @property
    def key(self) -> str:
        return f"{self.profile}:{self.scenario}:{self.duration:g}s:{self.seed}"


PAPER_SCENARIOS = (
    "beam_loss_medium",
    "dropout_high",
    "gaussian_noise",
    "imu_drift",
    "normal",
    "radial_offset_20cm",
)
GUARD_RUNS = (
    *(GuardRun("ideal", s, 30.0, 7) for s in PAPER_SCENARIOS),
    GuardRun("stretch", "dropout_high", 30.0, 7),
    # Pressed against a wall from 55 s on: mujoco 4.2.0 moved 7 of the paper campaign's 10
    # imu_drift runs, every one in wall contact, and this one, while no 30 s run moved.
    GuardRun("ideal", "imu_drift", 70.0, 3, covers="contact"),
    # Under stretch the collision monitor keeps a drifted robot off the walls (no contact in
    # 8 seeds of 250 s): this one drives up to a wall and ends stuck there, at 80 s.
    GuardRun("stretch", "imu_drift", 90.0, 4, covers="stuck"),
    GuardRun("stretch", "normal", 40.0, 1, covers="people"),  # two people, five clutter objects
)


def digest(columns: dict) -> str:
    """sha256 of every column's bytes, in name order."""
    h = hashlib.sha256()
    for name in sorted(columns):
        v = np.asarray(columns[name])
        h.update(repr(v.tolist()).encode() if v.dtype == object else v.tobytes())
    return h.hexdigest()[:16]


@functools.cache
def _world(profile: str):
    from fdd.config.sim import load_sim_config
    from fdd.sim.world import make_world

    return make_world(load_sim_config(profile=profile))


@functools.cache
def simulate(run: GuardRun):
    """The guarded run, simulated in this process (once: two tests read it)."""
    from fdd.config.scenario import load_scenario
    from fdd.episode import run_episode

    return run_episode(_world(run.profile), run.duration, run.seed, load_scenario(run.scenario))


def covered(run: GuardRun, result) -> bool:
    """Does the run exercise what it is in the guards for?"""
    if run.covers == "contact":
        return bool(np.any(result.columns["collision"]))
    if run.covers == "stuck":
        return result.end_reason == "stuck"
    if run.covers == "people":
        return result.people > 0 and len(_world(run.profile).layout.clutter) > 0
    return True


def digests_here() -> dict[str, str]:
    """Every guarded run's digest, computed in this process (``python -c`` runs it under
    another BLAS kernel and SIMD level)."""
    return {run.key: digest(simulate(run).columns) for run in GUARD_RUNS}


def recorded() -> dict:
    return json.loads(RECORD.read_text())


def installed(packages) -> dict[str, str]:
    return {name: importlib.metadata.version(name) for name in packages}


def version_changes(part: str) -> list[str]:
    """How the installed versions differ from those ``part``'s record was made under."""
    want, have = recorded()[part]["versions"], installed(PACKAGES[part])
    return [
        f"{name} {want.get(name, 'unrecorded')} recorded, {have[name]} installed"
        for name in PACKAGES[part]
        if want.get(name) != have[name]
    ]


def strict() -> bool:
    """FDD_STRICT=1: every skip is a failure (tests/conftest.py), as in CI."""
    return os.environ.get("FDD_STRICT", "") not in ("", "0")


def require_recorded_versions(part: str) -> None:
    """Skip a guard recorded under other library versions: it cannot tell a change of fdd's
    code from another rounding of the libraries' (under FDD_STRICT=1, the skip fails)."""
    changes = version_changes(part)
    if changes:
        pytest.skip(
            f"the {part} guards were recorded under other versions ({'; '.join(changes)}): "
            f"install the lock (make install) or record them for these versions with `{RERECORD}`"
        )


REFERENCE_SCENARIOS = {  # profile -> scenarios of the stored reference runs (30 s, seed 7)
    "ideal": PAPER_SCENARIOS,
    "stretch": ("normal",),  # people and clutter in the scans
}
REFERENCE_DURATION, REFERENCE_SEED = 30.0, 7


def simulate_reference_runs(out: Path) -> None:
    """The reference runs, simulated into ``out`` as ``<profile>-<run_id>.parquet``."""
    from fdd.config.scenario import load_scenario
    from fdd.config.sim import load_sim_config
    from fdd.dataset.batch import plan, run_campaign

    out.mkdir(parents=True, exist_ok=True)
    for profile, scenarios in REFERENCE_SCENARIOS.items():
        entries = [(load_scenario(s), 1, REFERENCE_DURATION) for s in scenarios]
        specs = plan(entries, load_sim_config(profile=profile), seed=REFERENCE_SEED)
        with tempfile.TemporaryDirectory() as tmp:
            report = run_campaign(specs, Path(tmp), workers=1)
            if not report.ok:
                raise SystemExit(f"a reference run failed: {report.failed}")
            for path in sorted(Path(tmp).glob("scenario=*/*.parquet")):
                shutil.copyfile(path, out / f"{profile}-{path.name}")


def reference_frame(runs: Path = REFERENCE_RUNS) -> pd.DataFrame:
    """The features of the stored reference runs' pure windows (as they were recorded), with
    each run's file name (``reference_run``: an ideal and a stretch run may share a run id)."""
    from fdd.config.features import WindowConfig, load_features_config
    from fdd.features.extract import run_windows

    window = WindowConfig.model_validate(
        load_features_config().window.model_dump() | {"policy": "pure"}
    )
    parts = [
        pd.DataFrame(run_windows(p, window)[0]).assign(reference_run=p.stem)
        for p in sorted(runs.glob("*.parquet"))
    ]
    return pd.concat(parts, ignore_index=True)


def moved(got: pd.DataFrame, want: pd.DataFrame) -> list[str]:
    """The features of ``got`` off ``want`` by more than rtol 1e-9."""
    from fdd.features.pool import pool

    return [f for f in pool() if not np.allclose(got[f], want[f], rtol=1e-9, atol=1e-12)]
