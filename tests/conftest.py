import pytest

from fdd.config.sim import load_sim_config
from fdd.sim.world import make_world
from tests.guards import strict

# Tests that read the demo fixtures run on one xdist worker (`--dist loadgroup`), which builds
# them once; the others are spread over the workers.
DEMO_FIXTURES = {"demo_raw", "demo_experiment"}


def pytest_collection_modifyitems(items):
    for item in items:
        if DEMO_FIXTURES & set(item.fixturenames):
            item.add_marker(pytest.mark.xdist_group("demo"))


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


@pytest.fixture(scope="session")
def demo_raw(tmp_path_factory):
    """The demo campaign (six classes, three runs each) shortened to 30 s runs."""
    from typer.testing import CliRunner

    from fdd.cli import app
    from fdd.paths import CONFIG_DIR

    raw = tmp_path_factory.mktemp("demo") / "raw"
    result = CliRunner().invoke(
        app,
        [
            "simulate",
            "--campaign",
            str(CONFIG_DIR / "campaigns" / "demo.yaml"),
            "--duration",
            "30",
            "--out",
            str(raw),
        ],
    )
    assert result.exit_code == 0, result.output
    return raw


@pytest.fixture(scope="session")
def demo_experiment(demo_raw):
    """XGBoost and SVM trained on the demo runs (grouped, 3 folds x 2 trials)."""
    from tests.helpers import run_train

    # Two workers (test_train.py compares with one).
    result = run_train(demo_raw.parent, "--exp", "e1", "--models", "xgboost,svm", "--workers", "2")
    assert result.exit_code == 0, result.output
    return demo_raw.parent / "artifacts" / "e1"
