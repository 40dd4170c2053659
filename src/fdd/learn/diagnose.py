"""A streaming diagnoser: classify a live stream of samples, window by window.

It keeps the last ``size`` samples and, every ``stride`` samples once it has a full window,
computes the selected features of that window with the same code as training and predicts
the class, its probability and, where the experiment learnt sizes for it, the fault's size;
the experiment's decision layer (``fdd.learn.alarms``) turns the windows into alarms.
Samples come one at a time (``push``, as on the robot) or in blocks (``push_many``: the same
verdicts, the windows a block completes computed in one batch, as a recording is replayed).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fdd.dataset.schema import SIGNALS
from fdd.faults.base import NORMAL
from fdd.features.base import Batch
from fdd.features.extract import RECOVERY_MODES
from fdd.features.motion import MotionState, with_motion
from fdd.features.pool import compute, pool
from fdd.features.scan_map import ScanMap
from fdd.learn.alarms import Alarm, DecisionLayer
from fdd.learn.artifacts import read_experiment
from fdd.learn.novelty import Novelty


@dataclass(frozen=True)
class Diagnosis:
    """One window's verdict: the class, its probability, and the fault's estimated size in
    its unit when the experiment learnt sizes for that class (else None); then what the
    decision layer makes of the run so far: the class of the active alarm (None: none) and
    the probability that some fault is present."""

    cls: str
    probability: float
    magnitude: float | None = None
    unit: str = ""
    alarm: str | None = None
    fault_probability: float = 0.0


class Diagnoser:
    def __init__(
        self,
        model,
        features: list[str],
        classes: list[str],
        *,
        size: int,
        stride: int,
        start_pose,
        range_max: float,
        scan_map: ScanMap | None = None,
        magnitudes: dict | None = None,
        missing: tuple[str, ...] = (),
        layer: DecisionLayer | None = None,
        novelty: Novelty | None = None,
    ):
        self.model, self.features, self.classes = model, features, classes
        self.filter = layer.start() if layer is not None else None
        self.novelty = novelty if self.filter is not None else None  # its score feeds the layer
        # What each window needs: the model's features, and the novelty model's
        # (alarms.novelty_features: the cross-checks too, by default).
        read = [] if self.novelty is None else self.novelty.features
        extra = [f for f in read if f not in features]
        self._computed = [*features, *extra]
        self.magnitudes = magnitudes or {"features": [], "regressors": {}, "units": {}}
        # LiDAR odometry and the run baselines only for a model (or size regressor) that reads
        # them: they cost a quarter of a run's extraction (benchmarks/run.py features).
        sized = self.magnitudes["features"] if self.magnitudes["regressors"] else []
        read = {*self._computed, *sized}
        self._motion_needed = any(pool()[f].family == "redundancy" for f in read)
        self.size, self.stride = size, stride
        self.start_pose, self.range_max = tuple(start_pose), range_max
        self.scan_map = scan_map
        self.missing = tuple(missing)  # input columns the source lacks (NaN): features may be NaN
        self.undefined: set[str] = set()  # selected features that came out NaN so far
        self._signals: dict[str, np.ndarray] | None = None  # the last size - 1 samples
        self._scans: np.ndarray | None = None
        self._motion = MotionState()  # the sensors' motion estimates carried across pushes
        self._pending: list[Mapping] = []  # samples pushed one at a time, not yet in a batch
        self.seen = 0

    @classmethod
    def load(
        cls,
        exp_dir: Path,
        *,
        start_pose,
        range_max: float,
        scan_map: ScanMap | None = None,
        model: str = "xgboost",
        missing: tuple[str, ...] = (),
    ):
        """The final ``model`` of an experiment folder written by ``fdd train``; ``scan_map``
        (the robot's map and laser mount, ``fdd.features.extract.scan_map_of`` for a run file)
        is needed when the model, or a size regressor (which reads every candidate feature),
        reads a map feature. ``missing`` names input columns the source lacks (NaN): features
        that read them are NaN, which the trees treat as missing values, instead of an error."""
        exp = read_experiment(Path(exp_dir))
        saved, window = exp.final_model(model), exp.window
        return cls(
            saved["model"],
            saved["features"],
            saved["classes"],
            size=window["size"],
            stride=window["stride"],
            start_pose=start_pose,
            range_max=range_max,
            scan_map=scan_map,
            magnitudes=exp.magnitude_model(),
            missing=missing,
            layer=exp.decision(model),
            novelty=saved["novelty"],
        )

    def push(self, sample: Mapping) -> Diagnosis | None:
        """Add one sample (the run columns of one row, ``ranges`` as (B,)); return the
        diagnosis of the window it completes, or None. Samples wait in a list until one
        completes a window, and then go in as one block."""
        self._pending.append(sample)
        end = self.seen + len(self._pending) - 1
        if end < self.size - 1 or (end - (self.size - 1)) % self.stride:
            return None
        return self.push_many({})[-1]

    def push_many(self, block: Mapping[str, np.ndarray]) -> list[Diagnosis]:
        """Add consecutive samples (each column an array over them, ``ranges`` (k, B)); return
        the diagnoses of the windows they complete, in order: the same as pushing them one by
        one, computed in one batch."""
        if self._pending:  # samples pushed one at a time go first
            rows, self._pending = self._pending, []
            names = (*SIGNALS, "nav_state")
            head = {n: np.array([r[n] for r in rows]) for n in names}
            head["ranges"] = np.stack([np.asarray(r["ranges"], np.float32) for r in rows])
            block = {n: np.concatenate([head[n], block[n]]) if block else head[n] for n in head}
        signals = {name: np.asarray(block[name], dtype=np.float64) for name in SIGNALS}
        signals["nav_recovery"] = np.isin(np.asarray(block["nav_state"]), RECOVERY_MODES)
        scans = np.asarray(block["ranges"], dtype=np.float32)
        k = len(scans)
        if self._motion_needed:
            signals, self._motion = with_motion(
                signals, scans, self.scan_map, self.range_max, self._motion
            )
        if self._signals is not None:
            signals = {n: np.concatenate([self._signals[n], v]) for n, v in signals.items()}
            scans = np.concatenate([self._scans, scans])
        held = len(scans) - k  # samples kept from earlier pushes
        ends = np.arange(self.seen, self.seen + k)  # sample numbers of the new samples
        done = ends[(ends >= self.size - 1) & ((ends - (self.size - 1)) % self.stride == 0)]
        self.seen += k
        keep = max(len(scans) - (self.size - 1), 0)
        self._signals = {n: v[keep:] for n, v in signals.items()}
        self._scans = scans[keep:]
        if not len(done):
            return []
        last = done - (self.seen - k) + held  # positions of the windows' last samples
        t_end = signals["t"][last]
        first = int(last[0]) - (self.size - 1)  # the batch starts at the first window's start
        rows = last[:, None] - first - np.arange(self.size - 1, -1, -1)[None, :]
        signals = {n: v[first:] for n, v in signals.items()}
        batch = Batch(signals, scans[first:], rows, self.start_pose, self.range_max, self.scan_map)
        strict = not self.missing
        values = compute(batch, self._computed, strict=strict)
        x = np.column_stack([values[f] for f in self.features])
        self.undefined |= {f for f in self.features if not np.isfinite(values[f]).all()}
        scores = self.model.scores(x)
        novel = evidence = None
        if self.novelty is not None:
            read = np.column_stack([values[f] for f in self.novelty.features])
            novel, evidence = self.novelty.assess(read, scores)
        picked = scores.argmax(axis=1)
        labels = [self.classes[i] for i in picked]
        sizes: list[float | None] = [None] * len(labels)
        regressors = self.magnitudes["regressors"]
        if any(label in regressors for label in labels):
            names = self.magnitudes["features"]
            values |= compute(batch, [f for f in names if f not in values], strict=strict)
            xm = np.column_stack([values[f] for f in names])
            for label, reg in regressors.items():
                at = [i for i, c in enumerate(labels) if c == label]
                if at:
                    for i, v in zip(at, reg.predict(xm[at]), strict=True):
                        sizes[i] = float(v)
        units = self.magnitudes["units"]
        out = []
        for i, c in enumerate(labels):
            unit = units.get(c, "") if sizes[i] is not None else ""
            alarm, fault = None, 0.0
            if self.filter is not None:
                size = None if sizes[i] is None else (c, sizes[i], unit)
                posterior, alarm = self.filter.push(
                    float(t_end[i]),
                    scores[i],
                    size,
                    None if novel is None else float(novel[i]),
                    None if evidence is None else evidence[i],
                )
                fault = 1.0 - float(posterior[self.classes.index(NORMAL)])
            out.append(Diagnosis(c, float(scores[i, picked[i]]), sizes[i], unit, alarm, fault))
        return out

    @property
    def alarms(self) -> list[Alarm]:
        """The alarms raised so far (the active one with ``cleared_at`` None)."""
        return [] if self.filter is None else self.filter.alarms
