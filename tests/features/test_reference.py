"""Every feature of the pool on the windows of six short ideal runs equals the recorded
reference table (tests/data/feature_reference.parquet): the values a faster feature code must
keep. When a feature is meant to change, write the table again:
``python -m tests.features.test_reference``."""

from __future__ import annotations

import importlib.metadata
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fdd.config.features import load_features_config
from fdd.config.scenario import load_scenario
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, run_campaign
from fdd.features.extract import run_windows
from fdd.features.pool import pool
from tests.test_profiles import DIGEST_VERSIONS

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "feature_reference.parquet"
SCENARIOS = (
    "normal",
    "gaussian_noise",
    "radial_offset_20cm",
    "dropout_high",
    "beam_loss_medium",
    "imu_drift",
)
DURATION, SEED = 30.0, 7


def reference_frame(out: Path) -> pd.DataFrame:
    """The features of the reference runs, simulated into ``out``."""
    specs = plan([(load_scenario(s), 1, DURATION) for s in SCENARIOS], load_sim_config(), seed=SEED)
    assert run_campaign(specs, out, workers=1).ok
    window = load_features_config().window
    parts = [
        pd.DataFrame(run_windows(p, window)[0])
        for p in sorted(Path(out).glob("scenario=*/*.parquet"))
    ]
    return pd.concat(parts, ignore_index=True)


@pytest.mark.skipif(
    {k: importlib.metadata.version(k) for k in DIGEST_VERSIONS} != DIGEST_VERSIONS,
    reason=f"reference recorded under {DIGEST_VERSIONS}; other versions may round differently",
)
def test_every_feature_equals_the_recorded_reference(tmp_path):
    want = pd.read_parquet(REFERENCE)
    got = reference_frame(tmp_path)
    assert set(got.columns) == set(want.columns), "the pool changed: write the reference again"
    assert list(got["run_id"]) == list(want["run_id"]) and len(got) == len(want)
    assert set(pool()) <= set(want.columns)
    off = moved(got, want)
    assert not off, f"{len(off)} features moved from the reference: {off[:8]}"


def moved(got: pd.DataFrame, want: pd.DataFrame) -> list[str]:
    """The features of ``got`` off ``want`` by more than rtol 1e-9."""
    return [f for f in pool() if not np.allclose(got[f], want[f], rtol=1e-9, atol=1e-12)]


@pytest.mark.skipif(
    {k: importlib.metadata.version(k) for k in DIGEST_VERSIONS} != DIGEST_VERSIONS,
    reason=f"reference recorded under {DIGEST_VERSIONS}; other versions may round differently",
)
def test_the_features_do_not_depend_on_the_machines_blas_kernel():
    # The oldest OpenBLAS kernel (Nehalem: no AVX) in a fresh process: the same reference.
    import json
    import os
    import subprocess
    import sys

    from fdd.paths import REPO_ROOT

    code = (
        "import json, tempfile, pathlib, pandas as pd\n"
        "from tests.features.test_reference import REFERENCE, moved, reference_frame\n"
        "if __name__ == '__main__':\n"
        "    with tempfile.TemporaryDirectory() as tmp:\n"
        "        got = reference_frame(pathlib.Path(tmp))\n"
        "    print(json.dumps(moved(got, pd.read_parquet(REFERENCE))))\n"
    )
    env = os.environ | {"OPENBLAS_CORETYPE": "Nehalem"}
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, env=env, check=True,
                         capture_output=True, text=True).stdout  # fmt: skip
    assert json.loads(out.strip().splitlines()[-1]) == []


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        frame = reference_frame(Path(tmp))
    frame.to_parquet(REFERENCE, index=False)
    print(f"{len(frame)} windows x {frame.shape[1]} columns -> {REFERENCE}")
