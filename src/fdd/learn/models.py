"""The classifiers, declared once in ``MODELS``: name, display name, builder, search space,
and whether SHAP explains it. Config validation, the experiment's files and the report's
tables all read this registry, so a new model is one entry here plus its space in
``configs/train.yaml``.

XGBoost (hist, early stopping on mlogloss), AdaBoost on shallow trees, an SVM with a cubic
polynomial kernel on standardised features, and an MLP on standardised features (early
stopping on the log loss of held-out runs, as XGBoost's). All take the
same sample weights (balanced, Normal x ``normal_weight``). Heavy libraries are imported when
a model is built, so reading the registry stays instant.
"""

from __future__ import annotations

import fnmatch
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from fdd.errors import ConfigError
from fdd.faults.base import NORMAL
from fdd.features.pool import pool
from fdd.features.registry import FAMILIES

if TYPE_CHECKING:
    from fdd.config.train import TrainConfig


def sample_weights(y: np.ndarray, normal_weight: float) -> np.ndarray:
    """scikit-learn's balanced weights, with Normal's multiplied by ``normal_weight``."""
    classes, counts = np.unique(y, return_counts=True)
    w = {c: len(y) / (len(classes) * n) for c, n in zip(classes, counts, strict=True)}
    if NORMAL in w:
        w[NORMAL] *= normal_weight
    return np.array([w[c] for c in y])


def suggest(trial, space: dict) -> dict:
    """Parameters for an Optuna trial: ints where both bounds are ints, a 'log' third entry
    for a log scale."""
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


def _xgboost(p: dict, seed: int, early_stopping_rounds: int | None):
    from xgboost import XGBClassifier

    return XGBClassifier(
        **p,
        tree_method="hist",
        eval_metric="mlogloss",
        early_stopping_rounds=early_stopping_rounds,
        random_state=seed,
        n_jobs=1,
    )


def _adaboost(p: dict, seed: int, _):
    from sklearn.ensemble import AdaBoostClassifier
    from sklearn.tree import DecisionTreeClassifier

    tree = DecisionTreeClassifier(max_depth=p["max_depth"], random_state=seed)
    return AdaBoostClassifier(
        tree, n_estimators=p["n_estimators"], learning_rate=p["learning_rate"], random_state=seed
    )


def _svm(p: dict, seed: int, _):
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler
    from sklearn.svm import SVC

    svc = SVC(kernel="poly", degree=3, coef0=1.0, C=p["C"], gamma=p["gamma"], random_state=seed)
    return make_pipeline(StandardScaler(), svc)


def _mlp(p: dict, seed: int, _):
    from sklearn.neural_network import MLPClassifier
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import StandardScaler

    mlp = MLPClassifier(
        hidden_layer_sizes=(p["hidden"],),
        alpha=p["alpha"],
        learning_rate_init=p["learning_rate_init"],
        max_iter=p["max_iter"],
        n_iter_no_change=p["n_iter_no_change"],
        random_state=seed,
    )
    return make_pipeline(StandardScaler(), mlp)


OnStep = Callable[[int, float], None]  # (steps done, held-out log loss) as a fit goes on


def _fit_booster(model, X, y, w, eval_set, on_step: OnStep | None = None):
    """Early stopping on the log loss of ``eval_set``: with two classes XGBoost fits one
    logistic output, whose loss is ``logloss`` (``mlogloss`` would refuse the labels).
    ``on_step`` hears that loss after every boosting round (and may raise to end the fit)."""
    model.set_params(eval_metric="logloss" if len(np.unique(y)) == 2 else "mlogloss")
    if eval_set is not None:
        model.set_params(callbacks=[_round_callback(on_step)] if on_step else None)
        return model.fit(X, y, sample_weight=w, eval_set=[eval_set], verbose=False)
    model.set_params(early_stopping_rounds=None)
    return model.fit(X, y, sample_weight=w, verbose=False)


def _round_callback(on_step: OnStep):
    """An XGBoost training callback (it must subclass xgboost's, imported only here) that
    passes each round's held-out loss to ``on_step``."""
    from xgboost.callback import TrainingCallback

    class Rounds(TrainingCallback):
        def after_iteration(self, model, epoch: int, evals_log) -> bool:
            (losses,) = next(iter(evals_log.values())).values()  # one eval set, one metric
            on_step(epoch + 1, float(losses[-1]))
            return False  # early stopping is XGBoost's own callback

    return Rounds()


def _fit_direct(model, X, y, w, eval_set, on_step=None):
    return model.fit(X, y, sample_weight=w)


