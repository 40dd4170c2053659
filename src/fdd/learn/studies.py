"""The studies of one training side by side: per tag (an outer fold, or ``final``) its two
feature selections, then per model a study and a refit, spread over processes.

A study is seeded and runs its trials in order inside one process, so the models do not
depend on the number of workers (tests/learn/test_train.py trains with one and with two and
compares). With one worker everything runs here, in the order a reader expects: the tag's
selections, then per model its study and refit. Every process keeps BLAS and OpenMP to one
thread (``fdd.threads``).
"""

from __future__ import annotations

import multiprocessing as mp
import warnings
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from queue import Empty

import numpy as np
import pandas as pd

from fdd.config.train import TrainConfig
from fdd.errors import DataContractError, FddError
from fdd.features.select import FeatureSelector
from fdd.learn import split
from fdd.learn.artifacts import study_storage
from fdd.learn.tune import Part, TuneResult, fit_model, tune
from fdd.threads import one_thread_per_child

POLL_S = 0.2  # s between looks at the workers' trial messages, for the progress bar


@dataclass(frozen=True)
class Plan:
    """What every selection and study of a training shares."""

    features: list[str]
    classes: list[str]
    cfg: TrainConfig
    exp_dir: Path
    storage_url: str | None  # an RDB URL, else the experiment's journal file


@dataclass(frozen=True)
class Selected:
    """A tag's selections: the inner split of its part for tuning, with the features chosen
    on the inner fitting runs, and the features chosen on the whole part for the refit."""

    fit_idx: np.ndarray
    val_idx: np.ndarray
    inner: np.ndarray
    whole: np.ndarray


Fitted = tuple[object, np.ndarray, TuneResult]  # (model, features kept, its study's result)


def select(part: Part, plan: Plan) -> np.ndarray:
    """The feature mask the selector fits on ``part``."""
    if len(np.unique(part.y)) < 2:
        raise DataContractError(
            f"a training part of {len(np.unique(part.groups))} runs holds only "
            f"{plan.classes[part.y[0]]}: too few runs per class for selection and tuning "
            "inside each fold; simulate more runs per scenario or lower --folds"
        )
    s = plan.cfg.selection
    selector = FeatureSelector(s.threshold, s.k, s.ranker.model_dump(), plan.cfg.seed)
    return selector.fit(pd.DataFrame(part.X, columns=plan.features), part.labels).get_support()


def selections(part: Part, plan: Plan) -> Selected:
    """Both selections of a tag's training part: the validation runs of its studies inform
    neither the selection nor the fit that a trial is scored on."""
    cfg = plan.cfg
    fit_idx, val_idx = split.holdout(
        cfg.protocol, part.y, part.groups, cfg.validation_fraction, cfg.seed
    )
    return Selected(fit_idx, val_idx, select(part.take(fit_idx), plan), select(part, plan))


def study(
    name: str, tag: str, part: Part, chosen: Selected, plan: Plan, on_trial: Callable[[str], None]
) -> Fitted:
    """The model ``name`` tuned on the inner split of ``part`` and refitted on all of it.

    An MLP fitted without a held-out share (``models._fit_mlp``) that stops at ``max_iter``
    epochs reaches the budget the config sets, not a failure, so scikit-learn's
    ConvergenceWarning is silenced here (it would break the progress bar)."""
    from sklearn.exceptions import ConvergenceWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        return _study(name, tag, part, chosen, plan, on_trial)


def _study(name, tag, part, chosen, plan, on_trial) -> Fitted:
    cfg = plan.cfg
    fit = part.take(chosen.fit_idx).columns(chosen.inner)
    val = part.take(chosen.val_idx).columns(chosen.inner)
    study_name = f"{Path(plan.exp_dir).name}.{name}-{tag}"  # one RDB may hold many experiments
    result = tune(
        name, fit, val,
        cfg=cfg, protocol=cfg.protocol, seed=cfg.seed,
        storage=_storage(plan), study_name=study_name,
        n_classes=len(plan.classes), on_trial=lambda: on_trial(f"{study_name} trial"),
    )  # fmt: skip
    for _ in range(cfg.trials - result.n_trials):  # a perfect score ended the study early
        on_trial(f"{study_name} perfect, trial skipped")
    model = fit_model(
        name, result.params, part.columns(chosen.whole), cfg, cfg.protocol, cfg.seed,
        len(plan.classes),
    )  # fmt: skip
    return model, chosen.whole, result


