import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from fdd.faults.odometry import drift_distance, imu_drift
from fdd.faults.schedule import active, on_phases


@pytest.mark.parametrize("t,expected", [(10.0, 4.35e-3), (60.0, 0.1566), (180.0, 1.4094)])
def test_drift_of_the_paper(t, expected):
    assert drift_distance(t, 8.7e-5, 0.2) == pytest.approx(expected, rel=1e-9)


def test_no_drift_during_warmup():
    assert drift_distance(0.19, 8.7e-5, 0.2) == 0.0
    assert drift_distance(0.2, 8.7e-5, 0.2) == pytest.approx(0.5 * 8.7e-5 * 0.04)


@given(x=st.floats(-5, 5), y=st.floats(-5, 5), yaw=st.floats(-10, 10), t=st.floats(0.2, 1000))
def test_drift_is_eq_7_8_along_the_current_yaw(x, y, yaw, t):
    out = imu_drift(np.array([x, y, yaw]), t, 8.7e-5, 0.2)
    d = 0.5 * 8.7e-5 * t * t
    np.testing.assert_allclose(out, [x + d * math.cos(yaw), y + d * math.sin(yaw), yaw])


TABLE_1 = {  # scenario: (interval OFF s, duration ON s)
    "low": (1.0, 5.0),
    "medium": (4.0, 7.0),
    "high": (9.0, 10.0),
    "full": (10.0, 5.0),
}


@pytest.mark.parametrize("name", TABLE_1)
def test_periodic_phases_of_table_1(name):
    off, on = TABLE_1[name]
    t = np.round(np.arange(0, 250, 0.1), 10)
    state = np.array([active(x, interval=off, on_time=on) for x in t])
    # First ON at t = interval; ON for `on` s, OFF for `off` s, repeated.
    first = t[np.argmax(state)]
    assert first == pytest.approx(off)
    edges = t[1:][np.diff(state.astype(int)) != 0]
    assert edges[0] == pytest.approx(off)
    np.testing.assert_allclose(np.diff(edges)[0::2], on, atol=1e-9)
    np.testing.assert_allclose(np.diff(edges)[1::2], off, atol=1e-9)
    assert state.mean() == pytest.approx(on / (on + off), abs=0.05)


def test_onset_and_duration_window():
    assert not active(9.9, onset=10.0)
    assert active(10.0, onset=10.0)
    assert active(59.9, onset=10.0, duration=50.0)
    assert not active(60.0, onset=10.0, duration=50.0)
    # A periodic fault with an onset starts its OFF phase at the onset.
    assert not active(10.5, onset=10.0, interval=1.0, on_time=5.0)
    assert active(11.0, onset=10.0, interval=1.0, on_time=5.0)


@given(
    onset=st.floats(0.0, 30.0),
    duration=st.one_of(st.none(), st.floats(5.0, 200.0)),
    periodic=st.booleans(),
)
def test_on_phases_are_exactly_where_the_fault_is_active(onset, duration, periodic):
    timing = {"interval": 9.0, "on_time": 10.0} if periodic else {}
    phases = on_phases(250.0, onset=onset, duration=duration, **timing)
    for t in np.arange(0.05, 250.0, 0.1):
        inside = any(a <= t < b for a, b in phases)
        assert inside == active(t, onset=onset, duration=duration, **timing)


@pytest.mark.parametrize("duration", [8.3, 34.1])
def test_on_phases_has_no_empty_phase_at_the_end(duration):
    phases = on_phases(250.0, onset=0.0, duration=duration, interval=4.0, on_time=0.3)
    assert all(b - a > 1e-6 for a, b in phases)
