"""LiDAR odometry: the laser's motion between consecutive scans, by point-to-line ICP.

Every pair of a run's consecutive scans is matched at once, as (pairs, beams) arrays. Each
point of the newer scan, moved by the current estimate into the older scan's frame, is
associated by its bearing with the segment between the two older points that bracket it
(projective association: a scan's points are ordered by angle, so the bracketing pair is a
``searchsorted`` away, with no tree to build or query). The point's distance along that
segment's normal is the residual (Censi 2008, PL-ICP); linearised in the rotation, each
iteration solves one 3 x 3 normal-equation system per pair. The estimate starts from the
previous pair's motion when that pair was trusted (a base moves at nearly constant velocity
over 0.1 s), else at rest; never at the wheel odometry, so LiDAR odometry stays an estimate
independent of the encoders. From rest, the pairs of a turning base or of noisy scans can
end on the iteration cap or in a wrong minimum, and the residuals' noise estimates and
CUSUMs carry the error.

A pair whose normal matrix is poorly conditioned (a corridor constrains no motion along it),
or with too few matched points, is marked invalid rather than trusted (reference/redundancy.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

ITERATIONS = 20  # at most, from rest; 10 Hz scans move a base by at most a few cm and degrees
CONVERGED = 1e-5  # m or rad, far below a scan pair's noise: a step this small ends the iterations
GATES = (0.2, 0.1, 0.05)  # m, residual gates of the first iterations, then the last one stays
SEGMENT_MAX = 0.25  # m; two neighbouring returns farther apart lie on different surfaces
MIN_PAIRS = 40  # matched points a pair needs
MIN_EIGEN = 1e-3  # smallest eigenvalue of the normal matrix per matched point: well constrained


@dataclass(frozen=True)
class Motion:
    """Per scan pair (k-1, k): scan k's laser pose in scan k-1's frame, and its validity."""

    x: np.ndarray  # (P,) m
    y: np.ndarray  # (P,) m
    yaw: np.ndarray  # (P,) rad
    valid: np.ndarray  # (P,) bool


def scan_motion(
    prev: np.ndarray,
    curr: np.ndarray,
    angles: np.ndarray,
    range_max: float,
    guess: tuple[float, float, float] | None = None,
) -> Motion:
    """The laser's motion from each scan of ``prev`` (P, B) to the same row of ``curr`` (m);
    ``angles`` (B,) rad ascending, returns at or beyond ``range_max`` (and NaN) are not points.
    ``guess``: where the first pair's iterations start (the trusted motion of the pair before
    it, from an earlier block), else at rest."""
    prev = np.ascontiguousarray(prev, np.float64)
    curr = np.ascontiguousarray(curr, np.float64)
    out = np.zeros((len(prev), 5))
    start = np.array(guess if guess is not None else (0.0, 0.0, 0.0), np.float64)
    _match(
        prev, curr, np.asarray(angles, np.float64), float(range_max), np.array(GATES), start, out
    )
    valid = (out[:, 3] >= MIN_PAIRS) & (out[:, 4] > MIN_EIGEN)
    return Motion(out[:, 0], out[:, 1], out[:, 2], valid)


@numba.njit(cache=True)
def _match(prev, curr, angles, range_max, gates, start, out):  # pragma: no cover (compiled)
    """Per pair: ICP from the previous pair's motion if it was trusted, else at rest (the
    first pair from ``start``); out holds x, y, yaw, matched points, smallest eigenvalue per
    matched point of the last normal matrix. Loops run in a fixed order: the same sums on
    every machine."""
    n_pairs, n_beams = prev.shape
    cos, sin = np.cos(angles), np.sin(angles)
    step_angle = (angles[-1] - angles[0]) / (n_beams - 1)
    px, py = np.zeros(n_beams), np.zeros(n_beams)
    nx, ny = np.zeros(n_beams), np.zeros(n_beams)
    seg_ok = np.zeros(n_beams, np.bool_)
    a, g = np.zeros((3, 3)), np.zeros(3)
    for p in range(n_pairs):
        for b in range(n_beams):
            r = prev[p, b]
            ok = r > 0 and r < range_max  # False for NaN
            px[b], py[b] = (r * cos[b], r * sin[b]) if ok else (0.0, 0.0)
            seg_ok[b] = ok
        for b in range(n_beams - 1):
            sx, sy = px[b + 1] - px[b], py[b + 1] - py[b]
            length = np.sqrt(sx * sx + sy * sy)
            both = seg_ok[b] and seg_ok[b + 1] and 0 < length < SEGMENT_MAX
            nx[b], ny[b] = (-sy / length, sx / length) if both else (0.0, 0.0)
            seg_ok[b] = both
        seg_ok[n_beams - 1] = False
        if p == 0:
            tx, ty, th = start[0], start[1], start[2]
        elif out[p - 1, 3] >= MIN_PAIRS and out[p - 1, 4] > MIN_EIGEN:
            tx, ty, th = out[p - 1, 0], out[p - 1, 1], out[p - 1, 2]
        else:
            tx = ty = th = 0.0
        count = 0
        for it in range(ITERATIONS):
            gate = gates[min(it, len(gates) - 1)]
            c, s = np.cos(th), np.sin(th)
            shift = int(np.floor(th / step_angle))
            a[:] = 0.0
            g[:] = 0.0
            count = 0
            for b in range(n_beams):
                r = curr[p, b]
                if not (r > 0 and r < range_max):
                    continue
                qx = c * r * cos[b] - s * r * sin[b] + tx
                qy = s * r * cos[b] + c * r * sin[b] + ty
                # The older segment whose rays bracket q: from this beam turned by the
                # estimate, stepped by the sign of q against the segment's rays.
                j = min(max(b + shift, 0), n_beams - 2)
                while j > 0 and cos[j] * qy - sin[j] * qx < 0:
                    j -= 1
                while j < n_beams - 2 and cos[j + 1] * qy - sin[j + 1] * qx > 0:
                    j += 1
                if not seg_ok[j]:
                    continue
                e = nx[j] * (qx - px[j]) + ny[j] * (qy - py[j])
                if abs(e) >= gate:
                    continue
                # d e / d(x, y, yaw): the normal, and the normal against the point turned 90 deg.
                j0, j1, j2 = nx[j], ny[j], -nx[j] * (qy - ty) + ny[j] * (qx - tx)
                a[0, 0] += j0 * j0
                a[0, 1] += j0 * j1
                a[0, 2] += j0 * j2
                a[1, 1] += j1 * j1
                a[1, 2] += j1 * j2
                a[2, 2] += j2 * j2
                g[0] += j0 * e
                g[1] += j1 * e
                g[2] += j2 * e
                count += 1
            a[1, 0], a[2, 0], a[2, 1] = a[0, 1], a[0, 2], a[1, 2]
            if count < MIN_PAIRS:
                break
            s0, s1, s2 = _solve3(a, g)
            tx, ty, th = tx - s0, ty - s1, th - s2
            if it >= len(gates) and max(abs(s0), abs(s1), abs(s2)) < CONVERGED:
                break
        out[p, 0], out[p, 1], out[p, 2], out[p, 3] = tx, ty, th, count
        out[p, 4] = _smallest_eigenvalue(a) / max(count, 1) if count >= MIN_PAIRS else 0.0


# Closed forms for 3 x 3 symmetric matrices, not LAPACK: plain arithmetic in a fixed order is
# the same on every CPU, where a LAPACK build may pick its kernels by the machine.


@numba.njit(cache=True)
def _solve3(a, g):  # pragma: no cover (compiled)
    """x with (a + 1e-9 I) x = g, a symmetric positive semi-definite: by Cholesky."""
    l00 = np.sqrt(a[0, 0] + 1e-9)
    l10 = a[1, 0] / l00
    l20 = a[2, 0] / l00
    l11 = np.sqrt(max(a[1, 1] + 1e-9 - l10 * l10, 1e-18))
    l21 = (a[2, 1] - l20 * l10) / l11
    l22 = np.sqrt(max(a[2, 2] + 1e-9 - l20 * l20 - l21 * l21, 1e-18))
    y0 = g[0] / l00
    y1 = (g[1] - l10 * y0) / l11
    y2 = (g[2] - l20 * y0 - l21 * y1) / l22
    x2 = y2 / l22
    x1 = (y1 - l21 * x2) / l11
    x0 = (y0 - l10 * x1 - l20 * x2) / l00
    return x0, x1, x2


@numba.njit(cache=True)
def _smallest_eigenvalue(a):  # pragma: no cover (compiled)
    """The smallest eigenvalue of the symmetric a, by the trigonometric closed form."""
    off = a[0, 1] ** 2 + a[0, 2] ** 2 + a[1, 2] ** 2
    q = (a[0, 0] + a[1, 1] + a[2, 2]) / 3
    d0, d1, d2 = a[0, 0] - q, a[1, 1] - q, a[2, 2] - q
    p = np.sqrt((d0 * d0 + d1 * d1 + d2 * d2 + 2 * off) / 6)
    if p < 1e-300:
        return q
    b00, b11, b22 = d0 / p, d1 / p, d2 / p
    b01, b02, b12 = a[0, 1] / p, a[0, 2] / p, a[1, 2] / p
    det = (
        b00 * (b11 * b22 - b12 * b12)
        - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02)
    )
    phi = np.arccos(min(max(det / 2, -1.0), 1.0)) / 3
    return q + 2 * p * np.cos(phi + 2 * np.pi / 3)


def base_motion(m: Motion, laser: tuple[float, float, float]) -> Motion:
    """The base's motion from the laser's, for a laser mounted at ``laser`` (x, y, yaw) in
    base_link: T_base = L T_laser L^-1."""
    lx, ly, lth = laser
    c, s = np.cos(lth), np.sin(lth)
    # L T: the laser motion's translation rotated into base axes, plus the mount's.
    tx, ty = lx + c * m.x - s * m.y, ly + s * m.x + c * m.y
    # (L T) L^-1: subtract the mount turned by the motion's rotation.
    cy, sy = np.cos(m.yaw), np.sin(m.yaw)
    bx = tx - (cy * lx - sy * ly)
    by = ty - (sy * lx + cy * ly)
    return Motion(bx, by, m.yaw, m.valid)