def _fit_pipeline(model, X, y, w, eval_set, on_step=None):
    """Sample weights go to the pipeline's last step (the scaler takes none)."""
    return model.fit(X, y, **{f"{model.steps[-1][0]}__sample_weight": w})


def _fit_mlp(model, X, y, w, eval_set, on_step: OnStep | None = None):
    """Adam epochs until the log loss of ``eval_set`` (held-out runs the fit does not see)
    has not improved by ``tol`` for ``n_iter_no_change`` epochs (scikit-learn's own stop
    waits one more), at most ``max_iter``; the best epoch's weights are kept (``best_epoch_``),
    as XGBoost keeps its best iteration. The epochs' shuffles come from one continued random
    stream (not the orders of one ``fit``, which reshuffles its last permutation). A diverged
    epoch (non-finite probabilities) counts as no improvement. ``on_step`` hears each epoch's
    held-out loss. Without a held-out share: scikit-learn's ``fit``, which stops on the
    training loss."""
    if eval_set is None:
        return _fit_pipeline(model, X, y, w, eval_set)
    from sklearn.metrics import log_loss

    scaler, mlp = model.steps[0][1], model.steps[-1][1]
    Xs, Xe = scaler.fit_transform(X), scaler.transform(eval_set[0])
    seed, classes = mlp.random_state, np.unique(y)
    mlp.set_params(random_state=np.random.RandomState(seed))
    best, kept, stale, epochs = np.inf, None, 0, 0
    while epochs < max(mlp.max_iter, 1):
        mlp.partial_fit(Xs, y, sample_weight=w, classes=classes)
        epochs += 1
        p = mlp.predict_proba(Xe)
        loss = log_loss(eval_set[1], p, labels=classes) if np.isfinite(p).all() else np.inf
        if on_step is not None:
            on_step(epochs, loss)
        stale = 0 if loss < best - mlp.tol else stale + 1
        if loss < best:
            best, mlp.best_epoch_ = loss, epochs
            kept = ([c.copy() for c in mlp.coefs_], [b.copy() for b in mlp.intercepts_])
        if stale >= mlp.n_iter_no_change:
            break
    if kept is not None:  # else no epoch gave a finite loss: the last weights stand
        mlp.coefs_, mlp.intercepts_ = kept
    mlp.n_iter_ = epochs  # epochs run, each partial_fit one
    mlp.set_params(random_state=seed)
    return model


def _probabilities(model, X) -> np.ndarray:
    return model.predict_proba(X)


