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
robot lacks: the map, the laser's mount, the scan and the pose the navigator uses. Beams that end
on an unmapped object near a mapped surface (clutter by a wall, a person) pass the gate, and a
few of them bend one least-squares fit into an offset and a bias; so the fit is refitted on the
beams within a few robust sigmas of the last one until that set stops changing (trimmed least
squares, the rejection step of robust scan matching).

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
REFITS = 10  # at most, least-squares refits on the inliers near the last fit (trimmed LS)
TRIM = 3.0  # robust sigmas (1.4826 MAD of the fit's residuals) an inlier may lie from the fit
SCALE_FLOOR = 0.01  # m; the robust sigma at least this, so a clean scan keeps its beams
FIT_TERMS = ("cos", "sin", "bias", "dx", "dy", "yaw")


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
    every BEAM_STEP-th beam is used, each scan on its own (``scan_fit``, compiled).

    A scan without a pose in the map (a recording without localisation: no map -> odom) has
    NaN residuals and fit, so every feature of it is undefined, not a number of a made-up pose.
    """
    # Imported here, not with the module: numba takes 0.4 s to import, which every process
    # reading the feature pool would pay.
    from fdd.features.scan_fit import fit_scans

    poses, ranges = np.asarray(poses, dtype=np.float64), np.asarray(ranges)
    located = np.isfinite(poses).all(axis=1)
    poses = np.ascontiguousarray(np.where(located[:, None], poses, 0.0))
    theta = sm.angles[::BEAM_STEP]
    n, b = len(ranges), len(theta)
    e, inlier = np.zeros((n, b)), np.zeros((n, b), dtype=bool)
    fit, rms, offset_only = np.zeros((n, len(FIT_TERMS))), np.zeros(n), np.zeros(n)
    fit_scans(
        sm.sdf, np.array(sm.origin), sm.resolution, np.array(sm.laser), np.cos(theta),
        np.sin(theta), poses, np.ascontiguousarray(ranges, dtype=np.float32), BEAM_STEP,
        float(range_max), NEWTON_STEPS, GATE, MIN_COS, CONVERGED, MIN_BEAMS, REFITS, TRIM,
        SCALE_FLOOR, e, inlier, fit, rms, offset_only,
    )  # fmt: skip
    if not located.all():
        lost = ~located
        e, fit = np.where(lost[:, None], np.nan, e), np.where(lost[:, None], np.nan, fit)
        rms, offset_only = np.where(lost, np.nan, rms), np.where(lost, np.nan, offset_only)
        inlier = inlier & located[:, None]
    return Residuals(e, inlier, fit, rms, offset_only, located)
