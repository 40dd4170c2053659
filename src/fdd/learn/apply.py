"""``fdd evaluate``: an experiment's final models applied to another dataset.

The dataset's windows are cut with the experiment's own window settings (its features table
is extracted again when missing or stale), every final model scores every window, and the
metrics, a per-scenario table and the predictions go under ``artifacts/<exp>/eval/<label>/``.
The experiment is never refitted: this is what a trained diagnoser does on data it has not
seen (another room, another seed, another fault size, another profile).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd

from fdd.config.features import WindowConfig, load_features_config
from fdd.errors import DataContractError
from fdd.learn import magnitude
from fdd.learn.alarms import alarms_by_run
from fdd.learn.artifacts import Evaluation, Experiment, read_experiment, write_evaluation
from fdd.learn.calibration import calibration_summary
from fdd.learn.evaluate import alarm_metrics, fault_episodes, held_out_metrics, stride_seconds
from fdd.provenance import provenance


def default_label(data: Path) -> str:
    """An evaluation's name from its data folder: its last two parts (``stretch-raw``)."""
    parts = Path(data).resolve().parts[-2:]
    return "-".join(p for p in parts if p not in ("", "/"))


def check_scorable(
    frame: pd.DataFrame, exp: Experiment, data: Path, unknown_classes: bool = False
) -> None:
    """Refuse, in one line, a dataset the experiment cannot score: no windows, windows of
    classes it does not know (unless ``unknown_classes``), or none of a class it knows."""
    if frame.empty:
        raise DataContractError(f"{data}: no windows to score (runs too short or no labels)")
    known = exp.metrics["classes"]
    unknown = sorted(set(frame["label"]) - set(known))
    if unknown_classes and not frame["label"].isin(known).any():
        raise DataContractError(
            f"{data}: no windows of the classes experiment {exp.name} knows "
            f"({', '.join(known)}); its window metrics need some"
        )
    if unknown and not unknown_classes:
        raise DataContractError(
            f"{data}: windows of {', '.join(unknown)}, which experiment {exp.name} was not "
            f"trained on (it knows {', '.join(known)}); evaluate it on runs of its classes, "
            "or pass --unknown-classes"
        )


def seen_runs(exp: Experiment, runs: dict[str, dict]) -> list[str]:
    """Runs of ``runs`` that the experiment's final models were fitted on: the same run id
    and config hash (the same data) as one of its runs outside its test split."""
    tested = set(exp.predictions.loc[exp.predictions["split"] == "test", "run_id"])
    trained = {r["run_id"]: r["config_hash"] for r in exp.dataset["runs"]
               if r["run_id"] not in tested}  # fmt: skip
    return sorted(r for r, rec in runs.items() if trained.get(r) == rec["config_hash"])


def per_scenario(frame: pd.DataFrame, predicted: np.ndarray) -> list[dict]:
    """Per scenario: windows, the share predicted as their own label, and the most common
    other prediction (what the scenario is mistaken for)."""
    out = []
    df = frame.assign(predicted=predicted)
    for scenario, g in df.groupby("scenario", sort=True):
        right = g["predicted"] == g["label"]
        wrong = g.loc[~right, "predicted"]
        out.append(
            {
                "scenario": scenario,
                "windows": len(g),
                "labels": sorted(set(g["label"])),
                "correct": float(right.mean()),
                "mistaken_for": wrong.mode().iloc[0] if len(wrong) else None,
            }
        )
    return out


def _magnitude_metrics(exp: Experiment, frame: pd.DataFrame, runs: dict) -> dict | None:
    """The experiment's regressors of size (``magnitude``) and time since onset (``age``)
    scored on the dataset's windows of their classes (given the true class), or None when it
    has none."""
    saved = exp.magnitude_model()
    if saved is None:
        return None
    mags, units = magnitude.window_magnitudes(frame, runs, saved["units"])
    X = frame[saved["features"]].to_numpy(dtype=float)
    labels, groups = frame["label"].to_numpy(dtype=object), frame["run_id"].to_numpy(dtype=object)
    out = {}
    for key, regressors, target, unit in (
        ("magnitude", saved["regressors"], mags, None),
        ("age", saved.get("ages", {}), magnitude.window_ages(frame, runs), magnitude.AGE),
    ):
        trained = exp.metrics.get(key, {})
        out[key] = magnitude.magnitude_metrics(
            regressors, X, labels, target, groups,
            units=saved["units"] | units if unit is None else dict.fromkeys(regressors, unit),
            trained_on={c: trained.get(c, {}).get("trained_on") for c in regressors},
            relative=unit is None,
        )  # fmt: skip
    return out


def _columns(frame: pd.DataFrame, names, reader: str, path: Path) -> np.ndarray:
    """The feature columns ``reader`` reads, or a one-line error naming those missing."""
    missing = [f for f in names if f not in frame.columns]
    if missing:
        raise DataContractError(
            f"{path}: lacks features {reader} reads ({', '.join(missing[:5])}); "
            "extract the features again with this fdd"
        )
    return frame[list(names)].to_numpy()


