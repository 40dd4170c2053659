"""Optuna tuning of one model on one training part, scored on held-out runs.

The objective is a plain function of a trial; studies are seeded TPE, stored in a journal
file in the experiment folder by default or in any RDB URL (``--storage``), so several
machines can share one study; a rerun resumes a study instead of repeating its trials. A study
records a digest of what its trials were run on (the fitting and validation windows, their runs
and the config that shapes the objective), so trials of other inputs (features extracted again
by a newer fdd, other runs, another search space) are never taken for this study's.

A model that reports its held-out log loss as it fits (XGBoost per boosting round, the MLP per
epoch) has its trials pruned by the median stopping rule (Golovin et al. 2017, Google Vizier;
Optuna's ``MedianPruner``), as ``pruning`` in the train config sets: a trial whose best loss
so far is worse than the median of the finished trials' at the same step ends there, pruned,
and counts as one of the study's trials.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from fdd.errors import ConfigError
from fdd.learn import split
from fdd.learn.models import MODELS, AllClasses, OnStep, sample_weights, suggest

if TYPE_CHECKING:
    import optuna

    from fdd.config.train import PruneSteps, TrainConfig


INPUTS = "fdd_inputs"  # the study's user attribute holding its inputs' digest
# Config fields no study's objective reads: more trials continue a study, other models or
# alarm settings leave it as it is.
STUDY_FREE = {"trials", "models", "alarms", "shap_windows", "magnitude"}


@dataclass(frozen=True)
class TuneResult:
    params: dict
    value: float  # best macro-F1 on the validation runs
    n_trials: int  # trials run (pruned ones too): fewer than asked when one scored a perfect 1.0
    pruned: int  # of them, pruned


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
    name: str,
    params: dict,
    part: Part,
    cfg: TrainConfig,
    protocol: str,
    seed: int,
    n_classes: int,
    on_step: OnStep | None = None,
) -> AllClasses:
    """Fit ``name`` on ``part``; a model with early stopping stops on a held-out share of
    its runs, whose log loss ``on_step`` hears as the fit goes on."""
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
            weights = sample_weights(f.labels, cfg.normal_weight)
            return model.fit(f.X, f.y, weights, (e.X, e.y), on_step)
        # Too few runs for a hold-out with two classes: stopping on one class's loss would stop
        # at random, so the trial's n_estimators stands.
    return model.fit(part.X, part.y, sample_weights(part.labels, cfg.normal_weight))


def make_objective(
    name: str, fit: Part, val: Part, cfg: TrainConfig, protocol: str, seed: int, n_classes: int
) -> Callable[[optuna.Trial], float]:
    """Macro-F1 on the validation part ``val`` of a model fitted on ``fit``; pruned on its
    held-out loss where ``pruning`` names the model."""
    from sklearn.metrics import f1_score

    kind = MODELS[name]
    space = cfg.spaces[kind.space]
    steps = cfg.pruning.models.get(kind.space)  # only models that report one (check_models)

    def objective(trial: optuna.Trial) -> float:
        on_step = _pruning(trial, steps) if steps is not None else None
        params = suggest(trial, space)
        model = fit_model(name, params, fit, cfg, protocol, seed, n_classes, on_step)
        return float(f1_score(val.y, model.predict(val.X), average="macro"))

    return objective


def _pruning(trial: optuna.Trial, steps: PruneSteps) -> OnStep:
    """Report every ``steps.interval``-th step's held-out loss (negated: the study maximises)
    and end the trial where the pruner says so."""
    import optuna

    def on_step(step: int, loss: float) -> None:
        if step % steps.interval:
            return
        trial.report(-loss, step)
        if trial.should_prune():
            raise optuna.TrialPruned(f"held-out log loss {loss:.4g} at step {step}")

    return on_step


def pruner(cfg: TrainConfig, name: str):
    """The median stopping rule for ``name``'s studies (past its warm-up steps, once
    ``startup_trials`` trials are complete), or none where ``pruning`` leaves it out."""
    import optuna

    steps = cfg.pruning.models.get(MODELS[name].space)
    if steps is None:
        return optuna.pruners.NopPruner()
    return optuna.pruners.MedianPruner(
        n_startup_trials=cfg.pruning.startup_trials, n_warmup_steps=steps.warmup
    )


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
        pruner=pruner(cfg, name),
        storage=storage,
        study_name=study_name,
        load_if_exists=True,
    )
    _check_inputs(study, inputs_digest(name, fit, val, cfg, protocol, seed, n_classes))
    objective = make_objective(name, fit, val, cfg, protocol, seed, n_classes)
    if shared:
        shared_optimize(study, objective, cfg.trials, on_trial)
    else:
        done = len(ran(study.get_trials(deepcopy=False)))
        callbacks = [_stop_at_perfect] + ([lambda study, trial: on_trial()] if on_trial else [])
        if done < cfg.trials and not _perfect(study):
            study.optimize(objective, n_trials=cfg.trials - done, callbacks=callbacks)
    trials = study.get_trials(deepcopy=False)
    complete = [t for t in trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = max(complete, key=lambda t: (t.value, -t.number))
    finished = ran(trials)
    return TuneResult(
        dict(best.params), float(best.value), len(finished), len(finished) - len(complete)
    )


def inputs_digest(
    name: str, fit: Part, val: Part, cfg: TrainConfig, protocol: str, seed: int, n_classes: int
) -> str:
    """What a study's trials depend on, as a digest: the model, the windows and runs of both
    parts, and the config but for ``STUDY_FREE``."""
    digest = hashlib.sha256()
    spec = cfg.model_dump(mode="json", exclude=STUDY_FREE)
    digest.update(json.dumps([name, protocol, seed, n_classes, spec], sort_keys=True).encode())
    for part in (fit, val):
        for values in (part.X, part.y):
            digest.update(np.ascontiguousarray(values, dtype=np.float64).tobytes())
        digest.update("\0".join(map(str, part.groups)).encode())
    return digest.hexdigest()


def _check_inputs(study: optuna.Study, digest: str) -> None:
    """Record ``digest`` on a study with no trial yet; refuse one whose trials ran on other
    inputs (or on inputs an older fdd did not record)."""
    if study.user_attrs.get(INPUTS) == digest:
        return
    trials = study.get_trials(deepcopy=False)
    if not trials:
        study.set_user_attr(INPUTS, digest)
        return
    what = (
        "other inputs" if INPUTS in study.user_attrs else "inputs it did not record (an older fdd)"
    )
    raise ConfigError(
        f"study {study.study_name!r} holds {len(trials)} trials run on {what}: features "
        "extracted again, other runs or another config give other trials; remove the "
        "experiment's optuna.journal (or the study from the --storage database), or train "
        "into another --exp"
    )


def ran(trials: list, running: bool = False) -> list:
    """The trials that count against a study's budget: complete ones and the pruner's (which
    reported a step; a shared study's trial closed unrun reported none), and running ones
    with ``running``."""
    from optuna.trial import TrialState

    return [
        t
        for t in trials
        if t.state == TrialState.COMPLETE
        or (t.state == TrialState.PRUNED and t.intermediate_values)
        or (running and t.state == TrialState.RUNNING)
    ]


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
    ``trials`` run ones (``ran``: complete or pruned; or one with a perfect score), then wait
    for theirs: every process returns with the same study. A trial is taken only while run
    and running ones number fewer than ``trials``; when two processes take the last place at
    once, the later trial (the storage numbers trials atomically) is closed as pruned, unrun
    (it reported no step, so ``ran`` does not count it). Each trial runs through
    ``study.optimize`` so the storage's heartbeat covers it: the running trials of a process
    that died are failed (``study_storage``) and run again here."""
    import time

    import optuna
    from optuna.storages import fail_stale_trials
    from optuna.trial import TrialState

    def within_budget(trial):
        live = ran(study.get_trials(deepcopy=False), running=True)
        ahead = [t for t in live if t.number < trial.number]
        if len(ahead) >= trials:
            raise optuna.TrialPruned("another process took the last trial")
        trial.set_user_attr("worker", _WORKER)
        return objective(trial)

    waiting = None  # (since, complete count) while the last places run elsewhere
    while True:
        fail_stale_trials(study)
        every = study.get_trials(deepcopy=False)
        done = [t for t in every if t.state == TrialState.COMPLETE]
        running = [t for t in every if t.state == TrialState.RUNNING]
        complete, perfect = len(ran(every)), _perfect(study, done)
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
        done = [lambda _, t: on_trial() if ran([t]) else None]
        study.optimize(within_budget, n_trials=1, callbacks=done if on_trial else [])


def _process_seed(seed: int) -> int:
    """A sampler seed of this process: processes sharing a study must not propose the same
    parameters (a shared study is reproducible in its trial count, not its order)."""
    return int(np.random.SeedSequence([seed, os.getpid()]).generate_state(1)[0])
