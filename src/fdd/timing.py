"""Rates as whole numbers of steps: shared by the config checks and the simulator's clock."""

from __future__ import annotations


def substeps(outer_dt: float, inner_dt: float) -> int:
    """Number of ``inner_dt`` steps in one ``outer_dt`` period; raise unless it is whole.

    Parameters
    ----------
    outer_dt, inner_dt : float
        Periods in s, ``outer_dt >= inner_dt > 0``.
    """
    if inner_dt <= 0 or outer_dt <= 0:
        raise ValueError(f"periods must be > 0; got {outer_dt} and {inner_dt}")
    ratio = outer_dt / inner_dt
    n = round(ratio)
    if n < 1 or abs(ratio - n) > 1e-9 * max(1.0, ratio):
        raise ValueError(
            f"a period of {outer_dt:g} s is not a whole number of {inner_dt:g} s steps"
        )
    return n
