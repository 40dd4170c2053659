"""The scan against the map, compiled: each scan's walk from its endpoints to the map surface
and its least-squares fit in one pass over its beams (``scan_map`` says what and why).

One scan at a time, in float64 and a fixed order: each Newton step reads the distance field at
every beam's endpoint before the next step (the beams' chains of lookups and divisions are
independent, so the CPU overlaps them), then the inliers' normal equations are summed beam by
beam and solved by Cholesky. No (scans, beams) temporaries are made, and no BLAS or LAPACK
kernel, which a machine may pick by its CPU, touches a value. numpy's error model: a division
is IEEE's, without a zero check per division.
"""

from __future__ import annotations

import numba
import numpy as np

TERMS = 6  # cos, sin, bias, dx, dy, yaw (scan_map.FIT_TERMS)
AS_GIVEN = 3  # the first three: the offset with the pose taken as given


@numba.njit(cache=True, error_model="numpy")
def fit_scans(
    sdf, origin, resolution, laser, cos_t, sin_t, poses, ranges, step, range_max,
    newton_steps, gate, min_cos, converged, min_beams, refits, trim, scale_floor,
    e, inlier, fit, rms, offset_only,
):  # pragma: no cover (compiled)  # fmt: skip
    """Per scan k (``ranges[k, ::step]`` at base_link pose ``poses[k]``, map frame): the
    residuals ``e[k]`` (0 where not an inlier), ``inlier[k]``, the fit ``fit[k]``, the inliers'
    rms about it and the as-given offset; every output is written in place. The fit is refitted
    on the inliers within ``trim`` robust sigmas of the last fit (at least ``scale_floor``)
    until that set stops changing, ``refits`` times at most, while ``min_beams`` remain."""
    h, w = sdf.shape
    inv = 1.0 / resolution
    lx, ly, lyaw = laser
    n_beams = cos_t.shape[0]
    basis = np.zeros((n_beams, TERMS))
    target, dev = np.zeros(n_beams), np.zeros(n_beams)
    used = np.zeros(n_beams, dtype=np.bool_)
    gram = np.zeros((TERMS, TERMS))
    rhs = np.zeros(TERMS)
    # Per beam of the scan, step by step.
    r, ux, uy = np.zeros(n_beams), np.zeros(n_beams), np.zeros(n_beams)
    err, nx, ny = np.zeros(n_beams), np.zeros(n_beams), np.zeros(n_beams)
    cos_inc, step_len = np.zeros(n_beams), np.zeros(n_beams)
    for k in range(poses.shape[0]):
        x, y, yaw = poses[k, 0], poses[k, 1], poses[k, 2]
        ox = x + np.cos(yaw) * lx - np.sin(yaw) * ly
        oy = y + np.sin(yaw) * lx + np.cos(yaw) * ly
        c, s = np.cos(yaw + lyaw), np.sin(yaw + lyaw)
        for b in range(n_beams):
            value = ranges[k, b * step]
            r[b] = value if value > 0.0 and value < range_max else 0.0  # NaN is not valid
            ux[b], uy[b] = c * cos_t[b] - s * sin_t[b], s * cos_t[b] + c * sin_t[b]
            err[b] = 0.0
        for _ in range(newton_steps):
            for b in range(n_beams):
                along = r[b] - err[b]
                d, gx, gy = _sample(sdf, h, w, origin, inv, ox + along * ux[b], oy + along * uy[b])
                inv_norm = 1.0 / max(np.sqrt(gx * gx + gy * gy), 1e-6)
                nx[b], ny[b] = gx * inv_norm, gy * inv_norm  # towards free space
                cos_inc[b] = -(ux[b] * nx[b] + uy[b] * ny[b])
                step_len[b] = d / max(cos_inc[b], min_cos)
                err[b] -= step_len[b]
        gram[:] = 0.0
        rhs[:] = 0.0
        count = 0
        for b in range(n_beams):
            inlier[k, b] = (
                r[b] > 0.0
                and abs(err[b]) < gate
                and cos_inc[b] > min_cos
                and abs(step_len[b]) < converged
            )
            e[k, b] = err[b] if inlier[k, b] else 0.0
            if not inlier[k, b]:
                continue
            inv_cos = 1.0 / cos_inc[b]
            terms = (
                cos_t[b], sin_t[b], 1.0,
                # The normal in the laser frame (turned by -(yaw + laser yaw)), and the yaw term.
                -(c * nx[b] + s * ny[b]) * inv_cos,
                -(-s * nx[b] + c * ny[b]) * inv_cos,
                -(r[b] - err[b]) * (-uy[b] * nx[b] + ux[b] * ny[b]) * inv_cos,
            )  # fmt: skip
            for i in range(TERMS):
                basis[count, i] = terms[i]
            target[count] = err[b]
            count += 1
        fit[k, :] = 0.0
        rms[k] = offset_only[k] = 0.0
        if count < min_beams:
            continue
        used[:count] = True
        _normal_equations(basis, target, used, count, gram, rhs)
        coef = _ridge_solve(gram, rhs, TERMS)
        offset_only[k] = _ridge_solve(gram, rhs, AS_GIVEN)[0]
        for _ in range(refits):
            _deviations(basis, target, coef, count, dev)
            limit = trim * max(1.4826 * np.median(dev[:count]), scale_floor)
            changed, kept = False, 0
            for m in range(count):
                near = dev[m] < limit
                changed = changed or near != used[m]
                kept += near
            if not changed or kept < min_beams:
                break
            for m in range(count):
                used[m] = dev[m] < limit
            _normal_equations(basis, target, used, count, gram, rhs)
            coef = _ridge_solve(gram, rhs, TERMS)
            offset_only[k] = _ridge_solve(gram, rhs, AS_GIVEN)[0]
        fit[k, :] = coef
        _deviations(basis, target, coef, count, dev)
        total = 0.0
        for m in range(count):
            total += dev[m] * dev[m]
        rms[k] = np.sqrt(total / count)


