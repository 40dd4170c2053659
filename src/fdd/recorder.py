"""Rows recorded by column name into preallocated arrays, as dm_control's named observables.

The first row fixes the columns and their dtypes (bool, int64, float64, object for strings
and tuples, a 2-D block for an array value); every later row must give the same names. The
dataset schema (``fdd.dataset.schema``) checks the names and kinds when the run is encoded.
"""

from __future__ import annotations

import numbers

import numpy as np


def _empty(value, n: int) -> np.ndarray:
    if isinstance(value, np.ndarray):
        return np.zeros((n, *value.shape), dtype=value.dtype)
    if isinstance(value, bool | np.bool_):
        return np.zeros(n, dtype=bool)
    if isinstance(value, numbers.Integral):
        return np.zeros(n, dtype=np.int64)
    if isinstance(value, numbers.Real):
        return np.zeros(n, dtype=np.float64)
    return np.empty(n, dtype=object)


class Recorder:
    """Up to ``capacity`` rows; ``append(name=value, ...)`` adds one."""

    def __init__(self, capacity: int):
        self.capacity = capacity
        self.n = 0
        self._cols: dict[str, np.ndarray] = {}

    def append(self, **values) -> None:
        if not self._cols:
            self._cols = {k: _empty(v, self.capacity) for k, v in values.items()}
        elif len(values) != len(self._cols):
            diff = set(values) ^ set(self._cols)
            raise KeyError(f"row {self.n} names other columns than the first row: {sorted(diff)}")
        cols, n = self._cols, self.n
        for k, v in values.items():
            cols[k][n] = v
        self.n = n + 1

    def columns(self) -> dict[str, np.ndarray]:
        """The recorded rows, one array per column."""
        return {k: a[: self.n].copy() for k, a in self._cols.items()}
