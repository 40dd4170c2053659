"""The scan against the map: each beam's signed range residual at the estimated pose, and a
per-scan fit that separates a LiDAR radial offset from a pose error.

A radial offset d0 (eq. 5: r + d0 cos theta) looks much like a displaced sensor, which AMCL
absorbs as a pose shift, so noise statistics of the scan barely see it. Its signature is
geometric: a pose error delta changes a beam hitting a surface of normal n at incidence a by
-delta . n / cos a (and a yaw error eps by -eps r (n . u_perp) / cos a), while the offset adds
d0 cos theta whatever the surface. The two differ wherever incidence varies, so one linear
least-squares fit per scan over the beams that hit the map,

    e_i = a cos theta_i + b sin theta_i + c + delta . g_i + eps h_i,

estimates the offset (a), a range bias (c) and the pose error AMCL made, from nothing a deployed
robot lacks: the map, the laser's mount, the scan and the pose the navigator uses.

Expected ranges are not cast from the sensor. Each beam's residual is found by walking back
from its measured endpoint to the map surface with Newton steps on the map's signed distance
field (two reach the cell-accurate surface of a straight wall): two bilinear lookups per beam
instead of a march across the room, so the cast costs a fraction of a run's extraction (the
features benchmark measures its share).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from fdd.sim.occupancy import OccupancyGrid

PAD = 12  # cells of occupied border, so endpoints just beyond an outer wall keep a distance
NEWTON_STEPS = 2  # the first from the endpoint, then one refinement
BEAM_STEP = 2  # every second logged beam: 175 of 350, for half the cost and the same fit
GATE = 0.5  # m; residuals beyond are unmapped objects (clutter, people) or other surfaces
MIN_COS = 0.3  # cos of incidence below which a beam grazes its surface: no reliable residual
MIN_BEAMS = 30  # inliers a scan needs for the fit; fewer give zeros
CONVERGED = 0.01  # m; a beam whose last Newton step is longer has not found its surface
FIT_TERMS = ("cos", "sin", "bias", "dx", "dy", "yaw")
CHUNK = 256  # scans per pass, so that a pass's (CHUNK, B / BEAM_STEP) temporaries stay in cache


@dataclass(frozen=True, eq=False)
class ScanMap:
    """The map as the residual needs it, and the laser's mount.

    ``sdf`` holds, per padded cell centre, the signed distance (m) to the nearest face between
    a free and an occupied cell: positive in free space, negative inside walls and obstacles.
    Cell (0, 0) of the padded grid has its lower-left corner at ``origin``.
    """

    sdf: np.ndarray  # (H + 2 PAD, W + 2 PAD) float32
    origin: tuple[float, float]
    resolution: float
    laser: tuple[float, float, float]  # (x m, y m, yaw rad) of the laser in base_link
    angles: np.ndarray  # (B,) rad, the logged beams' angles in the laser frame

    @classmethod
    def from_grid(cls, grid: OccupancyGrid, laser, angles: np.ndarray) -> ScanMap:
        occupied = np.pad(grid.occupied, PAD, constant_values=True)
        res = grid.resolution
        # Distances between cell centres; a face lies half a cell from either centre.
        outside = ndimage.distance_transform_edt(~occupied) * res - res / 2
        inside = ndimage.distance_transform_edt(occupied) * res - res / 2
        sdf = np.where(occupied, -inside, outside).astype(np.float32)
        origin = (grid.origin[0] - PAD * res, grid.origin[1] - PAD * res)
        laser = tuple(float(v) for v in laser)
        angles = np.array(angles, dtype=np.float64)
        sdf.flags.writeable = angles.flags.writeable = False  # one map serves many runs
        return cls(sdf, origin, res, laser, angles)

    def sample(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Bilinear sdf at world points (any shape), and its gradient (the bilinear patch's
        own derivatives, exact for a straight wall along a grid axis); clamped at the border."""
        h, w = self.sdf.shape
        inv = 1.0 / self.resolution
        fx = np.clip((x - self.origin[0]) * inv - 0.5, 0.0, w - 1.0001)
        fy = np.clip((y - self.origin[1]) * inv - 0.5, 0.0, h - 1.0001)
        j, i = fx.astype(np.int32), fy.astype(np.int32)
        tx, ty = fx - j, fy - i
        k = i * w + j
        f = self.sdf.ravel()
        f00, f01, f10, f11 = f.take(k), f[1:].take(k), f[w:].take(k), f[w + 1 :].take(k)
        bottom = f00 + (f01 - f00) * tx
        top = f10 + (f11 - f10) * tx
        d = bottom + (top - bottom) * ty
        gx = ((f01 - f00) + (f11 - f10 - f01 + f00) * ty) * inv
        gy = (top - bottom) * inv
        return d, gx, gy


@dataclass(frozen=True)
class Residuals:
    """Per scan (n rows): the beams' residuals and the fit (see the module docstring)."""

    e: np.ndarray  # (n, B / BEAM_STEP) m, measured - expected; 0 where not an inlier
    inlier: np.ndarray  # (n, B / BEAM_STEP) bool
    fit: np.ndarray  # (n, 6) FIT_TERMS: a, b, c, delta_x, delta_y (m, laser frame), eps (rad)
    fit_rms: np.ndarray  # (n,) m, rms of the inliers about the fit
    offset_only: np.ndarray  # (n,) m, a when the pose is taken as AMCL gives it (cos, sin, bias)
    located: np.ndarray  # (n,) bool: the scan's pose in the map is known; NaN values where not


