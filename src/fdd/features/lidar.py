"""LiDAR beam statistics and geometry: spatial, distributional, normalised, centroid, sector,
PCA, entropy, roughness, invalid / far / close fractions and percentiles."""

from __future__ import annotations

import numpy as np

from fdd.features import order
from fdd.features.base import EPS, TINY_STD, Batch, kurtosis, skew, slope_i, slope_t
from fdd.features.registry import feature, register

F = "lidar"
CLOSE = 2.0  # m, the predecessor's "close" threshold
FAR = 10.0  # m, the predecessor's "far" threshold
N_BINS = 20
NEW_GAP_DEG = 5.0  # a run of beams newly without a return at least this wide is a lost block
# The scanner's health whatever the room: what the Unknown channel reads beside the
# cross-checks (``fdd.learn.novelty.cross_checks``).
HEALTH = ("lidar_dead_beams", "lidar_new_gaps")


@feature("lidar_normalized_entropy", F, predecessor=True)
def normalized_entropy(b: Batch) -> np.ndarray:
    """20 equal bins over [min, max] of all T*B ranges; p = counts / (T*B); q = (p + 1e-10)
    renormalised; -sum q ln q"""
    if b.halves is None:
        r = b.R.reshape(b.n, -1)
        lo, hi = r.min(axis=1, keepdims=True), r.max(axis=1, keepdims=True)
    else:
        lo, hi = b.halves.lowest[:, None], b.halves.highest[:, None]
    scale = (N_BINS / np.maximum(hi - lo, EPS)).astype(np.float32)

    def bin_of(values):
        return np.minimum(((values - lo) * scale).astype(np.int32), N_BINS - 1)

    if b.halves is None:
        rows = N_BINS * np.arange(b.n)[:, None]
        counts = np.bincount((bin_of(r) + rows).ravel(), minlength=b.n * N_BINS)
        counts = counts.reshape(b.n, N_BINS)
    else:
        counts = order.bin_counts(b.halves, bin_of, N_BINS)
    p = counts / (b.T * b.B)
    q = (p + 1e-10) / (p + 1e-10).sum(axis=1, keepdims=True)
    return -(q * np.log(q)).sum(axis=1)


@feature("lidar_roughness", F, "(1/T) sum_t sum_b (r[t,b] - r[t,b-1])^2", predecessor=True)
def roughness(b: Batch) -> np.ndarray:
    return _roughness(b).mean(axis=1)


def _roughness(b: Batch) -> np.ndarray:
    return b.per_scan("roughness", lambda _: _scan_table(b, "roughness"))


@feature("lidar_normalized_mean", F, predecessor=True)
def normalized_mean(b: Batch) -> np.ndarray:
    """mean over beams of the last scan's z-score against the window: (r[T-1,b] - mean_t r[t,b]) /
    (std_t r[t,b] + 1e-3). The predecessor's version (mean of z-scored ranges) is identically 0;
    this one measures how unusual the latest scan is"""
    mean, std = b.beam_stats
    return ((b.run_ranges[b.rows[:, -1]] - mean) / (std + 1e-3)).mean(axis=1)


@feature("lidar_pca_var_exp_pc2", F, predecessor=True)
def pca_var_exp_pc2(b: Batch) -> np.ndarray:
    """PCA of the scans over time (ranges centred per beam): lambda_2 / (sum lambda + 1e-10)"""
    return b.var_explained[:, 1]


@feature("lidar_pca_pc1_std", F, "std over time of the PC1 score", predecessor=True)
def pca_pc1_std(b: Batch) -> np.ndarray:
    return b.pca[1].std(axis=1)


@feature("lidar_pca_pc1_kurtosis", F, predecessor=True)
def pca_pc1_kurtosis(b: Batch) -> np.ndarray:
    """excess kurtosis of the PC1 score (0 if constant)"""
    return kurtosis(b.pca[1])


@feature("lidar_pca_var_ratio", F, "var_exp_pc1 / (var_exp_pc2 + 1e-10)", predecessor=True)
def pca_var_ratio(b: Batch) -> np.ndarray:
    ve = b.var_explained
    return ve[:, 0] / (ve[:, 1] + 1e-10)