@numba.njit(cache=True, error_model="numpy")
def _deviations(basis, target, coef, count, dev):  # pragma: no cover (compiled)
    """|residual| of each of the ``count`` inliers about the fit ``coef``, into ``dev``."""
    for m in range(count):
        model = 0.0
        for i in range(TERMS):
            model += coef[i] * basis[m, i]
        dev[m] = abs(target[m] - model)


@numba.njit(cache=True, error_model="numpy")
def _normal_equations(basis, target, used, count, gram, rhs):  # pragma: no cover (compiled)
    """The normal equations (``gram``, symmetric, and ``rhs``, in place) of the ``used`` ones
    of the first ``count`` inliers, summed in beam order."""
    gram[:] = 0.0
    rhs[:] = 0.0
    for m in range(count):
        if not used[m]:
            continue
        for i in range(TERMS):
            rhs[i] += basis[m, i] * target[m]
            for j in range(i, TERMS):
                gram[i, j] += basis[m, i] * basis[m, j]
    for i in range(TERMS):
        for j in range(i):
            gram[i, j] = gram[j, i]


@numba.njit(cache=True, error_model="numpy")
def _sample(sdf, h, w, origin, inv, x, y):  # pragma: no cover (compiled)
    """The bilinear distance at (x, y) and its gradient, the patch's own derivatives (exact
    for a straight wall along a grid axis); clamped at the border."""
    fx = min(max((x - origin[0]) * inv - 0.5, 0.0), w - 1.0001)
    fy = min(max((y - origin[1]) * inv - 0.5, 0.0), h - 1.0001)
    j, i = int(fx), int(fy)
    tx, ty = fx - j, fy - i
    f00, f01 = float(sdf[i, j]), float(sdf[i, j + 1])
    f10, f11 = float(sdf[i + 1, j]), float(sdf[i + 1, j + 1])
    bottom = f00 + (f01 - f00) * tx
    top = f10 + (f11 - f10) * tx
    d = bottom + (top - bottom) * ty
    gx = ((f01 - f00) + (f11 - f10 - f01 + f00) * ty) * inv
    gy = (top - bottom) * inv
    return d, gx, gy


@numba.njit(cache=True, error_model="numpy")
def _ridge_solve(gram, rhs, k):  # pragma: no cover (compiled)
    """x with (G + ridge I) x = rhs over the first k terms, the ridge 1e-6 of G's mean diagonal
    (plus 1e-12), so a direction the beams do not constrain gets ~0 rather than noise: by
    Cholesky, in a fixed order."""
    trace = 0.0
    for i in range(k):
        trace += gram[i, i]
    ridge = 1e-6 * trace / k + 1e-12
    low = np.zeros((k, k))
    for i in range(k):
        for j in range(i + 1):
            acc = gram[i, j] + (ridge if i == j else 0.0)
            for m in range(j):
                acc -= low[i, m] * low[j, m]
            low[i, j] = np.sqrt(max(acc, 1e-300)) if i == j else acc / low[j, j]
    y = np.zeros(k)
    for i in range(k):
        acc = rhs[i]
        for m in range(i):
            acc -= low[i, m] * y[m]
        y[i] = acc / low[i, i]
    x = np.zeros(k)
    for i in range(k - 1, -1, -1):
        acc = y[i]
        for m in range(i + 1, k):
            acc -= low[m, i] * x[m]
        x[i] = acc / low[i, i]
    return x
