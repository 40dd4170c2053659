import pytest

from fdd.sim.clock import EventClock
from fdd.timing import substeps


def test_substeps_whole_numbers():
    assert substeps(0.1, 0.005) == 20
    assert substeps(0.02, 0.005) == 4
    with pytest.raises(ValueError, match="not a whole number"):
        substeps(1 / 7, 0.005)
    with pytest.raises(ValueError, match="> 0"):
        substeps(0.1, 0.0)


def test_ticks_fire_each_loop_at_its_rate():
    clock = EventClock.from_rates(0.005, 50, 20, 10)
    n = clock.n_steps(250.0)
    assert n == 50_000
    ticks = list(clock.ticks(n))
    assert ticks[0].steps == 0 and ticks[0].encoder and ticks[0].control and ticks[0].lidar
    assert sum(t.steps for t in ticks) == n
    assert sum(t.encoder for t in ticks) == 12_501
    assert sum(t.control for t in ticks) == 5_001
    assert sum(t.lidar for t in ticks) == 2_501
    # Every LiDAR tick is also an encoder and a control tick (100 ms = 5 x 20 ms = 2 x 50 ms).
    assert all(t.encoder and t.control for t in ticks if t.lidar)


def test_duration_rounds_down_to_whole_scans():
    clock = EventClock.from_rates(0.005, 50, 20, 10)
    assert clock.n_steps(1.05) == 200
    assert clock.n_steps(0.3) == 60
