"""The four classifiers on identical features, each with its Optuna search space.

XGBoost (hist, early stopping on mlogloss), AdaBoost on shallow trees, an SVM with a cubic
polynomial kernel on standardised features, and an MLP on standardised features. All take the
same sample weights (balanced, Normal x ``normal_weight``).
"""

from __future__ import annotations

import numpy as np
import optuna
from sklearn.ensemble import AdaBoostClassifier
from sklearn.neural_network import MLPClassifier
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC
from sklearn.tree import DecisionTreeClassifier

NORMAL = "Normal"


def sample_weights(y: np.ndarray, normal_weight: float) -> np.ndarray:
    """scikit-learn's balanced weights, with Normal's multiplied by ``normal_weight``."""
    classes, counts = np.unique(y, return_counts=True)
    w = {c: len(y) / (len(classes) * n) for c, n in zip(classes, counts, strict=True)}
    if NORMAL in w:
        w[NORMAL] *= normal_weight
    return np.array([w[c] for c in y])


def suggest(trial: optuna.Trial, space: dict) -> dict:
    """Parameters for a trial: ints where both bounds are ints, a 'log' third entry for log."""
    params = {}
    for name, spec in space.items():
        lo, hi, *rest = spec
        log = rest == ["log"]
        if isinstance(lo, int) and isinstance(hi, int) and not log:
            step = int(rest[0]) if rest else 1
            params[name] = trial.suggest_int(name, lo, hi, step=step)
        else:
            params[name] = trial.suggest_float(name, float(lo), float(hi), log=log)
    return params


class AllClasses:
    """Wraps a classifier so that it always scores ``n_classes`` classes (codes 0..n-1).

    A training part may lack a class (a fold of a small campaign); XGBoost refuses
    non-contiguous labels and scikit-learn models would drop the class's score column, so
    codes are re-encoded for the fit and scores are mapped back, 0 for the absent classes.
    """

    def __init__(self, model, name: str, n_classes: int):
        self.model, self.name, self.n_classes = model, name, n_classes

    def fit(self, X, y, w, eval_set=None):
        self.present_ = np.unique(y)
        code = {c: i for i, c in enumerate(self.present_)}
        local = np.array([code[c] for c in y])
        if eval_set is not None:
            keep = np.isin(eval_set[1], self.present_)
            eval_set = (eval_set[0][keep], np.array([code[c] for c in eval_set[1][keep]]))
            if len(eval_set[1]) == 0:
                eval_set = None
        fit(self.model, self.name, X, local, w, eval_set)
        return self

    def scores(self, X) -> np.ndarray:
        out = np.zeros((len(X), self.n_classes))
        if len(self.present_) == 1:
            out[:, self.present_[0]] = 1.0
            return out
        out[:, self.present_] = scores(self.model, X)
        return out

    def predict(self, X) -> np.ndarray:
        return self.scores(X).argmax(axis=1)


def build(name: str, params: dict, seed: int, early_stopping_rounds: int | None = None):
    """An unfitted classifier of kind ``name`` with ``params``."""
    if name == "xgboost":
        from xgboost import XGBClassifier

        return XGBClassifier(
            **params,
            tree_method="hist",
            eval_metric="mlogloss",
            early_stopping_rounds=early_stopping_rounds,
            random_state=seed,
            n_jobs=1,
        )
    if name == "adaboost":
        tree = DecisionTreeClassifier(max_depth=params["max_depth"], random_state=seed)
        return AdaBoostClassifier(
            tree,
            n_estimators=params["n_estimators"],
            learning_rate=params["learning_rate"],
            random_state=seed,
        )
    if name == "svm":
        svc = SVC(
            kernel="poly",
            degree=3,
            coef0=1.0,
            C=params["C"],
            gamma=params["gamma"],
            random_state=seed,
        )
        return make_pipeline(StandardScaler(), svc)
    if name == "mlp":
        mlp = MLPClassifier(
            hidden_layer_sizes=(params["hidden"],),
            alpha=params["alpha"],
            learning_rate_init=params["learning_rate_init"],
            max_iter=300,
            random_state=seed,
        )
        return make_pipeline(StandardScaler(), mlp)
    raise ValueError(f"model must be one of xgboost, adaboost, svm, mlp; got {name!r}")


def fit(model, name: str, X, y, w, eval_set=None):
    """Fit with sample weights; XGBoost stops early on ``eval_set`` (X, y) when given."""
    if name == "xgboost":
        if eval_set is not None:
            model.fit(X, y, sample_weight=w, eval_set=[eval_set], verbose=False)
        else:
            model.set_params(early_stopping_rounds=None)
            model.fit(X, y, sample_weight=w, verbose=False)
    elif name in ("svm", "mlp"):
        step = model.steps[-1][0]
        model.fit(X, y, **{f"{step}__sample_weight": w})
    else:
        model.fit(X, y, sample_weight=w)
    return model


def scores(model, X) -> np.ndarray:
    """Class scores (n, n_classes) summing to 1: probabilities, or a softmax of the SVM's
    decision function (an SVM gives no calibrated probabilities without an extra CV)."""
    if hasattr(model, "predict_proba") and not _is_svm(model):
        return model.predict_proba(X)
    d = model.decision_function(X)
    e = np.exp(d - d.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


def _is_svm(model) -> bool:
    return hasattr(model, "steps") and isinstance(model.steps[-1][1], SVC)
