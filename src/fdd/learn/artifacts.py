"""The experiment folder (``artifacts/<exp>/``): every file name, one typed ``Experiment``,
and the one pair of functions that write and read it.

``fdd train`` writes it, and ``fdd report`` and the ``Diagnoser`` read it, only through this
module. Everything a report shows is in these files: the runs used (with their fault
episodes), the window settings, the metrics and predictions, so neither training nor
reporting re-reads ``configs/``.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.atomic import atomic_path
from fdd.errors import ConfigError, DataContractError
from fdd.learn.explain import Explanation
from fdd.learn.models import MODELS

METRICS = "metrics.json"
CONFIG = "config.json"  # the train config, the window settings, and whether it leaks
VERSIONS = "versions.json"
DATASET = "dataset.json"  # the data folder and every run used, windows per scenario and label
PREDICTIONS = "predictions.parquet"
SELECTED = "selected_features.json"
SHAP_RANKING = "shap.json"
SHAP_VALUES = "shap_values.npz"
MAGNITUDE = "magnitude.joblib"  # per-class fault-size regressors, when a class had sizes to learn
DECISION = "decision.json"  # per model, the fitted decision layer (fdd.learn.alarms)
JOURNAL = "optuna.journal"
REQUIRED = (METRICS, CONFIG, VERSIONS, DATASET, PREDICTIONS)
EVAL_DIR = "eval"  # artifacts/<exp>/eval/<label>/: the experiment applied to another dataset


def model_file(name: str) -> str:
    return f"model_{name}.joblib"


def native_file(name: str) -> str:
    """A final model in its library's own format, for tools outside Python (XGBoost JSON)."""
    return f"model_{name}.json"


