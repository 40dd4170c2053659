"""A streaming diagnoser: classify a live stream of samples, window by window.

It keeps the last ``size`` samples and, every ``stride`` samples once it has a full window,
computes the selected features of that window with the same code as training and predicts
the class, its probability and, where the experiment learnt sizes for it, the fault's size.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fdd.dataset.schema import SIGNALS
from fdd.features.base import Batch
from fdd.features.extract import RECOVERY_MODES
from fdd.features.pool import compute
from fdd.features.scan_map import ScanMap
from fdd.learn.artifacts import read_experiment


@dataclass(frozen=True)
class Diagnosis:
    """One window's verdict: the class, its probability, and the fault's estimated size in
    its unit when the experiment learnt sizes for that class (else None)."""

    cls: str
    probability: float
    magnitude: float | None = None
    unit: str = ""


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
    ):
        self.model, self.features, self.classes = model, features, classes
        self.magnitudes = magnitudes or {"features": [], "regressors": {}, "units": {}}
        self.size, self.stride = size, stride
        self.start_pose, self.range_max = tuple(start_pose), range_max
        self.scan_map = scan_map
        self._rows: deque = deque(maxlen=size)
        self._scans: deque = deque(maxlen=size)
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
    ):
        """The final ``model`` of an experiment folder written by ``fdd train``; ``scan_map``
        (the robot's map and laser mount, ``fdd.features.extract.scan_map_of`` for a run file)
        is needed when the model, or a size regressor (which reads every candidate feature),
        reads a map feature."""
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
        )

    def push(self, sample: Mapping) -> Diagnosis | None:
        """Add one sample (the run columns of one row, ``ranges`` as (B,)); return the
        diagnosis of the window it completes, or None."""
        self._rows.append(
            {name: float(sample[name]) for name in SIGNALS}
            | {"nav_recovery": float(sample["nav_state"] in RECOVERY_MODES)}
        )
        self._scans.append(np.asarray(sample["ranges"], dtype=np.float32))
        self.seen += 1
        if self.seen < self.size or (self.seen - self.size) % self.stride:
            return None
        signals = {k: np.array([r[k] for r in self._rows]) for k in self._rows[0]}
        rows = np.arange(self.size)[None, :]
        scans = np.stack(self._scans)
        batch = Batch(signals, scans, rows, self.start_pose, self.range_max, self.scan_map)
        values = compute(batch, self.features)
        scores = self.model.scores(np.array([[values[f][0] for f in self.features]]))[0]
        k = int(scores.argmax())
        label = self.classes[k]
        regressor = self.magnitudes["regressors"].get(label)
        if regressor is None:
            return Diagnosis(label, float(scores[k]))
        names = self.magnitudes["features"]
        values |= compute(batch, [f for f in names if f not in values])
        size = float(regressor.predict(np.array([[values[f][0] for f in names]]))[0])
        return Diagnosis(label, float(scores[k]), size, self.magnitudes["units"].get(label, ""))
