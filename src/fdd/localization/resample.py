"""KLD-sampling resampling and cluster statistics of a particle set (nav2 pf.c semantics)."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


def kld_limit(k, pf_err: float, pf_z: float, n_min: int, n_max: int) -> np.ndarray:
    """Particles needed for ``k`` occupied histogram bins (Fox 2003), clipped to [n_min, n_max].

    ``pf_z`` is used literally, as nav2 does; ``k <= 1`` asks for ``n_max`` as in pf.c.
    """
    k = np.asarray(k, dtype=float)
    km1 = np.maximum(k - 1.0, 1.0)
    b = 2.0 / (9.0 * km1)
    n = np.ceil(km1 / (2.0 * pf_err) * (1.0 - b + np.sqrt(b) * pf_z) ** 3)
    return np.where(k <= 1, n_max, np.clip(n, n_min, n_max)).astype(np.int64)


def bin_keys(poses: np.ndarray, bins) -> np.ndarray:
    """Integer histogram keys (N, 3) of poses (x m, y m, yaw rad; yaw not wrapped, as pf_kdtree)."""
    return np.floor(poses / np.asarray(bins)).astype(np.int64)


@functools.cache
def _limits(pf_err: float, pf_z: float, n_min: int, n_max: int) -> np.ndarray:
    """The KLD limit for every bin count a set of at most ``n_max`` draws can fill."""
    out = kld_limit(np.arange(n_max + 1), pf_err, pf_z, n_min, n_max)
    out.flags.writeable = False
    return out


def kld_resample(
    poses: np.ndarray,
    weights: np.ndarray,
    rng: np.random.Generator,
    *,
    bins,
    pf_err: float,
    pf_z: float,
    n_min: int,
    n_max: int,
    w_diff: float = 0.0,
    random_poses: Callable[[int], np.ndarray] | None = None,
) -> np.ndarray:
    """Draw a new set: multinomial draws (with probability ``w_diff`` a random pose instead),
    stopping at the first count exceeding the KLD limit of the bins filled so far.

    Draws are made all at once and the sequential stopping rule of pf.c is applied to them
    (``kernels.kld_stop``), which gives the same set as drawing one at a time.
    """
    from fdd.localization.kernels import box_indices, kld_stop, multinomial

    cdf = np.cumsum(weights)
    drawn = multinomial(poses, cdf, rng.random(n_max) * cdf[-1])
    if w_diff > 0.0 and random_poses is not None:
        inject = rng.random(n_max) < w_diff
        if inject.any():
            drawn[inject] = random_poses(int(inject.sum()))
    limits = _limits(float(pf_err), float(pf_z), int(n_min), int(n_max))
    return drawn[: kld_stop(*box_indices(bin_keys(drawn, bins)), limits)]


@dataclass(frozen=True)
class SetStats:
    """What AMCL publishes and logs about a weighted particle set."""

    best_pose: np.ndarray  # (3,) mean of the heaviest cluster (yaw from summed sin/cos)
    n_clusters: int
    mean: np.ndarray  # (3,) weighted mean, circular in yaw
    std: np.ndarray  # (3,) population std of x, y; circular std of yaw (rad)
    cov_xx: float
    cov_xy: float
    cov_yy: float
    cov_yaw: float  # -2 ln |sum w e^(i yaw)|, as pf_cluster_stats


def set_stats(poses: np.ndarray, weights: np.ndarray, bins) -> SetStats:
    """Clusters (bins connected in their 26-neighbourhood, numbered as
    ``scipy.ndimage.label`` numbers them) and whole-set statistics; weighted means are the
    weighted sums over the summed weights, yaw from the summed sines and cosines, each sum
    numpy's pairwise one (``kernels.pose_sums``)."""
    from fdd.localization.kernels import box_indices, clusters, pose_sums

    w = weights / weights.sum()
    member, cluster_w, n_clusters = clusters(*box_indices(bin_keys(poses, bins)), w)
    best = member == int(np.argmax(cluster_w))
    s = pose_sums(poses, w, np.cos(poses[:, 2]), np.sin(poses[:, 2]), best)
    mean = np.array([s[6] / s[5], s[7] / s[5], np.arctan2(s[8], s[9])])
    cov_xx, cov_xy, cov_yy = float(s[10]), float(s[11]), float(s[12])
    resultant = min(float(np.hypot(s[9], s[8])), 1.0)
    cov_yaw = -2.0 * np.log(max(resultant, 1e-300))
    return SetStats(
        best_pose=np.array([s[1] / s[0], s[2] / s[0], np.arctan2(s[3], s[4])]),
        n_clusters=int(n_clusters),
        mean=mean,
        std=np.sqrt([cov_xx, cov_yy, cov_yaw]),
        cov_xx=cov_xx,
        cov_xy=cov_xy,
        cov_yy=cov_yy,
        cov_yaw=float(cov_yaw),
    )