@dataclass(frozen=True)
class Experiment:
    path: Path
    metrics: dict
    config: dict
    versions: dict
    dataset: dict
    title: str | None = None  # the name shown for an evaluation (``exp@label``)

    @property
    def name(self) -> str:
        return self.title or self.path.name

    @property
    def leaky(self) -> bool:
        return bool(self.metrics["leaky"])

    @property
    def window(self) -> dict:
        """size, stride (samples) and label policy of the windows trained on."""
        return self.config["window"]

    @property
    def models(self) -> list[str]:
        """In the order of the train config (the metrics file sorts its keys)."""
        return [m for m in self.config["models"] if m in self.metrics["test"]]

    @property
    def primary(self) -> str:
        """The model the report details: XGBoost (the paper's) when trained, else the best."""
        if "xgboost" in self.models:
            return "xgboost"
        return max(self.models, key=lambda m: self.metrics["test"][m]["macro_f1"])

    @property
    def config_hash(self) -> str:
        text = json.dumps(self.config, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    @property
    def runs(self) -> dict[str, dict]:
        """run_id -> the run's record (``RunMetadata.record()``)."""
        return {r["run_id"]: r for r in self.dataset["runs"]}

    @cached_property
    def predictions(self) -> pd.DataFrame:
        return pd.read_parquet(self.path / PREDICTIONS)

    def test_predictions(self, model: str) -> pd.DataFrame:
        p = self.predictions
        return p[(p["model"] == model) & (p["split"] == "test")].reset_index(drop=True)

    def test_intervals(self, model: str) -> dict:
        """The 95 % run-bootstrap intervals of ``model``'s test F1s: as training stored them,
        or computed the same way from the stored test predictions (older experiments)."""
        stored = self.metrics["test"][model].get("intervals")
        if stored is not None:
            return stored
        from fdd.learn.evaluate import run_bootstrap

        t = self.test_predictions(model)
        return run_bootstrap(t["label"].to_numpy(), t["predicted"].to_numpy(),
                             t["run_id"].to_numpy(), self.metrics["classes"],
                             seed=self.config.get("seed", 0))  # fmt: skip

    @property
    def has_shap(self) -> bool:
        """Whether this experiment's explainable model was explained (train removes the
        values when an --exp is retrained without it)."""
        return (
            any(m in MODELS and MODELS[m].explainable for m in self.models)
            and (self.path / SHAP_VALUES).exists()
        )

    def explanation(self) -> Explanation:
        return read_explanation(self.path)

    def offset_cm(self) -> float | None:
        """The radial offset (cm) of the experiment's runs when they all share one fixed
        offset (the paper's Tables III-V are per offset); None otherwise."""
        offsets = {
            round(f["magnitude"] * 100.0, 2)
            for r in self.dataset["runs"]
            for f in r.get("faults", [])
            if f["type"] == "radial_offset" and f["fixed"]
        }
        return offsets.pop() if len(offsets) == 1 else None

    def magnitude_model(self) -> dict | None:
        """The per-class regressors of size and time since onset (``features``,
        ``regressors``, ``units``, ``ages``), or None when no class had either to learn
        (``fdd.learn.magnitude``)."""
        import joblib

        path = self.path / MAGNITUDE
        return joblib.load(path) if path.exists() else None

    def decision(self, model: str):
        """``model``'s decision layer (``fdd.learn.alarms.DecisionLayer``): as training
        stored it, or fitted the same way from the stored fold predictions (an experiment of
        an older fdd), with the alarm settings of its config or else configs/train.yaml's."""
        from fdd.learn.alarms import DecisionLayer, fit_from_predictions

        path = self.path / DECISION
        if path.exists():
            stored = json.loads(path.read_text())
            if model in stored:
                return DecisionLayer.from_dict(stored[model])
        p = self.predictions
        cv = p[(p["model"] == model) & (p["split"] == "cv")]
        if cv.empty:
            raise DataContractError(
                f"{self.path}: no held-out fold predictions of {model} to fit its alarms on; "
                "rerun `fdd train` with this --exp"
            )
        from fdd.config.train import read_train_config

        alarms = read_train_config().alarms.model_dump() | self.config.get("alarms", {})
        stride_s, window = self.metrics["stride_s"], self.config["window"]
        return fit_from_predictions(
            cv, self.runs, self.metrics["classes"], stride_s=stride_s,
            window_s=stride_s * window["size"] / window["stride"],
            normal_weight=self.config["normal_weight"],
            budget_per_hour=alarms["false_alarms_per_hour"], clear_at=alarms["clear_at"],
            unknown_share=alarms["unknown_share"],
        )  # fmt: skip

    def final_model(self, name: str) -> dict:
        """The saved final model ``name``: ``model``, its ``features``, ``classes`` and
        ``novelty`` (``fdd.learn.novelty.Novelty``; None from an older fdd, whose novelty
        model read the selected features only and scores no unknown fault it was not
        trained on: its Unknown channel stays off until it is trained again)."""
        import joblib

        path = self.path / model_file(name)
        if not path.exists():
            raise DataContractError(f"{path}: no final {name} model in this experiment")
        saved = {"novelty": None} | joblib.load(path)
        if not hasattr(saved["novelty"], "features"):
            saved["novelty"] = None
        return saved


@dataclass(frozen=True)
class Evaluation:
    """An experiment's final models applied to another dataset (``fdd evaluate``)."""

    path: Path  # artifacts/<exp>/eval/<label>
    metrics: dict  # classes, stride_s, and per model the classification metrics
    dataset: dict  # data folder, features table, runs (records), window counts

    @property
    def label(self) -> str:
        return self.path.name

    @property
    def experiment(self) -> str:
        return self.path.parent.parent.name

    @property
    def name(self) -> str:
        return f"{self.experiment}@{self.label}"

    @cached_property
    def predictions(self) -> pd.DataFrame:
        return pd.read_parquet(self.path / PREDICTIONS)

    @property
    def leaky(self) -> bool:
        """Whether it scored runs the final models were trained on (the same run data)."""
        return bool(self.dataset.get("seen_runs"))

    def as_experiment(self, exp: Experiment) -> Experiment:
        """The evaluation in the shape of an experiment whose test set is this dataset, so a
        comparison can put it in a column beside experiments (leaky when it scored runs the
        models were trained on)."""
        metrics = {k: v for k, v in exp.metrics.items() if k not in ("test", "folds")}
        metrics |= {
            "leaky": exp.leaky or self.leaky,
            "test": self.metrics["models"],
            "folds": {},
            "classes": self.metrics["classes"],
            "n_windows": self.dataset["n_windows"],
            "n_runs": self.dataset["n_runs"],
        }
        return Experiment(self.path, metrics, exp.config, exp.versions, self.dataset, self.name)


def write_evaluation(
    exp_dir: Path, label: str, *, metrics: dict, dataset: dict, predictions: pd.DataFrame
) -> Evaluation:
    """Write an evaluation under ``exp_dir/eval/<label>``: its files go into a hidden folder
    that then takes the label's place, so an interrupted evaluation leaves no half of one
    (nor new metrics beside old predictions)."""
    import shutil
    import tempfile

    if not label or "/" in label or label.startswith(".") or "@" in label:
        raise ConfigError(f"--name must be a plain folder name (no '/', '@' or leading '.'); "
                          f"got {label!r}")  # fmt: skip
    root = Path(exp_dir) / EVAL_DIR
    root.mkdir(parents=True, exist_ok=True)
    path = root / label
    tmp = Path(tempfile.mkdtemp(prefix=f".{label}.", dir=root))
    try:
        _write_json(tmp / DATASET, dataset)
        predictions.to_parquet(tmp / PREDICTIONS, index=False)
        _write_json(tmp / METRICS, metrics)
        if path.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{label}.old.", dir=root))
            path.rename(old / label)
            tmp.rename(path)
            shutil.rmtree(old)
        else:
            tmp.rename(path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return read_evaluation(path)


def read_evaluation(path: Path) -> Evaluation:
    path = Path(path)
    missing = [f for f in (METRICS, DATASET, PREDICTIONS) if not (path / f).exists()]
    if missing:
        raise DataContractError(
            f"{path}: not a complete evaluation (missing {', '.join(missing)}); rerun "
            "`fdd evaluate` with this --name"
        )
    return Evaluation(path, *(json.loads((path / f).read_text()) for f in (METRICS, DATASET)))


def evaluations(exp: Experiment) -> list[Evaluation]:
    """Every evaluation stored under the experiment, by label."""
    root = exp.path / EVAL_DIR
    found = sorted(p for p in root.glob("*") if not p.name.startswith("."))
    return [read_evaluation(p) for p in found if (p / METRICS).exists()]


def _write_json(path: Path, data) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True, default=float))