def _centroid(profile: np.ndarray) -> np.ndarray:
    idx = np.arange(profile.shape[1])
    return (profile * idx).sum(axis=1) / (profile.sum(axis=1) + EPS)


@feature("lidar_centroid_x_half_diff", F, predecessor=True)
def centroid_half_diff(b: Batch) -> np.ndarray:
    """c(P) = sum_b b P_b / (sum_b P_b + 1e-10) of the mean scan P; c(second half) -
    c(first half)"""
    h = b.T // 2
    return _centroid(b.R64[:, h:].mean(axis=1)) - _centroid(b.R64[:, :h].mean(axis=1))


@feature("lidar_centroid_x_last", F, "c(last scan), beam-index centroid", predecessor=True)
def centroid_last(b: Batch) -> np.ndarray:
    return _scan_centroid(b)[:, -1]


def _scan_centroid(b: Batch) -> np.ndarray:
    return b.per_scan("centroid", _centroid)


@feature("lidar_p95", F, "95th percentile of all T*B ranges", predecessor=True)
def p95(b: Batch) -> np.ndarray:
    return b.quantiles[95]


@feature("lidar_mean_slope_expert", F, "Slope_i of the per-scan mean range", predecessor=True)
def mean_slope_expert(b: Batch) -> np.ndarray:
    return slope_i(b.scan_mean)


@feature("frac_close_mean", F, "fraction of all ranges < 2 m", predecessor=True)
def frac_close_mean(b: Batch) -> np.ndarray:
    return b.per_scan("lidar_close_frac", lambda _: _scan_table(b, "close")).mean(axis=1)


@feature("frac_far_slope", F, predecessor=True)
def frac_far_slope(b: Batch) -> np.ndarray:
    """Slope_t of the per-scan fraction of ranges >= 10 m"""
    return slope_t(b.per_scan("lidar_far_frac", lambda _: _scan_table(b, "far")), b.t)


@feature("front_back_diff", F, "|mean sector 0 - mean sector 2|", predecessor=True)
def front_back_diff(b: Batch) -> np.ndarray:
    return np.abs(_sector_mean(b, 0).mean(axis=1) - _sector_mean(b, 2).mean(axis=1))


def _sector_mean(b: Batch, k: int) -> np.ndarray:
    """(W, T) per-scan mean of sector k."""
    return b.per_scan(f"sector{k}", lambda r: r[:, b.sectors[k]].mean(axis=1))


@feature("left_right_diff", F, "|mean sector 1 - mean sector 3|")
def left_right_diff(b: Batch) -> np.ndarray:
    return np.abs(_sector_mean(b, 1).mean(axis=1) - _sector_mean(b, 3).mean(axis=1))


@feature("front_back_diff_slope", F, "Slope_t of per-scan |mean sector 0 - mean sector 2|")
def front_back_diff_slope(b: Batch) -> np.ndarray:
    return slope_t(np.abs(_sector_mean(b, 0) - _sector_mean(b, 2)), b.t)


_PREDECESSOR_SECTOR = {
    "sector_0_mean_slope",
    "sector_3_mean",
    "sector_2_close_frac",
    "sector_2_mean_slope",
    "sector_1_mean",
    "sector_0_close_frac",
    "sector_3_std_mean",
}


def _sector_features(k: int) -> None:
    def per_scan(b, stat, fn):
        return b.per_scan(f"sector{k}:{stat}", lambda r: fn(r[:, b.sectors[k]]))

    specs = {
        "mean": ("mean of the sector's ranges", lambda b: _sector_mean(b, k).mean(axis=1)),
        "std_mean": (
            "mean over scans of the across-beam std (ddof 1)",
            lambda b: per_scan(b, "std", lambda r: r.std(axis=1, ddof=1)).mean(axis=1),
        ),
        "close_frac": (
            "fraction of the sector's ranges < 2 m",
            lambda b: per_scan(b, "close", lambda r: (r < CLOSE).mean(axis=1)).mean(axis=1),
        ),
        "far_frac": (
            "fraction of the sector's ranges >= 10 m",
            lambda b: per_scan(b, "far", lambda r: (r >= FAR).mean(axis=1)).mean(axis=1),
        ),
        "mean_slope": (
            "Slope_t of the per-scan sector mean",
            lambda b: slope_t(_sector_mean(b, k), b.t),
        ),
    }
    for stat, (formula, fn) in specs.items():
        name = f"sector_{k}_{stat}"
        register(
            name,
            F,
            f"sector {k} (logged beams in block {k} of floor(B/4)): {formula}",
            fn,
            predecessor=name in _PREDECESSOR_SECTOR,
        )


