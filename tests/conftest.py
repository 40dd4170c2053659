import fcntl
import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

from fdd.config.sim import load_sim_config
from fdd.sim.world import make_world
from tests.guards import strict

# Each xdist worker has a core: the pipeline's own pools default to one process, not one per
# core beside the other worker's (the tests that check pools pass --workers / workers=).
os.environ.setdefault("FDD_WORKERS", "1")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """Under FDD_STRICT=1 (CI) a skip is a failure: a guard that cannot run, a missing server
    or a missing package is a hole in what the suite checks."""
    outcome = yield
    report = outcome.get_result()
    if strict() and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr
        report.outcome = "failed"
        report.longrepr = f"FDD_STRICT=1 allows no skip: {reason}"


@pytest.fixture(scope="session")
def cfg():
    return load_sim_config()


@pytest.fixture(scope="session")
def world(cfg):
    return make_world(cfg)


def built_once(tmp_path_factory, name: str, build: Callable[[Path], None]) -> Path:
    """``build(folder)`` run once per session, by whichever xdist worker needs it first; the
    others wait for it. The folder is shared: each worker copies what it needs from it."""
    base = tmp_path_factory.getbasetemp()
    folder = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / name
    with open(folder.with_name(f"{name}.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / ".built").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            build(folder)
            (folder / ".built").touch()
    return folder


def _simulate_demo(folder: Path) -> None:
    from typer.testing import CliRunner

    from fdd.cli import app
    from fdd.paths import CONFIG_DIR

    demo = str(CONFIG_DIR / "campaigns" / "demo.yaml")
    # Both cores: the other xdist worker may be waiting for it.
    args = ["simulate", "--campaign", demo, "--duration", "30", "--out", str(folder / "raw"),
            "--workers", "2"]  # fmt: skip
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output


def _train_demo(folder: Path, raw: Path) -> None:
    from tests.helpers import run_train

    shutil.copytree(raw, folder / "raw")
    # Two workers (test_train.py compares with one).
    result = run_train(folder, "--exp", "e1", "--models", "xgboost,svm", "--workers", "2")
    assert result.exit_code == 0, result.output


@pytest.fixture(scope="session")
def demo_raw(tmp_path_factory):
    """The demo campaign (six classes, four runs each) shortened to 30 s runs: this worker's
    copy, in a folder of its own that tests may write to."""
    shared = built_once(tmp_path_factory, "demo-raw", _simulate_demo)
    local = tmp_path_factory.mktemp("demo")
    shutil.copytree(shared / "raw", local / "raw")
    return local / "raw"


@pytest.fixture(scope="session")
def demo_experiment(demo_raw, tmp_path_factory):
    """XGBoost and SVM trained on the demo runs (grouped, 3 folds x 2 trials) into
    ``demo_raw``'s folder, as `fdd train` writes it there (its features table ``w.parquet``
    beside ``raw/``, the experiment in ``artifacts/e1``)."""
    shared = built_once(
        tmp_path_factory, "demo-experiment", lambda folder: _train_demo(folder, demo_raw)
    )
    for item in shared.iterdir():
        if item.name == "artifacts":  # other tests may have made the folder already
            shutil.copytree(item, demo_raw.parent / item.name, dirs_exist_ok=True)
        elif item.name not in ("raw", ".built"):
            copy = shutil.copytree if item.is_dir() else shutil.copy2
            copy(item, demo_raw.parent / item.name)
    return demo_raw.parent / "artifacts" / "e1"