def write_experiment(
    exp_dir: Path,
    *,
    config: dict,
    metrics: dict,
    dataset: dict,
    versions: dict,
    selected: dict[str, list[str]],
    finals: dict,
    predictions: pd.DataFrame,
    explanation: tuple[str, Explanation] | None,
    seed: int,
    magnitudes: dict | None = None,
    decisions: dict | None = None,
    novelties: dict | None = None,
) -> Experiment:
    """Write every file of an experiment, each atomically; files an earlier training of the
    same folder left that this one does not write (a model no longer trained, SHAP values of
    an XGBoost no longer there) are removed. ``novelties`` (``fdd.learn.novelty.Novelty`` per
    model) are saved with the final models."""
    import joblib

    exp_dir = Path(exp_dir)
    exp_dir.mkdir(parents=True, exist_ok=True)
    _write_json(exp_dir / METRICS, metrics)
    _write_json(exp_dir / SELECTED, selected)
    _write_json(exp_dir / CONFIG, config)
    _write_json(exp_dir / VERSIONS, versions)
    _write_json(exp_dir / DATASET, dataset)
    with atomic_path(exp_dir / PREDICTIONS) as tmp:
        predictions.to_parquet(tmp, index=False)
    for name, model in finals.items():
        if MODELS[name].save_native:
            with atomic_path(exp_dir / native_file(name)) as tmp:
                MODELS[name].save_native(model.model, tmp)
        with atomic_path(exp_dir / model_file(name)) as tmp:
            joblib.dump({"model": model, "features": selected[name],
                         "classes": metrics["classes"],
                         "novelty": (novelties or {}).get(name)}, tmp)  # fmt: skip
    if magnitudes is not None:
        with atomic_path(exp_dir / MAGNITUDE) as tmp:
            joblib.dump(magnitudes, tmp)
    if decisions:
        _write_json(exp_dir / DECISION, {m: d.to_dict() for m, d in decisions.items()})
    stale = [f(m) for m in MODELS if m not in finals for f in (model_file, native_file)]
    stale += [SHAP_VALUES, SHAP_RANKING] if explanation is None else []
    stale += [MAGNITUDE] if magnitudes is None else []
    stale += [] if decisions else [DECISION]
    for name in stale:
        (exp_dir / name).unlink(missing_ok=True)
    if explanation is not None:
        write_explanation(exp_dir, *explanation, seed)
    return read_experiment(exp_dir)


def write_explanation(exp_dir: Path, model: str, ex: Explanation, seed: int) -> None:
    """The SHAP values (npz) and rankings (JSON) of ``model``'s explanation."""
    with atomic_path(exp_dir / SHAP_VALUES) as tmp, open(tmp, "wb") as f:
        np.savez_compressed(
            f,
            values=ex.values,
            data=ex.data,
            labels=ex.labels.astype(str),
            base_values=ex.base_values,
            features=np.array(ex.features),
            classes=np.array(ex.classes),
        )
    per_class = ex.per_class()
    ranking = {
        "model": model,
        "n_windows": len(ex.labels),
        "seed": seed,
        "windows_per_class": {c: int((ex.labels == c).sum()) for c in ex.classes},
        "global": _ranked(ex.global_ranking()),
        "global_is": "mean |SHAP| over the windows and the model's class outputs",
        "per_class": {c: _ranked(per_class[c].sort_values(ascending=False)) for c in ex.classes},
    }
    _write_json(exp_dir / SHAP_RANKING, ranking)