for _k in range(4):
    _sector_features(_k)


def _scan_stat(name: str, formula: str, fn) -> None:
    """A statistic of single scans, ``fn(batch) -> (n,)`` over the run's rows, summarised over
    the window."""

    def per(b):
        return b.per_scan(name, lambda _: fn(b))

    register(f"{name}_mean", F, f"mean over scans of {formula}", lambda b: per(b).mean(axis=1))
    register(f"{name}_std", F, f"std over scans of {formula}", lambda b: per(b).std(axis=1))
    register(f"{name}_slope", F, f"Slope_t of {formula}", lambda b: slope_t(per(b), b.t))


def _noise_sigma(d2: np.ndarray) -> np.ndarray:
    """Per scan: 1.4826 median |second difference along beams| / sqrt(6) (``d2``, rows of
    ``Batch.second_diff``), a robust range-noise estimate."""
    return order.row_median(d2).astype(np.float64) * 1.4826 / np.sqrt(6.0)


def _invalid_run(invalid: np.ndarray) -> np.ndarray:
    """Per scan: the longest run of consecutive invalid beams (``invalid`` (n, B) bool), as a
    fraction of the beams."""
    from fdd.features.kernels import longest_run  # numba: imported when first needed

    return longest_run(invalid) / invalid.shape[1]


def invalid_frac(b: Batch) -> np.ndarray:
    """Per run row: the fraction of beams at or beyond range_max (no return or dropped)."""
    return b.invalid.mean(axis=1)


SCAN_TABLE = ("mean", "std", "min", "valid_max", "diff_abs", "roughness", "far", "close")


def _scan_table(b: Batch, stat: str) -> np.ndarray:
    """Per run row: the scan's ``stat`` of ``SCAN_TABLE``, all eight from one compiled pass
    over the run's scans (``kernels.scan_statistics``)."""
    from fdd.features.kernels import scan_statistics  # numba: imported when first needed

    table = b.per_run("scan_table", lambda r: scan_statistics(r, b.range_max, FAR, CLOSE))
    return table[:, SCAN_TABLE.index(stat)]


def _table_stat(stat: str):
    return lambda b: _scan_table(b, stat)


_scan_stat("lidar_scan_mean", "the scan's mean range", _table_stat("mean"))
_scan_stat("lidar_scan_std", "the scan's across-beam std", _table_stat("std"))
_scan_stat(
    "lidar_invalid_frac",
    "the fraction of beams >= range_max (no return or dropped)",
    invalid_frac,
)
_scan_stat("lidar_far_frac", "the fraction of ranges >= 10 m", _table_stat("far"))
_scan_stat("lidar_close_frac", "the fraction of ranges < 2 m", _table_stat("close"))
_scan_stat("lidar_min", "the scan's minimum range", _table_stat("min"))
_scan_stat("lidar_valid_max", "the scan's largest valid range", _table_stat("valid_max"))
_scan_stat("lidar_diff_abs", "mean |r[b] - r[b-1]| across beams", _table_stat("diff_abs"))
_scan_stat(
    "lidar_noise_sigma",
    "1.4826 median |second difference along beams| / sqrt 6 (a range-noise estimate)",
    lambda b: _noise_sigma(b.second_diff),
)
_scan_stat(
    "lidar_invalid_run",
    "the longest run of consecutive invalid beams / B (beam loss: the block size)",
    lambda b: _invalid_run(b.invalid),
)


@feature("lidar_mean", F, "mean of all T*B ranges")
def lidar_mean(b: Batch) -> np.ndarray:
    return b.moments[0]


for _q in (5, 25, 50, 75):
    register(
        f"lidar_p{_q}",
        F,
        f"{_q}th percentile of all T*B ranges",
        lambda b, q=_q: b.quantiles[q],
    )


@feature("lidar_iqr", F, "p75 - p25 of all T*B ranges")
def lidar_iqr(b: Batch) -> np.ndarray:
    return b.quantiles[75] - b.quantiles[25]


