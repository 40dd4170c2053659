import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.localization.resample import bin_keys, kld_limit, kld_resample, set_stats

BINS = (0.5, 0.5, math.radians(10))


def closed_form(k, err=0.05, z=0.99):
    if k <= 1:
        return 2000
    b = 2 / (9 * (k - 1))
    n = math.ceil((k - 1) / (2 * err) * (1 - b + math.sqrt(b) * z) ** 3)
    return min(max(n, 500), 2000)


def test_kld_limit_matches_closed_form():
    ks = np.arange(0, 400)
    got = kld_limit(ks, 0.05, 0.99, 500, 2000)
    np.testing.assert_array_equal(got, [closed_form(int(k)) for k in ks])
    # The thresholds reference/amcl_nav.md quotes for nav2's defaults.
    assert got[42] == 500 and got[43] > 500
    assert got[182] < 2000 and got[183] == 2000


def sequential(drawn, bins, n_min, n_max):
    """pf.c's loop: add samples one by one, stop once the count exceeds the limit."""
    seen = set()
    for i, pose in enumerate(drawn):
        seen.add(tuple(np.floor(pose / np.asarray(bins)).astype(int)))
        if i + 1 > kld_limit(len(seen), 0.05, 0.99, n_min, n_max):
            return i + 1
    return len(drawn)


@settings(max_examples=40, deadline=None)
@given(spread=st.floats(0.01, 3.0), seed=st.integers(0, 10_000), n=st.integers(50, 3000))
def test_vectorised_kld_resampling_stops_where_the_sequential_rule_does(spread, seed, n):
    rng = np.random.default_rng(seed)
    poses = rng.normal(size=(n, 3)) * [spread, spread, spread / 2]
    weights = rng.random(n)
    weights /= weights.sum()
    out = kld_resample(
        poses,
        weights,
        np.random.default_rng(seed + 1),
        bins=BINS,
        pf_err=0.05,
        pf_z=0.99,
        n_min=100,
        n_max=2000,
    )
    # Redraw the same multinomial sequence and apply the sequential rule.
    again = np.random.default_rng(seed + 1)
    cdf = np.cumsum(weights)
    idx = np.minimum(np.searchsorted(cdf, again.random(2000) * cdf[-1], side="right"), n - 1)
    assert len(out) == sequential(poses[idx], BINS, 100, 2000)
    np.testing.assert_array_equal(out, poses[idx][: len(out)])


def test_resampling_follows_the_weights():
    poses = np.array([[0.0, 0.0, 0.0], [5.0, 5.0, 0.0]])
    out = kld_resample(
        poses,
        np.array([0.9, 0.1]),
        np.random.default_rng(0),
        bins=BINS,
        pf_err=0.05,
        pf_z=0.99,
        n_min=1000,
        n_max=1000,
    )
    assert (out[:, 0] == 0.0).mean() == pytest.approx(0.9, abs=0.03)


def test_stats_of_two_clusters():
    rng = np.random.default_rng(0)
    a = rng.normal([1.0, 1.0, 0.2], 0.05, size=(600, 3))
    b = rng.normal([4.0, 3.0, -1.0], 0.05, size=(400, 3))
    poses = np.vstack([a, b])
    stats = set_stats(poses, np.ones(1000), BINS)
    assert stats.n_clusters == 2
    np.testing.assert_allclose(stats.best_pose, a.mean(axis=0), atol=1e-3)
    np.testing.assert_allclose(stats.mean[:2], poses[:, :2].mean(axis=0))
    assert stats.cov_xx == pytest.approx(np.var(poses[:, 0]))
    assert stats.cov_xy == pytest.approx(np.cov(poses[:, 0], poses[:, 1], bias=True)[0, 1])
    r = np.hypot(np.cos(poses[:, 2]).mean(), np.sin(poses[:, 2]).mean())
    assert stats.cov_yaw == pytest.approx(-2 * np.log(r))
    assert stats.std[2] == pytest.approx(math.sqrt(-2 * np.log(r)))


def test_yaw_mean_is_circular():
    poses = np.array([[0.0, 0.0, math.pi - 0.1], [0.0, 0.0, -math.pi + 0.1]])
    stats = set_stats(poses, np.ones(2), BINS)
    assert abs(abs(stats.mean[2]) - math.pi) < 1e-9


def test_bin_keys_floor_every_axis():
    keys = bin_keys(np.array([[0.49, -0.01, math.radians(10.5)]]), BINS)
    np.testing.assert_array_equal(keys, [[0, -1, 1]])


@settings(max_examples=80, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 600), spread=st.floats(0.05, 3.0))
def test_clusters_are_scipys_labels_and_bincounts(seed, n, spread):
    # The compiled union-find numbers the 26-connected clusters of occupied bins as
    # scipy.ndimage.label does (row-major order of each cluster's first bin), and sums each
    # cluster's weight in the particles' order, as np.bincount does: bit for bit.
    from scipy import ndimage

    from fdd.localization.kernels import box_indices, clusters

    rng = np.random.default_rng(seed)
    poses = rng.normal(0.0, spread, (n, 3)) + rng.choice([-2.0, 0.0, 2.0], (n, 1))
    w = rng.random(n)
    keys = bin_keys(poses, (0.5, 0.5, 0.1745))
    flat, shape = box_indices(keys)
    local = keys - keys.min(axis=0)  # the bounding box, row-major
    np.testing.assert_array_equal(shape, local.max(axis=0) + 1)
    np.testing.assert_array_equal(flat, np.ravel_multi_index(local.T, tuple(shape)))
    occupied = np.zeros(tuple(shape), dtype=bool)
    occupied.ravel()[flat] = True
    labels, count = ndimage.label(occupied, structure=np.ones((3, 3, 3), dtype=bool))
    member, weight, got = clusters(flat, shape, w)
    assert got == count
    np.testing.assert_array_equal(member, labels.ravel()[flat] - 1)
    np.testing.assert_array_equal(weight, np.bincount(member, weights=w, minlength=count))


@settings(max_examples=100, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 300),
    zeros=st.floats(0.0, 0.9),
    draws=st.integers(1, 500),
)
def test_the_compiled_draws_are_searchsorteds(seed, n, zeros, draws):
    # Bucketed lookups give np.searchsorted(side="right")'s index for every draw: with
    # weightless particles (repeated cdf values), draws on bucket edges and on cdf values.
    from fdd.localization.kernels import multinomial

    rng = np.random.default_rng(seed)
    w = rng.random(n) * (rng.random(n) >= zeros)
    w[rng.integers(n)] += 1e-3
    cdf = np.cumsum(w)
    u = np.concatenate([rng.random(draws) * cdf[-1], cdf, np.arange(n + 1) * (cdf[-1] / n)])
    poses = rng.normal(size=(n, 3))
    idx = np.minimum(np.searchsorted(cdf, u, side="right"), n - 1)
    np.testing.assert_array_equal(multinomial(poses, cdf, u), poses[idx])
