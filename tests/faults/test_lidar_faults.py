import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from fdd.faults import lidar
from fdd.sim.lidar import beam_angles

R_INF = 20.0
ranges_st = arrays(np.float64, st.integers(10, 400), elements=st.floats(0.15, 12.0))


@settings(max_examples=50, deadline=None)
@given(r=ranges_st, sigma=st.floats(0.0, 0.5), seed=st.integers(0, 2**32 - 1))
def test_gaussian_noise_is_eq_1_2(r, sigma, seed):
    """Eq. 1-2 is additive noise that does not depend on the range: the same draws move a
    scan and the scan shifted by 1 m alike, and a no-return stays one."""
    r = r.copy()
    r[0] = R_INF
    out = lidar.gaussian_noise(r, sigma, np.random.default_rng(seed), R_INF)
    shifted = lidar.gaussian_noise(r + 1.0, sigma, np.random.default_rng(seed), R_INF + 1.0)
    assert out[0] == R_INF
    np.testing.assert_allclose(shifted[1:] - 1.0 - r[1:], out[1:] - r[1:], atol=1e-9)


def test_gaussian_noise_is_normal_with_sigma():
    """The noise of 200,000 beams against N(0, 0.056^2): Kolmogorov-Smirnov."""
    from scipy import stats

    r = np.full(200_000, 5.0)
    noise = lidar.gaussian_noise(r, 0.056, np.random.default_rng(3), R_INF) - r
    assert stats.kstest(noise, "norm", args=(0.0, 0.056)).pvalue > 0.001


def test_gaussian_noise_has_sigma_and_leaves_no_returns():
    r = np.full(200_000, 5.0)
    r[:10] = R_INF
    out = lidar.gaussian_noise(r, 0.056, np.random.default_rng(0), R_INF)
    assert np.all(out[:10] == R_INF)
    assert (out[10:] - 5.0).std() == pytest.approx(0.056, rel=0.01)
    assert abs((out[10:] - 5.0).mean()) < 0.001


@settings(max_examples=50, deadline=None)
@given(r=ranges_st, p=st.floats(0.0, 1.0), seed=st.integers(0, 2**32 - 1))
def test_dropout_is_eq_3(r, p, seed):
    """Eq. 3: each beam is kept as it is or lost (r_inf), and which beams are lost does not
    depend on what they measured."""
    out = lidar.dropout(r, p, np.random.default_rng(seed), R_INF)
    other = lidar.dropout(r[::-1].copy(), p, np.random.default_rng(seed), R_INF)
    lost = out == R_INF
    assert np.all(lost | (out == r))
    np.testing.assert_array_equal(lost, other == R_INF)
    if p == 0.0:
        assert not lost.any()
    if p == 1.0:
        assert lost.all()


def test_dropout_losses_are_independent_between_beams():
    """Neighbouring beams are lost independently: the loss mask's lag-1 correlation is ~0."""
    lost = lidar.dropout(np.full(400_000, 3.0), 0.1, np.random.default_rng(5), R_INF) == R_INF
    a, b = lost[:-1].astype(float), lost[1:].astype(float)
    assert abs(np.corrcoef(a, b)[0, 1]) < 4 / np.sqrt(len(a))


@pytest.mark.parametrize("p", [0.07, 0.10, 1.0])
def test_dropout_rate_matches_p(p):
    r = np.full(2000, 3.0)
    rng = np.random.default_rng(1)
    lost = np.mean([np.mean(lidar.dropout(r, p, rng, R_INF) == R_INF) for _ in range(200)])
    assert lost == pytest.approx(p, abs=4 * np.sqrt(p * (1 - p) / 400_000) + 1e-12)


@settings(max_examples=50, deadline=None)
@given(r=ranges_st, d0=st.floats(-0.3, 0.3))
def test_radial_offset_is_eq_5(r, d0):
    angles = beam_angles(len(r))
    np.testing.assert_allclose(lidar.radial_offset(r, angles, d0, R_INF), r + d0 * np.cos(angles))


def test_offset_sign_in_the_laser_frame():
    angles = beam_angles(2000)
    r = np.full(2000, 4.0)
    out = lidar.radial_offset(r, angles, 0.2, R_INF)
    assert out[1000] == pytest.approx(4.2)  # theta = 0
    assert out[0] == pytest.approx(3.8)  # theta = -pi
    assert out[500] == pytest.approx(4.0)  # theta = -pi/2
    r[7] = R_INF
    assert lidar.radial_offset(r, angles, 0.2, R_INF)[7] == R_INF


@pytest.mark.parametrize("percent,size,n_blocks", [(2.0, 40, 50), (4.0, 80, 25), (6.0, 120, 17)])
def test_beam_loss_blocks_of_table_2(percent, size, n_blocks):
    assert lidar.block_size(2000, percent) == size
    starts = lidar.block_starts(2000, size)
    assert len(starts) == n_blocks and np.all(starts % size == 0)
    rng = np.random.default_rng(0)
    state = lidar.BeamLossState()
    r = np.full(2000, 3.0)
    seen_starts, holds, current, run = set(), [], None, 0
    for _ in range(3000):
        out = lidar.beam_loss(r, percent, rng, state, R_INF, (2, 5))
        lost = np.flatnonzero(out == R_INF)
        assert lost[0] % size == 0 and np.all(np.diff(lost) == 1)
        assert len(lost) == min(size, 2000 - lost[0])  # 6 %: the tail block is 80 beams
        if lost[0] != current:
            if current is not None:
                holds.append(run)
            current, run = lost[0], 0
        run += 1
        seen_starts.add(int(lost[0]))
    # A block is kept 2-5 scans (two draws may pick the same block back to back).
    assert min(holds) >= 2 and np.mean(holds) < 6
    assert len(seen_starts) == n_blocks


def test_beam_loss_holds_are_two_to_five_scans():
    rng = np.random.default_rng(3)
    state = lidar.BeamLossState()
    holds = []
    for _ in range(2000):
        redraw = state.scans_left == 0
        lidar.beam_loss(np.ones(2000), 2.0, rng, state, R_INF, (2, 5))
        if redraw:
            holds.append(state.scans_left + 1)
    assert set(holds) == {2, 3, 4, 5}
    assert np.mean(holds) == pytest.approx(3.5, abs=0.1)