@feature("lidar_skew_proxy", F, "(mean - median) / (std + 1e-10) of all T*B ranges")
def skew_proxy(b: Batch) -> np.ndarray:
    mean, std, _, _ = b.moments
    return (mean - b.quantiles[50]) / (std + EPS)


@feature("lidar_skew", F, "skewness of all T*B ranges")
def lidar_skew(b: Batch) -> np.ndarray:
    return b.moments[2]


@feature("lidar_kurtosis", F, "excess kurtosis of all T*B ranges")
def lidar_kurtosis(b: Batch) -> np.ndarray:
    return b.moments[3]


@feature("lidar_roughness_max", F, "max over scans of sum_b (r[t,b] - r[t,b-1])^2")
def roughness_max(b: Batch) -> np.ndarray:
    return _roughness(b).max(axis=1)


@feature("lidar_temporal_diff_abs", F, "mean over beams and scans of |r[t,b] - r[t-1,b]|")
def temporal_diff(b: Batch) -> np.ndarray:
    def change(r):  # per row: mean |r_i - r_(i-1)| over beams (0 for the first row)
        return np.concatenate([[0.0], np.abs(np.diff(r, axis=0)).mean(axis=1)])

    return b.per_scan("temporal_change", change)[:, 1:].mean(axis=1)


@feature("lidar_beam_std_mean", F, "mean over beams of each beam's std over the window")
def beam_std_mean(b: Batch) -> np.ndarray:
    return b.beam_stats[1].mean(axis=1)


@feature("lidar_invalid_adjacent_frac", F)
def invalid_adjacent(b: Batch) -> np.ndarray:
    """share of invalid beams whose next beam is invalid too (clustered loss: beam loss near 1,
    independent dropout near p); 0 without invalid beams"""

    inv = b.invalid
    pairs = b.per_scan("inv_pairs", lambda _: (inv[:, 1:] & inv[:, :-1]).sum(axis=1)).sum(axis=1)
    alone = b.per_scan("inv_count", lambda _: inv[:, :-1].sum(axis=1)).sum(axis=1)
    return pairs / np.maximum(alone, 1)


@feature("lidar_invalid_run_max", F, "max over scans of the longest invalid run / B")
def invalid_run_max(b: Batch) -> np.ndarray:
    return b.per_scan("lidar_invalid_run", lambda _: _invalid_run(b.invalid)).max(axis=1)


@feature("lidar_invalid_frac_max", F, "max over scans of the fraction of invalid beams")
def invalid_frac_max(b: Batch) -> np.ndarray:
    per = b.per_scan("lidar_invalid_frac", lambda _: invalid_frac(b))
    return per.max(axis=1)


@feature("lidar_dead_beams", F)
def dead_beams(b: Batch) -> np.ndarray:
    """share of the beams without a return in every scan of the window (a healthy scanner's
    gaps are the world's, dark or distant surfaces, and move across the beams as the robot
    does; a sector blocked on the window stays)"""
    return b.invalid[b.rows].all(axis=1).mean(axis=1)


@feature("lidar_new_gaps", F)
def new_gaps(b: Batch) -> np.ndarray:
    """mean over the window's consecutive scan pairs of the share of beams that lose their
    return together, in runs of at least 5 deg of beams that all returned in the first scan (a
    block lost at once; the world's gaps open a beam or two at a time, at their edges)"""
    from fdd.features.kernels import beams_in_long_runs  # numba: imported when first needed

    def per_row(_):  # each run row against the one before it, once per run (row 0: none)
        inv = b.invalid
        opened = np.vstack([np.zeros((1, b.B), dtype=bool), inv[1:] & ~inv[:-1]])
        return beams_in_long_runs(opened, max(2, round(b.B * NEW_GAP_DEG / 360.0)))

    return b.per_scan("lidar_new_gaps", per_row)[:, 1:].mean(axis=1) / b.B


@feature("lidar_pca_var_exp_pc1", F, "lambda_1 / (sum lambda + 1e-10)")
def pca_pc1(b: Batch) -> np.ndarray:
    return b.var_explained[:, 0]


@feature("lidar_pca_var_exp_pc3", F, "lambda_3 / (sum lambda + 1e-10)")
def pca_pc3(b: Batch) -> np.ndarray:
    return b.var_explained[:, 2]


