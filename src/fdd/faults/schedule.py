"""When a fault is active: always, or periodically (Table I), inside an onset window."""

from __future__ import annotations

import math

import numpy as np

EPS = 1e-9  # s; sample times are sums of physics steps, so phase edges get a tolerance


def active(
    t: float,
    *,
    onset: float = 0.0,
    duration: float | None = None,
    interval: float | None = None,
    on_time: float | None = None,
) -> bool:
    """Whether a fault is active at time ``t`` (s).

    The fault exists from ``onset`` for ``duration`` s (for ever when None). Periodic faults
    (``interval`` and ``on_time`` given) are then OFF for ``interval`` s and ON for
    ``on_time`` s, repeated, so the first ON phase starts at ``onset + interval``, as the
    predecessor's ROS timers did.
    """
    local = t - onset
    if local < -EPS or (duration is not None and local >= duration - EPS):
        return False
    if interval is None or on_time is None:
        return True
    period = interval + on_time
    phase = local - math.floor(local / period + EPS) * period
    return phase >= interval - EPS


def on_phases(
    end: float,
    *,
    onset: float = 0.0,
    duration: float | None = None,
    interval: float | None = None,
    on_time: float | None = None,
) -> list[tuple[float, float]]:
    """The (start, stop) s of every ON phase that starts before ``end``, by the rule of
    :func:`active`: the fault episodes a detector should catch."""
    stop = end if duration is None else min(end, onset + duration)
    if interval is None or on_time is None:
        return [(onset, stop)] if onset < stop - EPS else []
    period = interval + on_time
    count = max(0, math.ceil((stop - onset - interval) / period - EPS))
    starts = onset + interval + period * np.arange(count)
    return [(float(a), float(min(a + on_time, stop))) for a in starts if a < stop - EPS]
