"""How unlike every training class a window is: the basis of "fault, type unknown".

A classifier always answers with one of its classes, so a fault it never saw is called a
known fault, or Normal. The score here is the Mahalanobis distance (per feature, divided by
the number of features) from a window to the nearest training class, in the model's own
selected features, robustly standardised, each class with a Ledoit-Wolf shrunk covariance
(50 features and a few hundred windows a class: the sample covariance would be singular or
nearly so). The decision layer (``fdd.learn.alarms``) turns scores into conformal p-values
against held-out training windows and accumulates them in a CUSUM, so a run of windows unlike
everything it was trained on raises an alarm of class Unknown (``fdd.faults.base.UNKNOWN``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_WINDOWS = 5  # a class with fewer training windows gets no shape of its own


@dataclass(frozen=True)
class Novelty:
    fill: np.ndarray  # (d,) training median of each feature, for NaN inputs
    center: np.ndarray  # (d,)
    scale: np.ndarray  # (d,)
    means: np.ndarray  # (k, d) per class, standardised
    precisions: np.ndarray  # (k, d, d)

    @classmethod
    def fit(cls, X: np.ndarray, y: np.ndarray) -> Novelty:
        """From training windows ``X`` (n, d) and their class indices ``y``."""
        from sklearn.covariance import LedoitWolf

        X = np.asarray(X, dtype=float)
        with np.errstate(all="ignore"):
            fill = np.nan_to_num(np.nanmedian(np.where(np.isfinite(X), X, np.nan), axis=0))
        Z = np.where(np.isfinite(X), X, fill)
        center = np.median(Z, axis=0)
        q75, q25 = np.percentile(Z, [75, 25], axis=0)
        scale = (q75 - q25) / 1.349  # the IQR of a normal distribution is 1.349 sigma
        spread = Z.std(axis=0)
        scale = np.where(scale > 0, scale, np.where(spread > 0, spread, 1.0))
        Z = (Z - center) / scale
        means, precisions = [], []
        for c in np.unique(y):
            Zc = Z[y == c]
            if len(Zc) < MIN_WINDOWS:
                continue
            lw = LedoitWolf().fit(Zc)
            means.append(lw.location_)
            precisions.append(lw.precision_)
        return cls(fill, center, scale, np.array(means), np.array(precisions))

    def score(self, X: np.ndarray) -> np.ndarray:
        """(n,) squared distance to the nearest class per feature; larger is more novel."""
        X = np.asarray(X, dtype=float)
        Z = (np.where(np.isfinite(X), X, self.fill) - self.center) / self.scale
        diff = Z[:, None, :] - self.means[None, :, :]  # (n, k, d)
        d2 = np.einsum("nkd,kde,nke->nk", diff, self.precisions, diff)
        return d2.min(axis=1) / X.shape[1]
