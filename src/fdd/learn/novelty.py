"""How unlike every training class a window is: the basis of "fault, type unknown".

A classifier always answers with one of its classes, so a fault it never saw is called a known
fault, or Normal. The score reads the columns it is fitted on (``alarms.novelty_features``): the
model's selected features and the candidate features that cross-check a sensor
(``cross_checks``; together the default), the selected ones alone, or every candidate feature.
Not the selected ones alone, since a fault nobody trained on may show only in features that
separate no known class (left out of training, Gaussian noise shows only in the noise estimates,
a gyro bias only in the gyro against the wheels, which a classifier of the other classes has no
reason to select); not every feature, since those that describe the room (ranges, free space,
clutter) are novel in each new room. Per class and feature it compares the window's robust
distance from the class median with the same distances of the class's windows in runs held out
of the fit (grouped folds by run: another room, another unit), so a feature that varies from run
to run counts for little and a steady one for much. Beyond the held-out distances' upper tail
(their 95th percentile) the excess is measured in the tail's mean excess (peaks over threshold
with an exponential tail: Pickands 1975, Davison and Smith 1990), which keeps growing where an
empirical p-value would stop at the last held-out window. A window's score for a class is its
largest excess over the features, and its novelty the smallest over the classes: unlike every
class in at least one feature.

The decision layer (``fdd.learn.alarms``) turns scores into conformal p-values against held-out
training windows and accumulates them in a CUSUM, so a run of windows unlike everything it was
trained on raises an alarm of class Unknown (``fdd.faults.base.UNKNOWN``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd.features.lidar import HEALTH

MIN_WINDOWS = 5  # a class with fewer training windows gets no shape of its own
FOLDS = 5  # held-out folds (by run) for the distances of unseen runs
TAIL = 0.05  # the share of held-out distances beyond the tail threshold
MIN_EXCESS = 0.1  # the tail's mean excess at least this (robust sigmas): a steady feature
CHUNK = 1024  # windows scored at once ((chunk, classes, features) floats)
CROSS_CHECK_FAMILIES = ("map", "redundancy")  # the scan against the map, sensor against sensor


def cross_checks(features: list[str], families: dict[str, str]) -> list[str]:
    """The features (of ``families``: name -> family) that cross-check a sensor: the map and
    redundancy families, the residuals of one motion estimate against another
    (``*_residual_*``: the pose against the command or the gyro), and the LiDAR's health
    whatever the room, its noise estimates, dead beams and blocks lost at once
    (``fdd.features.lidar.HEALTH``)."""
    return [
        f
        for f in features
        if families[f] in CROSS_CHECK_FAMILIES
        or "noise_sigma" in f
        or "_residual_" in f
        or f in HEALTH
    ]


def cross_checked(features: list[str]) -> np.ndarray:
    """(d,) whether each of ``features`` (names of the pool) cross-checks a sensor
    (``cross_checks``)."""
    from fdd.features.pool import pool

    known = pool()
    checks = set(cross_checks(features, {f: known[f].family for f in features}))
    return np.array([f in checks for f in features], dtype=bool)


@dataclass(frozen=True)
class Novelty:
    features: tuple[str, ...]  # the columns it reads, in order
    fill: np.ndarray  # (d,) training median of each feature, for NaN inputs
    centers: np.ndarray  # (k, d) per class, the median
    scales: np.ndarray  # (k, d) per class, the robust sigma
    thresholds: np.ndarray  # (k, d) the held-out distances' tail threshold
    excess: np.ndarray  # (k, d) their mean excess over it
    classes: tuple[int, ...] = ()  # the class index of each row (an older fdd stored none)
    held: tuple[int, ...] = ()  # each class's held-out distances: how small a p-value can be

    @classmethod
    def fit(
        cls, X: np.ndarray, y: np.ndarray, groups: np.ndarray, features: list[str], seed: int = 0
    ) -> Novelty:
        """From training windows ``X`` (n, d) of ``features``, their class indices ``y`` and
        runs ``groups``."""
        X = np.asarray(X, dtype=float)
        finite = np.isfinite(X)
        with np.errstate(all="ignore"):
            fill = np.nan_to_num(np.nanmedian(np.where(finite, X, np.nan), axis=0))
        Z = np.where(finite, X, fill)
        groups = np.asarray(groups, dtype=object)
        rng = np.random.default_rng(seed)
        centers, scales, thresholds, excess, kept, counts = [], [], [], [], [], []
        for c in np.unique(y):
            mine = y == c
            if mine.sum() < MIN_WINDOWS:
                continue
            center, scale = _robust(Z[mine])
            runs = np.array(sorted(set(groups[mine])), dtype=object)
            rng.shuffle(runs)
            held = [np.abs(Z[mine] - center) / scale]  # one run only: its own distances
            if len(runs) > 1:
                held = []
                for part in np.array_split(runs, min(FOLDS, len(runs))):
                    out = mine & np.isin(groups, part)
                    fit_c, fit_s = _robust(Z[mine & ~out])
                    held.append(np.abs(Z[out] - fit_c) / fit_s)
            d = np.vstack(held)
            u = np.quantile(d, 1.0 - TAIL, axis=0)
            beyond = d > u
            mean_over = np.where(beyond, d - u, 0.0).sum(axis=0) / np.maximum(beyond.sum(axis=0), 1)
            centers.append(center)
            scales.append(scale)
            thresholds.append(u)
            excess.append(np.maximum(mean_over, MIN_EXCESS))
            kept.append(int(c))
            counts.append(len(d))
        arrays = (np.array(a) for a in (centers, scales, thresholds, excess))
        return cls(tuple(features), fill, *arrays, tuple(kept), tuple(counts))

    def score(self, X: np.ndarray) -> np.ndarray:
        """(n,) the smallest over classes of the largest tail excess over features; 0 for a
        window inside every feature's held-out tail threshold of some class."""
        Z = self._filled(X)
        out = np.empty(len(Z))
        for start in range(0, len(Z), CHUNK):
            out[start : start + CHUNK] = (
                self._excess(Z[start : start + CHUNK]).max(axis=2).min(axis=1)
            )
        return out

    def assess(self, X: np.ndarray, scores: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """``score`` and (n, d) each feature's evidence (nats): -log p, p the exponential
        tail's probability of a distance this far beyond the threshold from the class the
        model's ``scores`` (n, classes) favour among those with a shape, and at least one
        over the class's held-out distances and one (a p-value cannot be smaller than the
        held-out windows resolve); 0 inside the threshold. None for a model an older fdd
        fitted, which did not keep its rows' classes."""
        Z = self._filled(X)
        if not self.classes:
            return self.score(Z), None
        rows = np.asarray(scores, dtype=float)[:, list(self.classes)].argmax(axis=1)
        cap = np.log(np.asarray(self.held, dtype=float) + 1.0)
        novelty, evidence = np.empty(len(Z)), np.empty(Z.shape)
        for start in range(0, len(Z), CHUNK):
            e = self._excess(Z[start : start + CHUNK])
            novelty[start : start + CHUNK] = e.max(axis=2).min(axis=1)
            c = rows[start : start + CHUNK]
            mine = e[np.arange(len(c)), c]
            nats = np.minimum(np.log(1.0 / TAIL) + mine, cap[c][:, None])
            evidence[start : start + CHUNK] = np.where(mine > 0.0, nats, 0.0)
        return novelty, evidence

    def _filled(self, X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.where(np.isfinite(X), X, self.fill)

    def _excess(self, z: np.ndarray) -> np.ndarray:
        """(n, k, d) the tail excess of windows ``z`` (n, d) over each class and feature."""
        d = np.abs(z[:, None, :] - self.centers[None]) / self.scales[None]
        return np.maximum(d - self.thresholds[None], 0.0) / self.excess[None]


def _robust(Z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The median and robust sigma (IQR / 1.349; the standard deviation where the IQR is 0,
    and 1 where that is 0 too) of each column."""
    center = np.median(Z, axis=0)
    q75, q25 = np.percentile(Z, [75, 25], axis=0)
    scale = (q75 - q25) / 1.349  # the IQR of a normal distribution is 1.349 sigma
    spread = Z.std(axis=0)
    return center, np.where(scale > 0, scale, np.where(spread > 0, spread, 1.0))
