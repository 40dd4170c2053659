"""What every feature family works on: a batch of windows of one run, and vectorised statistics.

A ``Batch`` holds every window of a run at once, as arrays (W, T) per signal and (W, T, B) for
the scans; derived signals (speeds, residuals, PCA of the scans) are computed once, on first
use. Features are plain functions ``Batch -> (W,)`` registered by name in ``registry.py``.

Poses are compared in one frame: the published odom -> base_link is expressed in the map frame
through the start pose AMCL was initialised with (the odom frame's origin), so TF - AMCL
residuals measure localisation disagreement and not the offset between two frames.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from fdd.errors import DataContractError
from fdd.features import order
from fdd.features.motion import MotionState, is_motion_column, motion_signals
from fdd.features.scan_map import Residuals, ScanMap, residuals
from fdd.se2 import wrap_angle

EPS = 1e-10
TINY_STD = 1e-10  # below this a signal is constant: slopes, correlations and moments are 0


def slope_i(y: np.ndarray) -> np.ndarray:
    """Least-squares slope per sample index of each row (W, T); 0 for flat or short rows."""
    n = y.shape[1]
    if n < 4:
        return np.zeros(len(y))
    x = np.arange(n) - (n - 1) / 2
    s = (y * x).sum(axis=1) / (x * x).sum()
    return np.where(y.std(axis=1) < TINY_STD, 0.0, s)


def slope_t(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Least-squares slope per second of each row against its times; 0 for flat rows."""
    tc = t - t.mean(axis=1, keepdims=True)
    den = (tc * tc).sum(axis=1)
    s = (y * tc).sum(axis=1) / np.maximum(den, EPS)
    return np.where(y.std(axis=1) < TINY_STD, 0.0, s)