def residuals(sm: ScanMap, poses: np.ndarray, ranges: np.ndarray, range_max: float) -> Residuals:
    """Residuals and fits of scans ``ranges`` (n, B) taken at base_link poses (n, 3), map frame;
    every BEAM_STEP-th beam is used. Scans are independent, so they go CHUNK at a time.

    A scan without a pose in the map (a recording without localisation: no map -> odom) has
    NaN residuals and fit, so every feature of it is undefined, not a number of a made-up pose.
    """
    poses, ranges = np.asarray(poses, dtype=np.float64), np.asarray(ranges)
    located = np.isfinite(poses).all(axis=1)
    poses = np.where(located[:, None], poses, 0.0)
    parts = [
        _residuals(sm, poses[k : k + CHUNK], ranges[k : k + CHUNK], range_max)
        for k in range(0, max(len(ranges), 1), CHUNK)
    ]
    e, inlier, fit, rms, offset_only = (np.concatenate([p[k] for p in parts]) for k in range(5))
    if not located.all():
        lost = ~located
        e, fit = np.where(lost[:, None], np.nan, e), np.where(lost[:, None], np.nan, fit)
        rms, offset_only = np.where(lost, np.nan, rms), np.where(lost, np.nan, offset_only)
        inlier = inlier & located[:, None]
    return Residuals(e, inlier, fit, rms, offset_only, located)


def _residuals(
    sm: ScanMap, poses: np.ndarray, ranges: np.ndarray, range_max: float
) -> tuple[np.ndarray, ...]:
    f32 = np.float32
    x, y, yaw = (np.asarray(v, dtype=np.float64)[:, None] for v in poses.T)
    lx, ly, lyaw = sm.laser
    ox = (x + np.cos(yaw) * lx - np.sin(yaw) * ly).astype(f32)
    oy = (y + np.sin(yaw) * lx + np.cos(yaw) * ly).astype(f32)
    theta = sm.angles[::BEAM_STEP]
    ct, st = np.cos(theta).astype(f32), np.sin(theta).astype(f32)
    c, s = np.cos(yaw + lyaw).astype(f32), np.sin(yaw + lyaw).astype(f32)
    ux, uy = c * ct - s * st, s * ct + c * st  # the beams' map-frame directions
    r = ranges[:, ::BEAM_STEP].astype(f32)
    valid = (r > 0.0) & (r < range_max)
    r = np.where(valid, r, f32(0.0))
    e = np.zeros_like(r)
    for _ in range(NEWTON_STEPS):
        along = r - e
        d, gx, gy = sm.sample(ox + along * ux, oy + along * uy)
        norm = _at_least(np.hypot(gx, gy), f32(1e-6))
        nx, ny = gx / norm, gy / norm  # towards free space
        cos_inc = -(ux * nx + uy * ny)
        step = d / _at_least(cos_inc, f32(MIN_COS))
        e -= step
    inlier = valid & (np.abs(e) < GATE) & (cos_inc > MIN_COS) & (np.abs(step) < CONVERGED)
    e = np.where(inlier, e, f32(0.0))
    # Basis in the laser frame: the normals rotated by -(yaw + laser yaw).
    inv_cos = 1.0 / _at_least(cos_inc, f32(MIN_COS))
    cols = [
        np.broadcast_to(ct, r.shape),
        np.broadcast_to(st, r.shape),
        np.ones_like(r),
        -(c * nx + s * ny) * inv_cos,
        -(-s * nx + c * ny) * inv_cos,
        -(r - e) * (-uy * nx + ux * ny) * inv_cos,
    ]
    fit, rms, offset_only = _fit(np.stack(cols, axis=1), e, inlier.astype(f32))
    return e, inlier, fit, rms, offset_only


def _at_least(x: np.ndarray, floor) -> np.ndarray:
    """``np.maximum(x, floor)`` for a scalar floor, through ``np.clip``'s loop (numpy 2.4's
    maximum against a scalar is about three times slower; the values are the same)."""
    return np.clip(x, floor, np.inf)


def _fit(basis: np.ndarray, e: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, ...]:
    """Least squares per row over its inliers (weights ``w``, 0 or 1) through the normal
    equations, with a ridge of 1e-6 of the mean diagonal so a direction the beams do not
    constrain gets ~0 rather than noise; rows with fewer than MIN_BEAMS inliers give zeros.
    Also the offset term of the fit on the first three terms alone (the pose as given)."""
    x = basis * w[:, None, :]  # (n, k, B)
    gram = (x @ x.transpose(0, 2, 1)).astype(np.float64)
    rhs = (x @ e[:, :, None]).astype(np.float64)
    enough = w.sum(axis=1) >= MIN_BEAMS

    def solve(k: int) -> np.ndarray:
        g = gram[:, :k, :k]
        ridge = 1e-6 * np.trace(g, axis1=1, axis2=2)[:, None, None] / k + 1e-12
        coef = np.linalg.solve(g + ridge * np.eye(k), rhs[:, :k])[..., 0]
        return np.where(enough[:, None], coef, 0.0)

    coef = solve(basis.shape[1])
    resid = e - (coef[:, None, :].astype(np.float32) @ x)[:, 0, :]
    rms = np.sqrt((resid * resid * w).sum(axis=1) / np.maximum(w.sum(axis=1), 1.0))
    return coef, np.where(enough, rms, 0.0), solve(3)[:, 0]
