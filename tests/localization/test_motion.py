import math

import numpy as np
import pytest

from fdd.localization.motion import MOTION_MODELS, OdometryDelta
from fdd.se2 import wrap_angle

ALPHAS = (0.2, 0.2, 0.2, 0.2)


def recovered(poses, start):
    """Invert the rotate-translate-rotate decomposition for every sampled pose."""
    dx, dy = poses[:, 0] - start[0], poses[:, 1] - start[1]
    trans = np.hypot(dx, dy)
    rot1 = wrap_angle(np.arctan2(dy, dx) - start[2])
    rot2 = wrap_angle(poses[:, 2] - start[2] - rot1)
    return rot1, trans, rot2


@pytest.mark.parametrize("name", ["nav2_diff", "ros1_diff"])
@pytest.mark.parametrize(
    "old,new",
    [((0.0, 0.0, 0.0), (0.25, 0.0, 0.0)), ((1.0, 2.0, 0.5), (1.1, 2.2, 0.9))],
)
@pytest.mark.parametrize("alpha", [0.2, 0.02])
def test_noise_statistics_match_formulas(name, old, new, alpha):
    model = MOTION_MODELS[name]((alpha,) * 4)
    delta = OdometryDelta.between(old, new)
    r1, t, r2 = abs(delta.rot1), delta.trans, abs(delta.rot2)
    terms = (
        alpha * (r1**2 + t**2),
        alpha * (t**2 + r1**2 + r2**2),
        alpha * (r2**2 + t**2),
    )
    expected = [math.sqrt(v) for v in terms] if name == "nav2_diff" else list(terms)
    assert model.stds(delta) == pytest.approx(expected)
    start = np.asarray(old)
    n = 200_000
    poses = model.sample(np.tile(start, (n, 1)), old, new, np.random.default_rng(0))
    rot1, trans, _ = recovered(poses, start)
    if max(expected) > 0.05:
        return  # large noise: trans_hat can change sign, so the parts are not recoverable
    assert np.std(trans) == pytest.approx(expected[1], rel=0.02)
    assert trans.mean() == pytest.approx(delta.trans, abs=4 * expected[1] / math.sqrt(n))
    assert np.std(wrap_angle(rot1 - delta.rot1)) == pytest.approx(expected[0], rel=0.02)
    total_yaw = wrap_angle(poses[:, 2] - start[2] - (delta.rot1 + delta.rot2))
    assert np.std(total_yaw) == pytest.approx(math.hypot(expected[0], expected[2]), rel=0.02)


def test_pure_rotation_has_no_heading_term():
    delta = OdometryDelta.between((0.0, 0.0, 0.0), (0.0, 0.0, 0.2))
    assert delta.rot1 == 0.0 and delta.trans == 0.0 and delta.rot2 == pytest.approx(0.2)
    s1, st, s2 = MOTION_MODELS["nav2_diff"](ALPHAS).stds(delta)
    assert s1 == 0.0
    assert st == pytest.approx(math.sqrt(0.2) * 0.2)  # alpha4 term: 0.089 m, as in nav2
    assert s2 == pytest.approx(math.sqrt(0.2) * 0.2)


def test_driving_backwards_is_not_a_half_turn():
    delta = OdometryDelta.between((0.0, 0.0, 0.0), (-0.25, 0.0, 0.0))
    assert abs(delta.rot1) == pytest.approx(math.pi)
    s1, _, _ = MOTION_MODELS["nav2_diff"](ALPHAS).stds(delta)
    assert s1 == pytest.approx(math.sqrt(0.2) * 0.25)  # rot1 counted as 0, not pi