def pearson(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise Pearson correlation; 0 where either row is constant."""
    ac = a - a.mean(axis=1, keepdims=True)
    bc = b - b.mean(axis=1, keepdims=True)
    sa, sb = np.sqrt((ac * ac).mean(axis=1)), np.sqrt((bc * bc).mean(axis=1))
    r = (ac * bc).mean(axis=1) / np.maximum(sa * sb, EPS)
    return np.where((sa < TINY_STD) | (sb < TINY_STD), 0.0, r)


def skew(y: np.ndarray) -> np.ndarray:
    """Row-wise (biased) skewness; 0 for constant rows."""
    c = y - y.mean(axis=1, keepdims=True)
    s = np.sqrt((c * c).mean(axis=1))
    return np.where(s < TINY_STD, 0.0, (c**3).mean(axis=1) / np.maximum(s, EPS) ** 3)


def kurtosis(y: np.ndarray) -> np.ndarray:
    """Row-wise excess kurtosis; 0 for constant rows."""
    c = y - y.mean(axis=1, keepdims=True)
    s2 = (c * c).mean(axis=1)
    k = (c**4).mean(axis=1) / np.maximum(s2, EPS) ** 2 - 3.0
    return np.where(np.sqrt(s2) < TINY_STD, 0.0, k)


def autocorr1(y: np.ndarray) -> np.ndarray:
    """Row-wise lag-1 autocorrelation; 0 for constant rows."""
    return pearson(y[:, 1:], y[:, :-1])


def ratio(num: np.ndarray, den: np.ndarray, floor: float) -> np.ndarray:
    """num / den with |den| floored, so a near-zero denominator cannot explode the value."""
    return num / np.maximum(np.abs(den), floor)


def gradient(y: np.ndarray, t: np.ndarray) -> np.ndarray:
    """d y / d t along each row (numpy's central differences, one-sided at the ends)."""
    return np.gradient(y, axis=1) / np.gradient(t, axis=1)


def lagged(y: np.ndarray) -> np.ndarray:
    """The predecessor's lagged command [y0, y0, y1, ..., y_{T-2}]: what was acting."""
    return np.concatenate([y[:, :1], y[:, :-1]], axis=1)


class Batch:
    """Every window of one run, with derived signals computed on first use.

    Statistics of single scans are computed once per run row and then gathered into the
    windows (which overlap by half), so most of the scan work is done once per sample.

    Parameters
    ----------
    signals : name -> (n,) arrays, the run's columns used by features.
    ranges : (n, B) float32, m; the run's logged scans, r_inf for no return.
    rows : (W, T) int; the rows of each window.
    start_pose : (x m, y m, yaw rad) of the odom frame in the map frame.
    range_max : m; returns at or beyond are not valid.
    scan_map : the map and the laser's mount, which the map family reads; None where the
        source has no map (then only that family is unavailable, and says so).
    """

    def __init__(
        self,
        signals,
        ranges: np.ndarray,
        rows: np.ndarray,
        start_pose,
        range_max,
        scan_map: ScanMap | None = None,
    ):
        self._signals = signals
        self.scan_map = scan_map
        self._ranges = ranges
        self.rows = rows
        self.start_pose = tuple(float(v) for v in start_pose)
        self.range_max = float(range_max)
        self.n, self.T = rows.shape
        self.B = ranges.shape[1]
        self._cache: dict[str, np.ndarray] = {}

    def __getitem__(self, name: str) -> np.ndarray:
        """A run column gathered into windows, (W, T); the motion columns (``motion``) are
        computed here when the signals lack them, as for a whole run from its first row."""
        if name not in self._cache:
            source = self._signals
            if name not in source and is_motion_column(name):
                source = self.motion
            self._cache[name] = np.asarray(source[name], dtype=np.float64)[self.rows]
        return self._cache[name]

    @cached_property
    def motion(self) -> dict[str, np.ndarray]:
        """The sensors' motion estimates over the signals from their first row, if the batch
        can have them (a scan map for LiDAR odometry); else none, and features needing them
        say so."""
        if self.scan_map is None:
            return {}
        return motion_signals(self._signals, self._ranges, self.scan_map.angles,
                              self.scan_map.laser, self.range_max, MotionState())[0]  # fmt: skip

    @property
    def t(self) -> np.ndarray:
        return self["t"]

    def per_run(self, key: str, fn) -> np.ndarray:
        """``fn(scans (n, B) float64)``, any per-row array (a table of statistics, one row a
        scan), computed once per run and not gathered into windows."""
        key = "run:" + key
        if key not in self._cache:
            self._cache[key] = fn(self.run_ranges)
        return self._cache[key]

    def per_scan(self, key: str, fn) -> np.ndarray:
        """``fn(scans (n, B) float64) -> (n,)``, computed once per run row, as (W, T); statistics
        of the batch's other per-row arrays (``invalid``, ``second_diff``) ignore the scans."""
        key = "scan:" + key
        if key not in self._cache:
            self._cache[key] = np.asarray(fn(self.run_ranges))[self.rows]
        return self._cache[key]

    # --- scans ------------------------------------------------------------------------------
    @cached_property
    def run_ranges(self) -> np.ndarray:
        """(n, B) float64 scans of the whole run."""
        return self._ranges.astype(np.float64)

    @cached_property
    def R(self) -> np.ndarray:
        """(W, T, B) float32 scans of every window."""
        return self._ranges[self.rows]

    @cached_property
    def R64(self) -> np.ndarray:
        return self.R.astype(np.float64)

    def _window_sums(self, per_row: np.ndarray) -> np.ndarray:
        """Sums (W, k) over each window's rows of a per-row array (n, k), compiled: a window's
        rows are contiguous, so each sum is one short pass in order (numpy's way, differences
        of cumulative sums, needs a transposed copy and loses digits to the subtraction)."""
        from fdd.features.kernels import window_sums  # numba: imported when first needed

        return window_sums(np.ascontiguousarray(per_row, np.float64), self.rows[:, 0], self.T)

    @cached_property
    def moments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Mean, std, skewness and excess kurtosis of all T x B ranges of each window, from
        per-row power sums (each scan is summed once, not once per overlapping window)."""
        r = self.run_ranges
        r2 = r * r
        sums = np.stack([r.sum(1), r2.sum(1), (r2 * r).sum(1), (r2 * r2).sum(1)], axis=1)
        m1, m2, m3, m4 = (self._window_sums(sums) / (self.T * self.B)).T
        var = np.maximum(m2 - m1 * m1, 0.0)
        std = np.sqrt(var)
        c3 = m3 - 3 * m1 * m2 + 2 * m1**3
        c4 = m4 - 4 * m1 * m3 + 6 * m1 * m1 * m2 - 3 * m1**4
        flat = std < 1e-6  # power sums lose precision below this spread
        skew = np.where(flat, 0.0, c3 / np.maximum(std, EPS) ** 3)
        kurt = np.where(flat, 0.0, c4 / np.maximum(var, EPS) ** 2 - 3.0)
        return m1, std, skew, kurt

    @cached_property
    def beam_stats(self) -> tuple[np.ndarray, np.ndarray]:
        """Per window and beam (W, B): mean and std of the range over the window's scans."""
        r = self.run_ranges
        s1, s2 = self._window_sums(r) / self.T, self._window_sums(r * r) / self.T
        return s1, np.sqrt(np.maximum(s2 - s1 * s1, 0.0))

    @cached_property
    def halves(self) -> order.Halves | None:
        """Each half-block of the run's ranges sorted once (``order.halves``), when every window
        is two half-blocks (starts at multiples of T / 2: the paper's stride) and every range
        is finite; else None, and numpy works on the windows."""
        return order.halves(self._ranges, self.rows)

    @cached_property
    def quantiles(self) -> dict[int, np.ndarray]:
        """Percentiles 5, 25, 50, 75, 95 of all T x B ranges of each window."""
        qs = (5, 25, 50, 75, 95)
        if self.halves is None:
            values = np.percentile(self.R.reshape(self.n, -1), qs, axis=1)
        else:
            values = order.percentiles(self.halves, qs)
        return {q: v.astype(np.float64) for q, v in zip(qs, values, strict=True)}

    @cached_property
    def invalid(self) -> np.ndarray:
        """(n, B) bool: beams at or beyond range_max (no return, or dropped)."""
        return self.run_ranges >= self.range_max

    @cached_property
    def second_diff(self) -> np.ndarray:
        """(n, B - 2) float32 |r[b+1] - 2 r[b] + r[b-1]| along each scan, 0 where one of the
        three beams is invalid (a noise estimate must not see the step to r_inf)."""
        r = self.run_ranges
        d2 = np.abs(r[:, 2:] - 2 * r[:, 1:-1] + r[:, :-2])
        valid = r < self.range_max  # NaN is not valid either
        ok = valid[:, 2:] & valid[:, 1:-1] & valid[:, :-2]
        return np.where(ok, d2, 0.0).astype(np.float32)

    @cached_property
    def scan_mean(self) -> np.ndarray:
        """(W, T) mean range of each scan."""
        return self.per_scan("mean", lambda r: r.mean(axis=1))

    @cached_property
    def sectors(self) -> list[slice]:
        """Four blocks of floor(B / 4) logged beams, the last taking the remainder."""
        q = self.B // 4
        return [slice(0, q), slice(q, 2 * q), slice(2 * q, 3 * q), slice(3 * q, self.B)]

    @cached_property
    def gram(self) -> np.ndarray:
        """(W, T, T) float64 Gram matrix of each window's scans, centred per beam."""
        x = self.R64 - self.R64.mean(axis=1, keepdims=True)
        return x @ x.transpose(0, 2, 1)

    @cached_property
    def pca(self) -> tuple[np.ndarray, np.ndarray]:
        """Per window: variances of the principal components of the scans over time (W, T),
        descending, and the PC1 score over time (W, T), via the T x T Gram matrix. In float64:
        a float32 Gram's rounding depends on the BLAS kernel the CPU gets (1e-7 relative
        between two machines' variances), a float64 one's stays below the 1e-9 the recorded
        reference allows (tests/features/test_reference.py).

        Every eigenvalue, but only PC1's vector: the values alone (``eigvalsh``) and two steps
        of inverse iteration shifted just past the largest cost 60 % of a full ``eigh``, and
        give its vector to 1e-10 (the score's sign is arbitrary, and no feature reads it)."""
        gram = self.gram
        vals = np.clip(np.linalg.eigvalsh(gram)[:, ::-1], 0.0, None)
        top = vals[:, 0]
        shifted = gram - (top * (1 + 1e-7) + 1e-300)[:, None, None] * np.eye(self.T)
        # Start from the Gram's column of the largest diagonal: it holds PC1 unless the
        # window has no variance at all (then the score is 0 whatever the vector).
        vec = gram[np.arange(self.n), :, np.argmax(np.diagonal(gram, axis1=1, axis2=2), axis=1)]
        for _ in range(2):
            vec = np.linalg.solve(shifted, vec[..., None])[..., 0]
            vec /= np.maximum(np.linalg.norm(vec, axis=1, keepdims=True), 1e-300)
        return vals / max(self.T - 1, 1), vec * np.sqrt(vals[:, :1])

    @cached_property
    def var_explained(self) -> np.ndarray:
        lam = self.pca[0]
        return lam / (lam.sum(axis=1, keepdims=True) + EPS)

    @cached_property
    def map_fit(self) -> Residuals:
        """Every run row's scan against the map at the navigator's pose (``scan_map``)."""
        if self.scan_map is None:
            raise DataContractError(
                "the map features need the run's map and laser mount; this source has none"
            )
        poses = np.stack([np.asarray(self._signals[k]) for k in ("map_x", "map_y", "map_yaw")], 1)
        return residuals(self.scan_map, poses, self._ranges, self.range_max)

    # --- poses ------------------------------------------------------------------------------
    @cached_property
    def tf_map(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The published TF in the map frame: start pose (+) odom -> base_link."""
        x0, y0, th0 = self.start_pose
        c, s = np.cos(th0), np.sin(th0)
        x, y = self["tf_x"], self["tf_y"]
        return x0 + c * x - s * y, y0 + s * x + c * y, self["tf_yaw"] + th0

    @cached_property
    def tf_vel(self) -> tuple[np.ndarray, np.ndarray]:
        return gradient(self["tf_x"], self.t), gradient(self["tf_y"], self.t)

    @cached_property
    def tf_speed(self) -> np.ndarray:
        vx, vy = self.tf_vel
        return np.hypot(vx, vy)

    @cached_property
    def tf_dyaw(self) -> np.ndarray:
        return gradient(np.unwrap(self["tf_yaw"], axis=1), self.t)

    @cached_property
    def amcl_speed(self) -> np.ndarray:
        return np.hypot(gradient(self["amcl_x"], self.t), gradient(self["amcl_y"], self.t))

    @cached_property
    def dx(self) -> np.ndarray:
        """TF - AMCL along x in the map frame (m)."""
        return self.tf_map[0] - self["amcl_x"]

    @cached_property
    def dy(self) -> np.ndarray:
        return self.tf_map[1] - self["amcl_y"]

    @cached_property
    def dist(self) -> np.ndarray:
        """||TF - AMCL|| in the map frame (m)."""
        return np.hypot(self.dx, self.dy)

    @cached_property
    def dyaw(self) -> np.ndarray:
        return wrap_angle(self.tf_map[2] - self["amcl_yaw"])

    @cached_property
    def uncertainty(self) -> np.ndarray:
        """Particle uncertainty u = std x + std y + std yaw (m + rad, as the predecessor)."""
        return self["particle_std_x"] + self["particle_std_y"] + self["particle_std_yaw"]

    # --- commands ---------------------------------------------------------------------------
    @cached_property
    def v_lag(self) -> np.ndarray:
        return lagged(self["cmd_v"])

    @cached_property
    def w_lag(self) -> np.ndarray:
        return lagged(self["cmd_w"])

    @cached_property
    def a_cmd(self) -> np.ndarray:
        return gradient(self.v_lag, self.t)

    @cached_property
    def dt(self) -> np.ndarray:
        """(W, T - 1) sample intervals (s)."""
        return np.diff(self.t, axis=1)
