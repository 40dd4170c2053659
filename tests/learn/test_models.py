"""The MLP's early stopping: epochs end once the held-out log loss stops improving, and the
best epoch's weights are the ones kept; both models that stop early report that loss as they
fit, so a trial can be pruned."""

from __future__ import annotations

import numpy as np
import sklearn.metrics
from sklearn.metrics import log_loss

from fdd.learn.models import MODELS, AllClasses


def _data(seed: int):
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 3, 600)
    X = rng.normal(size=(600, 6))
    X[:, 0] += 1.5 * y  # separable only in part: the held-out loss has a minimum
    return X, y


def test_mlp_stops_on_the_held_out_loss_and_keeps_its_best_epoch(monkeypatch):
    params = {"hidden": 32, "alpha": 1e-4, "learning_rate_init": 0.01}
    kind = MODELS["mlp"]
    losses = []

    def recording(*args, **kwargs):
        losses.append(log_loss(*args, **kwargs))
        return losses[-1]

    monkeypatch.setattr(sklearn.metrics, "log_loss", recording)
    X, y = _data(0)
    Xe, ye = _data(1)
    built = kind.build(params | {"max_iter": 300, "n_iter_no_change": 10}, 0, None)
    model = AllClasses(built, "mlp", 3).fit(X, y, np.ones(len(y)), (Xe, ye))
    mlp = built.steps[-1][1]
    assert 10 < mlp.n_iter_ == len(losses) < 300  # stopped early
    best = int(np.argmin(losses))
    assert len(losses) - 1 - best >= 10  # ten epochs without a better loss before stopping
    assert mlp.best_epoch_ == best + 1
    kept = log_loss(ye, model.scores(Xe))
    assert np.isclose(kept, losses[best], rtol=1e-12)  # the best epoch's weights
    assert kept < losses[-1]
    assert mlp.random_state == 0  # the seed, not the stream, stays in its parameters

    # The same seed gives the same model; the epochs' shuffles come from one stream.
    again = AllClasses(kind.build(params | {"max_iter": 300, "n_iter_no_change": 10}, 0, None),
                       "mlp", 3).fit(X, y, np.ones(len(y)), (Xe, ye))  # fmt: skip
    np.testing.assert_array_equal(again.scores(Xe), model.scores(Xe))
    # A stream restarted at every epoch (what an integer seed gives partial_fit) shuffles
    # every epoch alike: other weights, so the fit above continued one stream.
    from sklearn.neural_network import _multilayer_perceptron as mlp_module

    monkeypatch.setattr(mlp_module, "check_random_state", lambda _: np.random.RandomState(0))
    reseeded = AllClasses(kind.build(params | {"max_iter": 300, "n_iter_no_change": 10}, 0, None),
                          "mlp", 3).fit(X, y, np.ones(len(y)), (Xe, ye))  # fmt: skip
    assert not np.array_equal(reseeded.scores(Xe), model.scores(Xe))


def test_models_with_early_stopping_report_each_steps_held_out_loss():
    X, y = _data(0)
    Xe, ye = _data(1)
    fixed = {"mlp": {"max_iter": 300, "n_iter_no_change": 10}, "xgboost": {}}
    params = {
        "mlp": {"hidden": 16, "alpha": 1e-4, "learning_rate_init": 0.01},
        "xgboost": {"n_estimators": 40, "max_depth": 2, "learning_rate": 0.3},
    }
    for name in ("mlp", "xgboost"):
        heard = []
        built = MODELS[name].build(params[name] | fixed[name], 0, 5)
        model = AllClasses(built, name, 3).fit(
            X, y, np.ones(len(y)), (Xe, ye), lambda step, loss, h=heard: h.append((step, loss))
        )
        steps, losses = zip(*heard, strict=True)
        assert list(steps) == list(range(1, len(steps) + 1))
        best = int(np.argmin(losses))
        p = model.scores(Xe)
        p /= p.sum(axis=1, keepdims=True)  # XGBoost's float32 probabilities, summed in float64
        assert np.isclose(log_loss(ye, p), losses[best], rtol=1e-5), name