def fit_all(
    parts: dict[str, Part], plan: Plan, workers: int, on_step: Callable[[str], None]
) -> dict[str, dict[str, Fitted]]:
    """Per tag and model: the tuned, refitted model, its features and its study's result."""
    from threadpoolctl import threadpool_limits

    models = plan.cfg.models
    workers = max(1, min(workers, len(parts) * len(models)))
    if workers == 1:
        out: dict[str, dict[str, Fitted]] = {}
        with threadpool_limits(1):
            for tag, part in parts.items():
                chosen = selections(part, plan)
                out[tag] = {}
                for name in models:
                    out[tag][name] = study(name, tag, part, chosen, plan, on_step)
                    on_step(f"{name} {tag} fitted")
        return out
    return _pool(parts, plan, workers, on_step)


def _pool(parts, plan, workers, on_step) -> dict[str, dict[str, Fitted]]:
    """The selections of every tag first, then each tag's studies as its selections come
    back; trial messages flow back on a queue for the progress bar."""
    messages = mp.get_context("spawn").Queue()
    pool = worker_pool(workers, messages)
    out: dict[str, dict[str, Fitted]] = {tag: {} for tag in parts}
    try:
        pending = {pool.submit(selections, p, plan): ("select", tag) for tag, p in parts.items()}
        while pending:
            done, _ = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            _drain(messages, on_step)
            for future in done:
                kind, tag = pending.pop(future)
                result = future.result()
                if kind == "select":
                    for name in plan.cfg.models:
                        f = pool.submit(_study_task, name, tag, parts[tag], result, plan)
                        pending[f] = (name, tag)
                else:
                    out[tag][kind] = result
                    on_step(f"{kind} {tag} fitted")
    except BrokenProcessPool as exc:
        _stop(pool)
        raise FddError(
            f"a training worker died ({exc}: killed, out of memory, or a result that could not "
            "be sent back); train with --workers 1 to see its error"
        ) from exc
    except BaseException:
        _stop(pool)
        raise
    pool.shutdown()  # every task is done: this joins the idle workers
    _drain(messages, on_step)  # a worker's last messages may arrive after its result
    return {tag: {name: out[tag][name] for name in plan.cfg.models} for tag in parts}


def worker_pool(workers: int, messages) -> ProcessPoolExecutor:
    """Spawned processes, each with one BLAS/OpenMP thread, whose trials report on
    ``messages``."""
    one_thread_per_child()
    ctx = mp.get_context("spawn")
    return ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init, initargs=(messages,))


def _stop(pool: ProcessPoolExecutor) -> None:
    """End the pool at once: its running studies would otherwise hold the process (and the
    error it reports) until they finish. The executor keeps no public handle on its
    processes; ``_processes`` has been its dict of them since Python 3.2."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.terminate()
    pool.shutdown(wait=False, cancel_futures=True)


def _drain(messages, on_step) -> None:
    while True:
        try:
            on_step(messages.get_nowait())
        except Empty:
            return


_MESSAGES = None  # a worker's queue back to the parent


def _init(messages) -> None:
    """A worker: the queue its trials report on, and Optuna's per-trial log lines off."""
    global _MESSAGES
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    messages.cancel_join_thread()  # a worker ended while its messages are unread must exit
    _MESSAGES = messages


_RDB: dict = {}  # per process: one storage per RDB URL


def _storage(plan: Plan):
    """The study storage of ``plan``: an RDB opened once per process (an engine per study
    would pile up connections), the experiment's journal afresh (a folder trained again
    may have a new journal file)."""
    if plan.storage_url is None:
        return study_storage(Path(plan.exp_dir), None)
    if plan.storage_url not in _RDB:
        _RDB[plan.storage_url] = study_storage(Path(plan.exp_dir), plan.storage_url)
    return _RDB[plan.storage_url]


def _study_task(name, tag, part, chosen, plan) -> Fitted:
    return study(name, tag, part, chosen, plan, _MESSAGES.put)
