"""Feature selection as scikit-learn estimators, so each fold refits it on its training runs.

``FeatureSelector`` chains three steps (DESIGN section 6, the paper's section V): drop
constant features, drop one of every pair with |Pearson r| > threshold, keep the top ``k``
by XGBoost gain importance. Nothing is learned in ``__init__``; ``fit`` sees only the data it
is given.
"""

from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.feature_selection import SelectorMixin
from sklearn.utils.class_weight import compute_sample_weight


class ConstantFilter(SelectorMixin, BaseEstimator):
    """Drops features whose variance is at most ``tol``."""

    def __init__(self, tol: float = 1e-12):
        self.tol = tol

    def fit(self, X, y=None):
        X = np.asarray(X, dtype=float)
        self.variances_ = X.var(axis=0)
        self.n_features_in_ = X.shape[1]
        return self

    def _get_support_mask(self):
        return self.variances_ > self.tol


class CorrelationFilter(SelectorMixin, BaseEstimator):
    """Drops one feature of every pair with |r| > ``threshold``.

    Pairs are visited by descending |r| (ties by column order); a pair touching a feature
    already dropped is skipped; of a pair, the alphabetically smaller name is dropped (the
    predecessor's rule; the lower column index when no names are given), so the outcome does
    not depend on the column order of equal-|r| ties.
    """

    def __init__(self, threshold: float = 0.95, feature_names=None):
        self.threshold = threshold
        self.feature_names = feature_names

    def fit(self, X, y=None):
        X = np.asarray(X, dtype=float)
        n = X.shape[1]
        self.n_features_in_ = n
        std = X.std(axis=0)
        Xc = (X - X.mean(axis=0)) / np.where(std > 0, std, 1.0)
        corr = np.abs(Xc.T @ Xc / len(X))
        corr[:, std == 0] = 0.0
        i, j = np.triu_indices(n, k=1)
        strong = corr[i, j] > self.threshold
        i, j, r = i[strong], j[strong], corr[i, j][strong]
        order = np.lexsort((j, i, -r))
        names = list(self.feature_names) if self.feature_names is not None else list(range(n))
        keep = np.ones(n, dtype=bool)
        for a, b in zip(i[order], j[order], strict=True):
            if keep[a] and keep[b]:
                keep[min(a, b, key=lambda k: names[k])] = False
        self.support_mask_ = keep
        return self

    def _get_support_mask(self):
        return self.support_mask_


class ImportanceSelector(SelectorMixin, BaseEstimator):
    """Keeps the ``k`` features of highest XGBoost gain, fitted with balanced class weights."""

    def __init__(
        self,
        k: int,
        *,
        n_estimators: int,
        max_depth: int,
        learning_rate: float,
        subsample: float,
        colsample_bytree: float,
        random_state: int = 0,
    ):
        self.k = k
        self.n_estimators = n_estimators
        self.max_depth = max_depth
        self.learning_rate = learning_rate
        self.subsample = subsample
        self.colsample_bytree = colsample_bytree
        self.random_state = random_state

    def fit(self, X, y):
        from sklearn.preprocessing import LabelEncoder
        from xgboost import XGBClassifier

        X = np.asarray(X, dtype=float)
        self.n_features_in_ = X.shape[1]
        codes = LabelEncoder().fit_transform(y)
        if len(np.unique(codes)) < 2:
            raise ValueError("feature importance needs at least two classes in the training data")
        model = XGBClassifier(
            n_estimators=self.n_estimators,
            max_depth=self.max_depth,
            learning_rate=self.learning_rate,
            subsample=self.subsample,
            colsample_bytree=self.colsample_bytree,
            tree_method="hist",
            importance_type="gain",
            random_state=self.random_state,
            n_jobs=1,
        )
        model.fit(X, codes, sample_weight=compute_sample_weight("balanced", codes))
        self.importances_ = np.asarray(model.feature_importances_, dtype=float)
        return self

    def _get_support_mask(self):
        order = np.argsort(-self.importances_, kind="stable")
        mask = np.zeros(self.n_features_in_, dtype=bool)
        mask[order[: min(self.k, self.n_features_in_)]] = True
        return mask


class FeatureSelector(SelectorMixin, BaseEstimator):
    """Constant filter, then correlation filter, then the top ``k`` by importance.

    ``ranker`` holds the ``ImportanceSelector``'s XGBoost parameters (configs/train.yaml,
    ``selection.ranker``).
    """

    def __init__(self, threshold: float, k: int, ranker: dict, random_state: int = 0):
        self.threshold = threshold
        self.k = k
        self.ranker = ranker
        self.random_state = random_state

    def fit(self, X, y):
        names = np.asarray(getattr(X, "columns", np.arange(np.shape(X)[1])), dtype=object)
        X = np.asarray(X, dtype=float)
        self.feature_names_in_ = names
        self.n_features_in_ = X.shape[1]
        keep = ConstantFilter().fit(X).get_support()
        corr = CorrelationFilter(self.threshold, names[keep]).fit(X[:, keep])
        keep[np.flatnonzero(keep)[~corr.get_support()]] = False
        imp = ImportanceSelector(self.k, **self.ranker, random_state=self.random_state)
        imp.fit(X[:, keep], y)
        keep[np.flatnonzero(keep)[~imp.get_support()]] = False
        self.importances_ = np.zeros(self.n_features_in_)
        self.importances_[np.flatnonzero(keep)] = imp.importances_[imp.get_support()]
        self.support_mask_ = keep
        return self

    def _get_support_mask(self):
        return self.support_mask_
