"""Every feature of the pool on the windows of the stored reference runs
(tests/data/reference_runs: six short ideal runs of the paper's scenarios and a stretch run
with people and clutter) equals the recorded table (tests/data/feature_reference.parquet): the
values a faster feature code must keep. The runs are files, not simulated here, so only the
feature code and the numeric libraries can move the table (tests/guards.py). When a feature is
meant to change, record it again: ``python scripts/rerecord.py``."""

from __future__ import annotations

import pandas as pd

from fdd.features.pool import pool
from tests.guards import (
    REFERENCE,
    REFERENCE_RUNS,
    REFERENCE_SCENARIOS,
    RERECORD,
    moved,
    reference_frame,
    require_recorded_versions,
)


def test_the_reference_runs_are_stored_and_small():
    files = sorted(REFERENCE_RUNS.glob("*.parquet"))
    want = {f"{p}-{s}-0000" for p, scenarios in REFERENCE_SCENARIOS.items() for s in scenarios}
    assert {f.stem for f in files} == want
    assert sum(f.stat().st_size for f in files) < 4 * 2**20


def test_every_feature_equals_the_recorded_reference():
    require_recorded_versions("features")
    want = pd.read_parquet(REFERENCE)
    got = reference_frame()
    assert set(got.columns) == set(want.columns), f"the pool changed: `{RERECORD}`"
    assert list(got["run_id"]) == list(want["run_id"]) and len(got) == len(want)
    assert set(pool()) <= set(want.columns)
    off = moved(got, want)
    assert not off, f"{len(off)} features moved from the reference: {off[:8]}"


def test_the_features_do_not_depend_on_the_machines_blas_kernel(tmp_path):
    # The oldest OpenBLAS kernel (Nehalem: no AVX) in a fresh process: the same features.
    import os
    import subprocess
    import sys

    from fdd.paths import REPO_ROOT

    out = tmp_path / "frame.parquet"
    code = f"from tests.guards import reference_frame; reference_frame().to_parquet({str(out)!r})"
    env = os.environ | {"OPENBLAS_CORETYPE": "Nehalem"}
    subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, env=env, check=True)
    assert moved(pd.read_parquet(out), reference_frame()) == []
