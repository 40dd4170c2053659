"""MiniRocket (Dempster, Schmidt & Webb, KDD 2021), multivariate, in numpy: the general
time-series baseline the hand-made features are measured against.

Why our own: aeon 1.6 caps numba below 0.64, and those numba releases need a numpy older than
the one fdd's byte-identity digests are recorded under (tests/test_profiles.py), so installing
aeon would move numpy (2.4.6 -> 2.3.5) for the whole tool. The transform is small; it
follows the paper as below, with two simplifications of the reference code's bookkeeping
(the features per kernel are shared among the dilations by an integer multiple of their
counts, and an unpadded pair's biases come from its valid positions only):

- 84 kernels of length 9, weights -1 except three of 2 (every choice of the three places);
- dilations 2^e for e evenly spaced in [0, log2((L - 1) / 8)], floored, with the features per
  kernel shared among them; every other (kernel, dilation) pair pads the series by 4 d zeros on
  each side so its output covers the whole window, the others keep only the valid positions;
- each (kernel, dilation) pair sums its convolution over a random subset of
  floor(2^U(0, log2(min(C, 9) + 1))) channels;
- biases are quantiles (a low-discrepancy sequence, frac(k phi)) of the pair's output on one
  random training window; a feature is the proportion of positive values (PPV) of output -
  bias over the output's positions.

A convolution with weights in {-1, 2} is -sum of the nine taps + 3 (three taps), so every
kernel of a dilation reuses the same nine shifted copies of the series.
"""

from __future__ import annotations

import itertools

import numpy as np

KERNEL_LENGTH = 9
KERNELS = np.array(list(itertools.combinations(range(KERNEL_LENGTH), 3)))  # (84, 3) places of 2
PHI = (np.sqrt(5.0) + 1.0) / 2.0
CHUNK = 256  # windows transformed at once: bounds the (9, chunk, C, L) tap stack


def dilations(length: int, per_kernel: int, max_dilations: int = 32) -> tuple[np.ndarray, ...]:
    """Unique dilations and how many features (biases) each kernel gets at each."""
    top = np.log2((length - 1) / (KERNEL_LENGTH - 1))
    raw = np.floor(2.0 ** np.linspace(0.0, top, min(max_dilations, per_kernel))).astype(int)
    values, counts = np.unique(raw, return_counts=True)
    share = counts * (per_kernel // counts.sum())
    left = per_kernel - share.sum()  # handed out one per dilation, from the smallest, in turn
    share += left // len(share)
    share[: left % len(share)] += 1
    return values, share


class MiniRocket:
    """``fit(X)`` on windows (n, C, L) draws channels and biases; ``transform(X)`` gives the
    (n, F) PPV features, F close to ``n_features`` (a multiple of 84)."""

    def __init__(self, n_features: int = 9996, seed: int = 0):
        self.n_features, self.seed = n_features, seed

    def fit(self, X: np.ndarray) -> MiniRocket:
        X = np.asarray(X, dtype=np.float32)
        n, c, length = X.shape
        if length < KERNEL_LENGTH:
            raise ValueError(f"MiniRocket needs windows of at least {KERNEL_LENGTH} samples")
        rng = np.random.default_rng(self.seed)
        self.dilations_, self.biases_per_ = dilations(length, self.n_features // len(KERNELS))
        pairs = [(i, k) for i in range(len(self.dilations_)) for k in range(len(KERNELS))]
        top = np.log2(min(c, KERNEL_LENGTH) + 1)
        self.channels_ = []
        for _ in pairs:
            m = int(2.0 ** rng.uniform(0.0, top))
            self.channels_.append(np.sort(rng.choice(c, size=max(1, min(m, c)), replace=False)))
        quantiles = (np.arange(1, len(pairs) * self.biases_per_.max() + 1) * PHI) % 1.0
        self.biases_ = []
        q = 0
        examples = rng.integers(0, n, size=len(pairs))
        for p, (i, k) in enumerate(pairs):
            out = self._pair_output(X[examples[p] : examples[p] + 1], i, k, p)[0]
            count = self.biases_per_[i]
            self.biases_.append(np.quantile(out, quantiles[q : q + count]).astype(np.float32))
            q += count
        self.n_features_out_ = int(sum(len(b) for b in self.biases_))
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=np.float32)
        out = np.empty((len(X), self.n_features_out_), dtype=np.float32)
        for start in range(0, len(X), CHUNK):
            out[start : start + CHUNK] = self._features(X[start : start + CHUNK])
        return out

    def _features(self, X: np.ndarray) -> np.ndarray:
        cols, p = [], 0
        for i in range(len(self.dilations_)):
            taps = {pad: self._taps(X, i, pad) for pad in (False, True)}
            for k in range(len(KERNELS)):
                conv = self._combine(taps[self._padded(i, k)], k, self.channels_[p])
                cols.append((conv[:, :, None] > self.biases_[p]).mean(axis=1))
                p += 1
        return np.concatenate(cols, axis=1)

    def _pair_output(self, X: np.ndarray, i: int, k: int, p: int) -> np.ndarray:
        taps = self._taps(X, i, self._padded(i, k))
        return self._combine(taps, k, self.channels_[p])

    @staticmethod
    def _padded(i: int, k: int) -> bool:
        return (i + k) % 2 == 0

    def _taps(self, X: np.ndarray, i: int, pad: bool) -> np.ndarray:
        """(9, n, C, L_out): the series shifted to each tap of dilation ``i``."""
        d = int(self.dilations_[i])
        if pad:
            X = np.pad(X, ((0, 0), (0, 0), (4 * d, 4 * d)))
        n_out = X.shape[2] - (KERNEL_LENGTH - 1) * d
        return np.stack([X[:, :, j * d : j * d + n_out] for j in range(KERNEL_LENGTH)])

    @staticmethod
    def _combine(taps: np.ndarray, k: int, channels: np.ndarray) -> np.ndarray:
        """(n, L_out): kernel ``k``'s output summed over ``channels``."""
        sub = taps[:, :, channels, :].sum(axis=2)  # (9, n, L_out)
        a, b, c = KERNELS[k]
        return -sub.sum(axis=0) + 3.0 * (sub[a] + sub[b] + sub[c])
