import pytest

from fdd.config.sim import load_sim_config
from fdd.sim.world import make_world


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
