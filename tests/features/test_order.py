"""Order statistics from sorted half-blocks equal numpy's on the whole windows, to the bit."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.features import order
from fdd.features.base import Batch
from fdd.features.pool import compute, pool
from tests.features.test_features import synthetic

QS = (0, 5, 25, 50, 75, 95, 100)
N_BINS = 20


@st.composite
def runs(draw):
    """Ranges (n, B) float32 of windows of 2 h rows at stride h: continuous values, heavy
    ties (few distinct values, the r_inf plateau) or NaN."""
    h, beams, windows = draw(st.integers(1, 6)), draw(st.integers(1, 9)), draw(st.integers(1, 5))
    kind = draw(st.sampled_from(["normal", "ties", "plateau", "nan"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    shape = ((windows + 1) * h + draw(st.integers(0, 2)), beams)
    if kind == "ties":
        r = rng.integers(0, 3, size=shape).astype(np.float32)
    elif kind == "plateau":
        r = rng.uniform(0.1, 30.0, size=shape).astype(np.float32)
        r[r > 20] = 30.0
    else:
        r = rng.normal(size=shape).astype(np.float32)
        if kind == "nan":
            r[rng.random(shape) < 0.1] = np.nan
    rows = np.arange(windows)[:, None] * h + np.arange(2 * h)
    return r, rows


@settings(max_examples=200, deadline=None)
@given(runs())
def test_percentiles_equal_numpys_on_the_whole_window(run):
    r, rows = run
    hv = order.halves(r, rows)
    if np.isnan(r[: rows.max() + 1]).any():
        assert hv is None  # numpy's NaN rules are left to numpy
        return
    want = np.percentile(r[rows].reshape(len(rows), -1), QS, axis=1)
    got = order.percentiles(hv, QS)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(hv.lowest, r[rows].reshape(len(rows), -1).min(axis=1))
    np.testing.assert_array_equal(hv.highest, r[rows].reshape(len(rows), -1).max(axis=1))


@settings(max_examples=200, deadline=None)
@given(runs())
def test_bin_counts_equal_binning_every_value(run):
    r, rows = run
    r = np.nan_to_num(r)
    values = r[rows].reshape(len(rows), -1)
    lo, hi = values.min(axis=1, keepdims=True), values.max(axis=1, keepdims=True)
    scale = (N_BINS / np.maximum(hi - lo, 1e-10)).astype(np.float32)

    def bin_of(v):
        return np.minimum(((v - lo) * scale).astype(np.int32), N_BINS - 1)

    want = np.stack([np.bincount(b, minlength=N_BINS) for b in bin_of(values)])
    np.testing.assert_array_equal(order.bin_counts(order.halves(r, rows), bin_of, N_BINS), want)


@settings(max_examples=200, deadline=None)
@given(runs())
def test_row_median_equals_numpys(run):
    r = run[0]
    want = np.median(r, axis=1)
    got = order.row_median(r)
    assert got.dtype == want.dtype
    np.testing.assert_array_equal(got, want)


def test_half_blocks_only_for_windows_at_half_stride():
    at_half = np.arange(0, 91, 30)[:, None] + np.arange(60)
    np.testing.assert_array_equal(order.half_blocks(at_half), [[0, 1], [1, 2], [2, 3], [3, 4]])
    assert order.half_blocks(np.arange(0, 91, 15)[:, None] + np.arange(60)) is None  # stride 15
    assert order.half_blocks(np.arange(0, 91, 30)[:, None] + np.arange(59)) is None  # odd T
    assert order.half_blocks(np.zeros((0, 60), int)) is None


def test_the_pool_is_the_same_without_the_half_blocks():
    rng = np.random.default_rng(3)
    n = 60 + 2 * 30
    ranges = rng.uniform(0.5, 11.0, (n, 350)).astype(np.float32)
    ranges[rng.random(ranges.shape) < 0.05] = 13.0  # beyond range_max 12: invalid
    fast, _, _ = synthetic(ranges=ranges)
    assert fast.halves is not None
    slow = Batch(fast._signals, ranges, fast.rows, fast.start_pose, 12.0, fast.scan_map)
    slow.halves = None  # as for windows at another stride
    a, b = compute(fast), compute(slow)
    assert [f for f in pool() if not np.array_equal(a[f], b[f])] == []


def test_infinite_ranges_leave_the_windows_to_numpy():
    ranges = np.full((60 + 2 * 30, 350), 3.0, dtype=np.float32)
    ranges[5, 7] = np.inf
    b, _, _ = synthetic(ranges=ranges)
    assert b.halves is None
    np.testing.assert_array_equal(b.quantiles[95], 3.0)  # one +inf among 21,000 values
