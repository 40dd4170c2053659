import pytest

from fdd.config import load_sim_config
from fdd.sim.world import make_world


@pytest.fixture(scope="session")
def cfg():
    return load_sim_config()


@pytest.fixture(scope="session")
def world(cfg):
    return make_world(cfg)
