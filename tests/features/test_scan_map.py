"""The scan against the map, checked against an analytic ray cast in a room whose grid is exact
(axis-aligned faces on cell boundaries), and against the radial offset of the paper's eq. 5."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.faults.lidar import radial_offset
from fdd.features.scan_map import BEAM_STEP, FIT_TERMS, ScanMap, residuals
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.occupancy import OCCUPIED, OccupancyGrid
from tests.analytic import cast_scene

RES = 0.05
LASER = (0.004, 0.0, np.pi)  # the Stretch's mount (assets/stretch_mjcf)
ANGLES = beam_angles(2000)[logged_indices(2000, 350)]
# Interior faces at x = +-3, y = +-4; one box obstacle [0.5, 1.5] x [1.0, 1.6].
WALLS = [((0.0, 4.05), (3.1, 0.05), 0.0), ((0.0, -4.05), (3.1, 0.05), 0.0),
         ((3.05, 0.0), (0.05, 4.1), 0.0), ((-3.05, 0.0), (0.05, 4.1), 0.0)]  # fmt: skip
BOX = ((1.0, 1.3), (0.5, 0.3), 0.0)
TRUE_POSE = np.array([-1.0, -0.5, 0.7])


def room_map() -> ScanMap:
    origin = (-3.1, -4.1)
    rows, cols = np.mgrid[0:164, 0:124]
    x, y = origin[0] + (cols + 0.5) * RES, origin[1] + (rows + 0.5) * RES
    (cx, cy), (hx, hy), _ = BOX
    occupied = (np.abs(x) > 3) | (np.abs(y) > 4) | ((np.abs(x - cx) < hx) & (np.abs(y - cy) < hy))
    grid = OccupancyGrid(np.where(occupied, OCCUPIED, 0).astype(np.uint8), origin, RES)
    return ScanMap.from_grid(grid, LASER, ANGLES)


def scan_from(pose) -> np.ndarray:
    """The analytic scan (350,) of a laser on base_link ``pose`` in the room."""
    x, y, yaw = pose
    origin = np.array([x + np.cos(yaw) * LASER[0], y + np.sin(yaw) * LASER[0]])
    phi = yaw + LASER[2] + ANGLES
    dirs = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    return cast_scene(origin, dirs, [*WALLS, BOX], [])


def fit_of(ranges, pose) -> dict[str, float]:
    res = residuals(room_map(), np.asarray(pose)[None], np.asarray(ranges)[None], 12.0)
    return dict(zip(FIT_TERMS, res.fit[0], strict=True)) | {"share": res.inlier.mean()}


def to_map(delta_laser, yaw) -> np.ndarray:
    """A laser-frame displacement (dx, dy) as a map-frame one, for base_link yaw ``yaw``."""
    a = yaw + LASER[2]
    dx, dy = delta_laser
    return np.array([np.cos(a) * dx - np.sin(a) * dy, np.sin(a) * dx + np.cos(a) * dy])


def test_residuals_vanish_at_the_true_pose():
    ranges = scan_from(TRUE_POSE)
    res = residuals(room_map(), TRUE_POSE[None], ranges[None], 12.0)
    assert res.e.shape == (1, 350 // BEAM_STEP)
    assert res.inlier.mean() > 0.85  # corners and grazing beams are the rest
    e = np.abs(res.e[res.inlier])
    assert np.median(e) < 1e-5 and e.max() < 5e-3  # the worst beams end near a corner
    assert np.abs(res.fit[0]).max() < 2e-3 and res.fit_rms[0] < 1e-3


def test_a_scan_without_a_pose_in_the_map_has_undefined_residuals():
    # A recording without localisation: NaN poses give NaN fits, and the located scans
    # around them the values they have alone.
    ranges = np.stack([scan_from(TRUE_POSE)] * 3)
    poses = np.stack([TRUE_POSE, np.full(3, np.nan), TRUE_POSE])
    res = residuals(room_map(), poses, ranges, 12.0)
    alone = residuals(room_map(), TRUE_POSE[None], ranges[:1], 12.0)
    assert res.located.tolist() == [True, False, True]
    assert np.isnan(res.fit[1]).all() and np.isnan(res.fit_rms[1]) and np.isnan(res.e[1]).all()
    assert not res.inlier[1].any()
    for k in (0, 2):
        np.testing.assert_array_equal(res.fit[k], alone.fit[0])
        np.testing.assert_array_equal(res.e[k], alone.e[0])


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.25, 0.25))
def test_fit_recovers_the_radial_offset_of_eq_5(d0):
    ranges = radial_offset(scan_from(TRUE_POSE), ANGLES, d0, 20.0)
    fit = fit_of(ranges, TRUE_POSE)
    assert fit["cos"] == pytest.approx(d0, abs=3e-3)
    assert abs(fit["dx"]) < 3e-3 and abs(fit["dy"]) < 3e-3 and abs(fit["bias"]) < 3e-3


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.1, 0.1), st.floats(-0.1, 0.1))
def test_fit_recovers_a_pose_error_in_the_laser_frame(dx, dy):
    """The estimate at true + delta: the fit's delta is that displacement, not an offset
    (within 10 %: beams ending near a corner or the box's edge meet another face)."""
    ranges = scan_from(TRUE_POSE)
    estimate = TRUE_POSE + np.append(to_map((dx, dy), TRUE_POSE[2]), 0.0)
    fit = fit_of(ranges, estimate)
    assert fit["dx"] == pytest.approx(dx, rel=0.1, abs=3e-3)
    assert fit["dy"] == pytest.approx(dy, rel=0.1, abs=3e-3)
    assert abs(fit["cos"]) < 3e-3 + 0.05 * np.hypot(dx, dy)


def test_offset_and_pose_error_together_are_told_apart():
    """What AMCL does to an offset: it moves the pose; the fit still finds d0 beside it."""
    d0, shift = 0.2, (-0.1, 0.02)
    ranges = radial_offset(scan_from(TRUE_POSE), ANGLES, d0, 20.0)
    estimate = TRUE_POSE + np.append(to_map(shift, TRUE_POSE[2]), 0.0)
    fit = fit_of(ranges, estimate)
    assert fit["cos"] == pytest.approx(d0, abs=5e-3)
    assert (fit["dx"], fit["dy"]) == pytest.approx(shift, abs=5e-3)


def test_a_small_yaw_error_is_fitted_as_yaw():
    ranges = scan_from(TRUE_POSE)
    fit = fit_of(ranges, TRUE_POSE + [0.0, 0.0, 0.01])
    assert fit["yaw"] == pytest.approx(0.01, abs=1e-3)
    assert abs(fit["cos"]) < 3e-3


def test_unmapped_objects_and_no_returns_are_not_inliers():
    ranges = scan_from(TRUE_POSE)
    ranges[:40] = 0.4 * ranges[:40]  # a person in front of the wall
    ranges[40:80] = 20.0  # no return
    res = residuals(room_map(), TRUE_POSE[None], ranges[None], 12.0)
    assert not res.inlier[0, : 80 // BEAM_STEP].any()
    assert np.abs(res.fit[0]).max() < 2e-3


@pytest.mark.parametrize("start", [0, 60, 120, 200])
def test_an_unmapped_object_inside_the_gate_does_not_bend_the_fit(start, monkeypatch):
    """40 beams end 30 cm short of their wall (clutter standing near it, inside GATE), with a
    10 cm offset on the scan: one least-squares fit reads up to 10 cm of offset and 4 cm of
    range bias that are not there; refitted on the beams near the fit, it reads d0 alone."""
    import fdd.features.scan_map as scan_map

    ranges = radial_offset(scan_from(TRUE_POSE), ANGLES, 0.1, 20.0)
    ranges[start : start + 40] -= 0.3
    fit = fit_of(ranges, TRUE_POSE)
    assert fit["cos"] == pytest.approx(0.1, abs=1e-3)
    assert max(abs(fit[k]) for k in ("sin", "bias", "dx", "dy", "yaw")) < 1e-3
    monkeypatch.setattr(scan_map, "REFITS", 0)
    once = fit_of(ranges, TRUE_POSE)
    assert abs(once["cos"] - 0.1) > 0.03 or abs(once["bias"]) > 0.02


def test_too_few_inliers_give_zeros():
    """20 beams hit the map with a 5 cm offset (a fit would read it); below MIN_BEAMS = 30
    inliers the scan gives zeros, and with 40 it gives the offset."""
    ranges = radial_offset(scan_from(TRUE_POSE), ANGLES, 0.05, 20.0)
    few, more = np.full(350, 20.0), np.full(350, 20.0)
    few[: 20 * BEAM_STEP] = ranges[: 20 * BEAM_STEP]
    more[: 40 * BEAM_STEP] = ranges[: 40 * BEAM_STEP]
    res = residuals(room_map(), np.stack([TRUE_POSE] * 2), np.stack([few, more]), 12.0)
    assert res.inlier[0].sum() == 20 and np.abs(res.e[0]).max() > 0.01
    assert not res.fit[0].any() and res.fit_rms[0] == 0.0
    assert res.fit[1, 0] != 0.0


def test_a_laser_mounted_off_the_axis_and_far_endpoints():
    """A laser 5 cm to the side and yawed, and beams past the padded grid: the fit still
    reads the offset, and endpoints off the grid are not inliers."""
    laser = (0.02, 0.05, np.pi / 2)
    x, y, yaw = TRUE_POSE
    origin = np.array([x + np.cos(yaw) * laser[0] - np.sin(yaw) * laser[1],
                       y + np.sin(yaw) * laser[0] + np.cos(yaw) * laser[1]])  # fmt: skip
    phi = yaw + laser[2] + ANGLES
    ranges = cast_scene(origin, np.stack([np.cos(phi), np.sin(phi)], axis=1), [*WALLS, BOX], [])
    ranges = radial_offset(ranges, ANGLES, 0.1, 20.0)
    ranges[:10] = 11.9  # beyond every wall and the grid's padding
    grid_map = room_map()
    moved = ScanMap(grid_map.sdf, grid_map.origin, grid_map.resolution, laser, ANGLES)
    res = residuals(moved, TRUE_POSE[None], ranges[None], 12.0)
    assert not res.inlier[0, : 10 // BEAM_STEP].any()
    assert res.fit[0, 0] == pytest.approx(0.1, abs=3e-3)