def read_explanation(exp_dir: Path) -> Explanation:
    path = Path(exp_dir) / SHAP_VALUES
    if not path.exists():
        raise DataContractError(f"{path}: no SHAP values in this experiment")
    with np.load(path) as z:
        return Explanation(
            [str(f) for f in z["features"]],
            [str(c) for c in z["classes"]],
            z["values"],
            z["data"],
            z["labels"].astype(object),
            z["base_values"],
        )


def _ranked(s: pd.Series) -> list[dict]:
    return [{"feature": f, "mean_abs_shap": float(v)} for f, v in s.items()]


def read_experiment(path: Path) -> Experiment:
    """Read an experiment folder; a clear error names what is missing."""
    path = Path(path)
    if not path.is_dir():
        raise DataContractError(f"{path}: no such experiment folder; run `fdd train` first")
    missing = [f for f in REQUIRED if not (path / f).exists()]
    if missing:
        raise DataContractError(
            f"{path}: not a complete experiment (missing {', '.join(missing)}); "
            "rerun `fdd train` with this --exp"
        )
    parts = {}
    for name, file in (("metrics", METRICS), ("config", CONFIG), ("versions", VERSIONS),
                       ("dataset", DATASET)):  # fmt: skip
        try:
            parts[name] = json.loads((path / file).read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise DataContractError(f"{path / file}: not valid JSON ({exc})") from None
    runs = parts["dataset"].get("runs", [])
    if "window" not in parts["config"] or any("faults" not in r for r in runs):
        raise DataContractError(
            f"{path}: written by an older fdd (no window settings or fault episodes); "
            "rerun `fdd train` with this --exp"
        )
    return Experiment(path, **parts)


def latest(artifacts: Path) -> Path:
    """The most recently trained experiment in ``artifacts``."""
    found = [p.parent for p in Path(artifacts).glob(f"*/{METRICS}")]
    if not found:
        raise DataContractError(f"{artifacts}: no experiment here; run `fdd train` first")
    return max(found, key=lambda p: (p / METRICS).stat().st_mtime)


def resolve(name: str | None, artifacts: Path) -> Path:
    """An experiment by name in ``artifacts``, or by folder; the latest when ``name`` is None."""
    if name is None:
        return latest(artifacts)
    p = Path(name)
    return p if p.is_dir() and (p / METRICS).exists() else Path(artifacts) / name


def read_column(name: str, artifacts: Path) -> Experiment:
    """An experiment, or with ``exp@label`` one of its evaluations shaped as an experiment."""
    exp_name, _, label = name.partition("@")
    exp = read_experiment(resolve(exp_name, artifacts))
    if not label:
        return exp
    return read_evaluation(exp.path / EVAL_DIR / label).as_experiment(exp)


def default_name(config: dict, run_ids) -> str:
    """``<protocol>-<hash>``: the hash of the experiment's config (train config and window
    settings) and the runs, so the same training on the same runs reuses its folder (and
    resumes its studies), and any other gets a folder of its own."""
    text = json.dumps(config, sort_keys=True) + ",".join(sorted(run_ids))
    return f"{config['protocol']}-{hashlib.sha256(text.encode()).hexdigest()[:8]}"


HEARTBEAT_S = 30  # s between a running trial's heartbeats in an RDB storage


def study_storage(exp_dir: Path, url: str | None):
    """Optuna's storage: an RDB URL (opened now, so a bad one fails before any work), else a
    journal file in the experiment folder."""
    from optuna.storages import JournalStorage, RDBStorage
    from optuna.storages.journal import JournalFileBackend

    if url:
        import warnings

        from optuna.exceptions import ExperimentalWarning
        from sqlalchemy.exc import SQLAlchemyError

        for attempt in range(3):
            try:  # the heartbeat fails the running trials of a process that died
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ExperimentalWarning)
                    return RDBStorage(
                        url, heartbeat_interval=HEARTBEAT_S, grace_period=3 * HEARTBEAT_S
                    )
            except (SQLAlchemyError, ImportError, ValueError) as exc:
                # Processes started together race to create the schema: the loser retries.
                if "already exists" in str(exc) and attempt < 2:
                    continue
                reason = str(exc).splitlines()[0]
                raise ConfigError(f"--storage: cannot open {url!r} ({reason})") from None

    Path(exp_dir).mkdir(parents=True, exist_ok=True)
    return JournalStorage(JournalFileBackend(str(Path(exp_dir) / JOURNAL)))