@feature("lidar_pca_var_exp_top3", F, "(lambda_1 + lambda_2 + lambda_3) / (sum lambda + 1e-10)")
def pca_top3(b: Batch) -> np.ndarray:
    return b.var_explained[:, :3].sum(axis=1)


@feature("lidar_pca_total_var", F, "sum lambda: total variance of the scans over the window")
def pca_total(b: Batch) -> np.ndarray:
    return b.pca[0].sum(axis=1)


@feature("lidar_pca_n90", F, "components needed to explain 90 % of the variance")
def pca_n90(b: Batch) -> np.ndarray:
    return (np.cumsum(b.var_explained, axis=1) < 0.9).sum(axis=1) + 1.0


@feature("lidar_pca_pc1_skew", F, "skewness of the PC1 score")
def pca_pc1_skew(b: Batch) -> np.ndarray:
    return np.abs(skew(b.pca[1]))  # the score's sign is arbitrary


@feature("lidar_pca_pc1_slope", F, "|Slope_i| of the PC1 score")
def pca_pc1_slope(b: Batch) -> np.ndarray:
    return np.abs(slope_i(b.pca[1]))


def _entropy(r: np.ndarray) -> np.ndarray:
    """Per scan: entropy of its 20-bin histogram over [min, max] (natural log)."""
    from fdd.features.kernels import histogram_entropy  # numba: imported when first needed

    return histogram_entropy(r, N_BINS, EPS)


@feature("lidar_entropy_mean", F, "mean over scans of the 20-bin entropy of the scan")
def entropy_mean(b: Batch) -> np.ndarray:
    return b.per_scan("entropy", _entropy).mean(axis=1)


@feature("lidar_centroid_x_mean", F, "c(mean scan): beam-index centroid of the window's profile")
def centroid_mean(b: Batch) -> np.ndarray:
    return _centroid(b.beam_stats[0])


@feature("lidar_centroid_x_std", F, "std over scans of each scan's beam-index centroid")
def centroid_std(b: Batch) -> np.ndarray:
    return _scan_centroid(b).std(axis=1)


@feature("lidar_profile_corr_first_last", F, "Pearson correlation of the first and last scans")
def profile_corr(b: Batch) -> np.ndarray:
    a, c = b.run_ranges[b.rows[:, 0]], b.run_ranges[b.rows[:, -1]]
    ac, cc = a - a.mean(axis=1, keepdims=True), c - c.mean(axis=1, keepdims=True)
    den = np.sqrt((ac * ac).sum(axis=1) * (cc * cc).sum(axis=1))
    return np.where(den < TINY_STD, 0.0, (ac * cc).sum(axis=1) / np.maximum(den, EPS))


def _sector_extra(k: int) -> None:
    def noise(b):  # second differences inside the sector: those of the whole scan's beams
        sector = b.sectors[k]
        inside = slice(sector.start, max(sector.start, sector.stop - 2))  # none under 3 beams
        per = b.per_scan(f"sector{k}:noise", lambda _: _noise_sigma(b.second_diff[:, inside]))
        return per.mean(axis=1)

    def invalid(b):
        return b.per_scan(
            f"sector{k}:invalid", lambda _: b.invalid[:, b.sectors[k]].mean(axis=1)
        ).mean(axis=1)

    register(
        f"sector_{k}_noise_sigma", F, f"sector {k}: mean over scans of the noise estimate", noise
    )
    register(f"sector_{k}_invalid_frac", F, f"sector {k}: fraction of invalid beams", invalid)


for _k in range(4):
    _sector_extra(_k)


@feature("lidar_noise_sigma_max", F, "max over scans of the range-noise estimate")
def noise_sigma_max(b: Batch) -> np.ndarray:
    return b.per_scan("lidar_noise_sigma", lambda _: _noise_sigma(b.second_diff)).max(axis=1)


@feature("lidar_scan_mean_range", F, "max - min over scans of the per-scan mean range")
def scan_mean_range(b: Batch) -> np.ndarray:
    return b.scan_mean.max(axis=1) - b.scan_mean.min(axis=1)


@feature("lidar_min_min", F, "the smallest range in the window")
def min_min(b: Batch) -> np.ndarray:
    return b.per_scan("lidar_min", lambda _: _scan_table(b, "min")).min(axis=1)
