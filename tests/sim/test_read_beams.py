"""The ideal profile casts only the beams a run reads (the logged ones and AMCL's): every
scenario's run file is byte for byte the one that casting all 2000 beams gives."""

from __future__ import annotations

import numpy as np
import pytest

from fdd.config.scenario import load_scenario, scenario_names
from fdd.config.sim import load_sim_config
from fdd.dataset.batch import plan, simulate_run
from fdd.sim.lidar import Lidar


@pytest.mark.parametrize("name", scenario_names())
def test_casting_only_the_read_beams_changes_no_byte(name, monkeypatch):
    specs = plan([(load_scenario(name), 1, 12.0)], load_sim_config(), seed=5)
    subset = simulate_run(specs[0])
    assert subset.ok, subset.error
    every = Lidar.read_only
    monkeypatch.setattr(Lidar, "read_only", lambda self, beams: every(self, np.arange(2000)))
    full = simulate_run(specs[0])
    assert full.ok and full.data == subset.data