def _softmax_decision(model, X) -> np.ndarray:
    """A softmax of the decision function: an SVM gives no calibrated probabilities without
    an extra cross-validation. With two classes the decision is one signed distance (the
    second class's side), whose softmax with 0 is its logistic."""
    d = model.decision_function(X)
    if d.ndim == 1:
        d = np.column_stack([np.zeros_like(d), d])
    e = np.exp(d - d.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


@dataclass(frozen=True)
class ModelKind:
    """One classifier.

    ``build(params, seed, early_stopping_rounds)`` gives an unfitted estimator from the tuned
    ``params`` merged with the config's fixed ones; ``fit(model, X, y, w, eval_set, on_step)``
    fits it with sample weights (``eval_set`` drives early stopping where ``early_stopping``,
    and its log loss goes to ``on_step`` after each boosting round or epoch, for pruning);
    ``scores(model, X)`` gives class scores (n, classes) summing to 1.
    """

    name: str
    display: str  # as the paper names it
    build: Callable[[dict, int, int | None], Any]
    space: str  # its key under ``spaces`` (and ``fixed``) in configs/train.yaml
    explainable: bool  # SHAP's TreeExplainer explains it
    fit: Callable[..., Any] = _fit_direct
    scores: Callable[[Any, np.ndarray], np.ndarray] = _probabilities
    early_stopping: bool = False
    fixed: tuple[str, ...] = ()  # untuned parameters it needs from ``fixed`` in train.yaml
    save_native: Callable[[Any, Path], None] | None = None  # the library's own file format


def _save_booster(model, path: Path) -> None:
    model.get_booster().save_model(str(path))


MODELS: dict[str, ModelKind] = {
    m.name: m
    for m in (
        ModelKind("xgboost", "XGBoost", _xgboost, "xgboost", True, _fit_booster,
                  early_stopping=True, save_native=_save_booster),
        ModelKind("adaboost", "Ensemble (AdaBoost)", _adaboost, "adaboost", False),
        ModelKind("svm", "SVM (cubic)", _svm, "svm", False, _fit_pipeline, _softmax_decision),
        ModelKind("mlp", "ANN (MLP)", _mlp, "mlp", False, _fit_mlp, early_stopping=True,
                  fixed=("max_iter", "n_iter_no_change")),
    )
}  # fmt: skip


def check_models(cfg: TrainConfig, source: str) -> TrainConfig:
    """``cfg`` when every model it names is registered and has its search space and every
    feature family it names exists; else a ConfigError naming ``source``, the field and what
    is allowed."""
    unknown = [m for m in cfg.models if m not in MODELS]
    if unknown:
        raise ConfigError(f"{source}: models: must be among {', '.join(MODELS)}; got {unknown}")
    unknown = [f for f in cfg.families if f not in FAMILIES]
    if unknown:
        raise ConfigError(f"{source}: families: must be among {', '.join(FAMILIES)}; got {unknown}")
    names = list(pool())
    unmatched = [p for p in cfg.exclude if not fnmatch.filter(names, p)]
    if unmatched:
        raise ConfigError(
            f"{source}: exclude: each pattern must match a feature of the pool (docs/features.md, "
            f"e.g. tf_speed_max or 'tf_speed_*'); got {unmatched}"
        )
    keys = {k.space for k in MODELS.values()}
    for field in ("spaces", "fixed"):
        extra = [k for k in getattr(cfg, field) if k not in keys]
        if extra:
            raise ConfigError(
                f"{source}: {field}: keys must be among {', '.join(sorted(keys))}; got {extra}"
            )
    missing = [m for m in cfg.models if MODELS[m].space not in cfg.spaces]
    if missing:
        raise ConfigError(f"{source}: spaces: must define every model in models; missing {missing}")
    reporting = sorted(k.space for k in MODELS.values() if k.early_stopping)
    silent = [k for k in cfg.pruning.models if k not in reporting]
    if silent:
        raise ConfigError(
            f"{source}: pruning.models: keys must be among {', '.join(reporting)} (the models "
            f"that report a held-out loss as they fit); got {silent}"
        )
    for m in cfg.models:
        absent = [k for k in MODELS[m].fixed if k not in cfg.fixed.get(MODELS[m].space, {})]
        if absent:
            raise ConfigError(f"{source}: fixed.{MODELS[m].space}: {m} needs {absent}")
    return cfg


def load_train_config(path: Path | None = None, overrides: dict | None = None) -> TrainConfig:
    """``configs/train.yaml`` (or ``path``) with optional overrides, validated, its model
    names checked against the registry."""
    from fdd.config.train import DEFAULT_TRAIN_CONFIG, read_train_config

    return check_models(read_train_config(path, overrides), str(path or DEFAULT_TRAIN_CONFIG))


def display_name(name: str) -> str:
    """A model's name as the paper writes it; an unregistered one (an experiment of an
    older fdd) keeps its own."""
    return MODELS[name].display if name in MODELS else name


class AllClasses:
    """Wraps a classifier so that it always scores ``n_classes`` classes (codes 0..n-1).

    A training part may lack a class (a fold of a small campaign); XGBoost refuses
    non-contiguous labels and scikit-learn models would drop the class's score column, so
    codes are re-encoded for the fit and scores are mapped back, 0 for the absent classes.
    """

    def __init__(self, model, name: str, n_classes: int):
        self.model, self.name, self.n_classes = model, name, n_classes

    @property
    def kind(self) -> ModelKind:
        return MODELS[self.name]

    def fit(self, X, y, w, eval_set=None, on_step: OnStep | None = None):
        """Fit on codes 0..n-1; ``on_step`` hears the held-out loss as the fit goes on (a
        model with ``early_stopping``, given ``eval_set``)."""
        self.present_ = np.unique(y)
        code = {c: i for i, c in enumerate(self.present_)}
        local = np.array([code[c] for c in y])
        if eval_set is not None:
            keep = np.isin(eval_set[1], self.present_)
            eval_set = (eval_set[0][keep], np.array([code[c] for c in eval_set[1][keep]]))
            if len(eval_set[1]) == 0:
                eval_set = None
        self.kind.fit(self.model, X, local, w, eval_set, on_step)
        return self

    def scores(self, X) -> np.ndarray:
        out = np.zeros((len(X), self.n_classes))
        if len(self.present_) == 1:
            out[:, self.present_[0]] = 1.0
            return out
        out[:, self.present_] = self.kind.scores(self.model, X)
        return out

    def predict(self, X) -> np.ndarray:
        return self.scores(X).argmax(axis=1)