def evaluate_dataset(
    exp_dir: Path,
    data: Path,
    *,
    features: Path | None = None,
    label: str | None = None,
    campaign: Path | None = None,
    policy: str | None = None,
    unknown_classes: bool = False,
    on_run: Callable[[int, int], None] | None = None,
) -> Evaluation:
    """Score every window of ``data`` (only ``campaign``'s runs when given, each checked to
    be simulated as the campaign plans it) with each final model of the experiment at
    ``exp_dir``; write and return the evaluation.

    ``policy`` overrides the experiment's window label policy: ``last`` scores every window,
    labelled by its last sample, as a deployed diagnoser meets them. Windows other than
    configs/features.yaml's go to a table named for them (``features_name``:
    ``windows-last.parquet``) beside the default one, which stays as it is. Each
    model's windows also go through its decision layer, as fitted on training runs
    (``Experiment.decision``), for its alarms and their metrics, and its probabilities'
    calibration is measured before and after the layer's temperature. With
    ``unknown_classes``, runs of classes the experiment never saw are scored too: the window
    metrics cover the known classes' windows, the alarms every run (``raised`` and
    ``unknown`` per class say how its faults were raised)."""
    from fdd.dataset.batch import campaign_runs
    from fdd.features.extract import default_features_path, ensure_features, features_name

    code = provenance()
    exp = read_experiment(exp_dir)
    window = WindowConfig.model_validate(exp.window | ({"policy": policy} if policy else {}))
    named = features_name(window, load_features_config().window)
    path = Path(features) if features else default_features_path(data).with_name(named)
    wanted = set(campaign_runs(campaign, Path(data))) if campaign is not None else None
    table = ensure_features(Path(data), path, window, on_run=on_run)
    frame = table.frame
    if wanted is not None:
        frame = frame[frame["run_id"].isin(wanted)]
    frame = frame.reset_index(drop=True)
    check_scorable(frame, exp, Path(data), unknown_classes)
    classes = exp.metrics["classes"]
    labels = frame["label"].to_numpy(dtype=object)
    runs = frame["run_id"].to_numpy(dtype=object)
    t_start, t_end = frame["t_start"].to_numpy(), frame["t_end"].to_numpy()
    stride_s = stride_seconds(t_start, t_end, window.size, window.stride)
    episodes = fault_episodes(table.runs, runs, t_end)
    known = np.isin(labels, classes)  # every window, unless unknown_classes
    known_runs = set(runs[known])
    metrics, predictions = {}, []
    for name in exp.models:
        saved = exp.final_model(name)
        scores = saved["model"].scores(
            _columns(frame, saved["features"], f"the {name} model", path)
        )
        novelty = saved["novelty"]
        novel = evidence = None
        if novelty is not None:
            read = _columns(frame, novelty.features, "the novelty model", path)
            novel, evidence = novelty.assess(read, scores)
        predicted = np.array([classes[i] for i in scores.argmax(axis=1)], dtype=object)
        scenario = frame["scenario"].to_numpy(dtype=object)
        m = held_out_metrics(
            list(labels[known]), predicted[known], scores[known], classes, run_id=runs[known],
            t_start=t_start[known], t_end=t_end[known], scenario=scenario[known],
            episodes={r: e for r, e in episodes.items() if r in known_runs}, stride_s=stride_s,
        )  # fmt: skip
        m["per_scenario"] = per_scenario(frame, predicted)
        layer = exp.decision(name)
        decision, fault, raised = alarms_by_run(layer, scores, runs, t_end, novel, evidence)
        m["alarms"] = alarm_metrics(
            raised, decision, run_id=runs, t_end=t_end, scenario=scenario, episodes=episodes,
            stride_s=stride_s, window_s=stride_s * window.size / window.stride,
        )  # fmt: skip
        y = np.array([classes.index(c) for c in labels[known]])
        m["calibration"] = calibration_summary(scores[known], y, layer.temperature)
        metrics[name] = m
        p = frame[["run_id", "scenario", "label", "t_start", "t_end", "window_start"]].copy()
        p["model"], p["predicted"] = name, predicted
        p["alarm"], p["p_fault"] = decision, fault
        if novel is not None:
            p["novelty"] = novel
        for i, c in enumerate(classes):
            p[f"score_{c}"] = scores[:, i]
        predictions.append(p)
    sizes = _magnitude_metrics(exp, frame, table.runs)
    used = sorted(set(runs))
    records = {r: table.runs[r] for r in used}
    dataset = {
        "data": str(data),
        "features": str(path),
        "campaign": None if campaign is None else str(campaign),
        "runs": [table.runs[r] for r in sorted(table.runs) if wanted is None or r in wanted],
        "seen_runs": seen_runs(exp, records),
        "n_runs": len(used),
        "n_windows": len(frame),
        "window": window.model_dump(),
        "provenance": code,  # the code that scored it, as it started
        "windows_per_class": {c: int((labels == c).sum()) for c in sorted(set(labels))},
        "unknown_classes": sorted(set(labels) - set(classes)),
    }
    return write_evaluation(
        Path(exp_dir),
        label or default_label(data),
        metrics={"classes": classes, "stride_s": stride_s, "models": metrics} | (sizes or {}),
        dataset=dataset,
        predictions=pd.concat(predictions, ignore_index=True),
    )
