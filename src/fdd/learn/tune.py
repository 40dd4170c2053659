"""Optuna tuning of one model on one training part, scored on held-out runs.

The objective is a plain function of a trial; studies are seeded TPE, stored in a journal
file in the experiment folder by default or in any RDB URL (``--storage``), so several
machines can share one study; a rerun resumes a study instead of repeating its trials.
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fdd.errors import ConfigError
from fdd.learn import split
from fdd.learn.models import MODELS, AllClasses, sample_weights, suggest

if TYPE_CHECKING:
    import optuna

    from fdd.config.train import TrainConfig


@dataclass(frozen=True)
class TuneResult:
    params: dict
    value: float  # best macro-F1 on the validation runs
    n_trials: int  # complete trials: fewer than asked when one scored a perfect 1.0


@dataclass(frozen=True)
class Part:
    """A training part: features, integer labels, string labels (for weights), run groups."""

    X: np.ndarray
    y: np.ndarray
    labels: np.ndarray
    groups: np.ndarray

    def take(self, idx: np.ndarray) -> Part:
        return Part(self.X[idx], self.y[idx], self.labels[idx], self.groups[idx])

    def columns(self, keep: np.ndarray) -> Part:
        """The part with only the feature columns ``keep`` (a boolean mask)."""
        return Part(self.X[:, keep], self.y, self.labels, self.groups)


def fit_model(
    name: str, params: dict, part: Part, cfg: TrainConfig, protocol: str, seed: int, n_classes: int
) -> AllClasses:
    """Fit ``name`` on ``part``; a model with early stopping stops on a held-out share of
    its runs."""
    kind = MODELS[name]
    fixed = cfg.fixed.get(kind.space, {})
    built = kind.build(params | fixed, seed, cfg.early_stopping_rounds)
    model = AllClasses(built, name, n_classes)
    if kind.early_stopping:
        fit_idx, es_idx = split.holdout(
            protocol, part.y, part.groups, cfg.early_stopping_fraction, seed + 1
        )
        f, e = part.take(fit_idx), part.take(es_idx)
        if len(np.unique(e.y)) >= 2:
            return model.fit(f.X, f.y, sample_weights(f.labels, cfg.normal_weight), (e.X, e.y))
        # Too few runs for a hold-out with two classes: stopping on one class's loss would stop
        # at random, so the trial's n_estimators stands.
    return model.fit(part.X, part.y, sample_weights(part.labels, cfg.normal_weight))


def make_objective(
    name: str, fit: Part, val: Part, cfg: TrainConfig, protocol: str, seed: int, n_classes: int
) -> Callable[[optuna.Trial], float]:
    """Macro-F1 on the validation part ``val`` of a model fitted on ``fit``."""
    from sklearn.metrics import f1_score

    space = cfg.spaces[MODELS[name].space]

    def objective(trial: optuna.Trial) -> float:
        model = fit_model(name, suggest(trial, space), fit, cfg, protocol, seed, n_classes)
        return float(f1_score(val.y, model.predict(val.X), average="macro"))

    return objective


def tune(
    name: str,
    fit: Part,
    val: Part,
    *,
    cfg: TrainConfig,
    protocol: str,
    seed: int,
    storage,
    study_name: str,
    n_classes: int,
    on_trial: Callable[[], None] | None = None,
) -> TuneResult:
    """Tune ``name`` on the inner split (``fit``, ``val``): each already holds only the
    features selected on ``fit``, so the validation runs never inform the selection.

    In a journal (one process) the study runs its remaining trials in order, seeded: the
    same config gives the same trials. In an RDB storage the study may be shared by several
    processes or machines (``shared_optimize``): together they complete exactly ``trials``.
    Either way a study ends early at a perfect validation score: no later trial can beat it,
    and the best trial is the first (lowest-numbered) with the best value, so the chosen
    parameters are the ones all ``trials`` would have chosen. (Optuna's RDB storage breaks
    ties as the database returns rows, so the tie is broken here, for both storages.)
    """
    import optuna
    from optuna.storages import RDBStorage

    shared = isinstance(storage, RDBStorage)
    sampler = optuna.samplers.TPESampler(
        seed=_process_seed(seed) if shared else seed, constant_liar=shared
    )
    study = optuna.create_study(
        direction="maximize",
        sampler=sampler,
        storage=storage,
        study_name=study_name,
        load_if_exists=True,
    )
    objective = make_objective(name, fit, val, cfg, protocol, seed, n_classes)
    if shared:
        shared_optimize(study, objective, cfg.trials, on_trial)
    else:
        done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
        callbacks = [_stop_at_perfect] + ([lambda study, trial: on_trial()] if on_trial else [])
        if done < cfg.trials and not _perfect(study):
            study.optimize(objective, n_trials=cfg.trials - done, callbacks=callbacks)
    complete = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    best = max(complete, key=lambda t: (t.value, -t.number))
    return TuneResult(dict(best.params), float(best.value), len(complete))


PERFECT = 1.0  # the highest macro-F1


def _perfect(study, complete=None) -> bool:
    """Whether a complete trial (of ``complete``, default the study's) scored PERFECT."""
    from optuna.trial import TrialState

    if complete is None:
        complete = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
    return any(t.value >= PERFECT for t in complete)


def _stop_at_perfect(study, trial) -> None:
    if trial.value is not None and trial.value >= PERFECT:
        study.stop()


POLL_S = 0.2  # s between looks at a shared study whose last trials run elsewhere
MAX_WAIT_S = 3600.0  # s without a finished trial before a shared study's wait is an error
_WORKER = f"{socket.gethostname()}:{os.getpid()}"  # who ran a shared trial, kept with it


def shared_optimize(study, objective, trials: int, on_trial=None) -> None:
    """Run trials of a study other processes may be running too, until it holds exactly
    ``trials`` complete ones (or one with a perfect score), then wait for theirs: every
    process returns with the same study. A trial is taken only while complete and running
    ones number fewer than ``trials``; when two processes take the last place at once, the
    later trial (the storage numbers trials atomically) is closed as pruned, unrun. Each
    trial runs through ``study.optimize`` so the storage's heartbeat covers it: the running
    trials of a process that died are failed (``study_storage``) and run again here."""
    import time

    import optuna
    from optuna.storages import fail_stale_trials
    from optuna.trial import TrialState

    live = (TrialState.COMPLETE, TrialState.RUNNING)

    def within_budget(trial):
        ahead = [
            t for t in study.get_trials(deepcopy=False, states=live) if t.number < trial.number
        ]
        if len(ahead) >= trials:
            raise optuna.TrialPruned("another process took the last trial")
        trial.set_user_attr("worker", _WORKER)
        return objective(trial)

    waiting = None  # (since, complete count) while the last places run elsewhere
    while True:
        fail_stale_trials(study)
        done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
        running = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
        complete, perfect = len(done), _perfect(study, done)
        if complete >= trials or (perfect and not running):
            return
        if perfect or complete + len(running) >= trials:
            if waiting is None or waiting[1] != complete:
                waiting = (time.monotonic(), complete)
            elif time.monotonic() - waiting[0] > MAX_WAIT_S:
                raise ConfigError(
                    f"--storage: study {study.study_name!r} has waited {MAX_WAIT_S / 60:.0f} min "
                    "for trials running elsewhere that neither finish nor fail (a process "
                    "killed before its first heartbeat?); fail them with optuna or use a new "
                    "--exp"
                )
            time.sleep(POLL_S)  # the last places are taken: wait for them
            continue
        waiting = None
        done = [lambda _, t: on_trial() if t.state == TrialState.COMPLETE else None]
        study.optimize(within_budget, n_trials=1, callbacks=done if on_trial else [])


def _process_seed(seed: int) -> int:
    """A sampler seed of this process: processes sharing a study must not propose the same
    parameters (a shared study is reproducible in its trial count, not its order)."""
    return int(np.random.SeedSequence([seed, os.getpid()]).generate_state(1)[0])
