"""An experiment folder written by ``fdd train``, read back for reporting."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import pandas as pd

from fdd.errors import DataContractError

REQUIRED = ("metrics.json", "config.json", "versions.json", "dataset.json", "predictions.parquet")


@dataclass(frozen=True)
class Experiment:
    path: Path
    metrics: dict
    config: dict
    versions: dict
    dataset: dict

    @property
    def name(self) -> str:
        return self.path.name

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

    @cached_property
    def predictions(self) -> pd.DataFrame:
        return pd.read_parquet(self.path / "predictions.parquet")

    def test_predictions(self, model: str) -> pd.DataFrame:
        p = self.predictions
        return p[(p["model"] == model) & (p["split"] == "test")].reset_index(drop=True)

    @property
    def has_shap(self) -> bool:
        """Whether this experiment's XGBoost model was explained (train removes the values
        when an --exp is retrained without XGBoost)."""
        from fdd.learn.explain import VALUES_FILE

        return "xgboost" in self.models and (self.path / VALUES_FILE).exists()

    def offset_cm(self) -> float | None:
        """The radial offset (cm) of the experiment's only offset scenario, if it has one."""
        from fdd.config import load_scenario, scenario_names

        known = set(scenario_names())
        offsets = set()
        for s in {r["scenario"] for r in self.dataset["runs"]} & known:
            for f in load_scenario(s).faults:
                if f.type == "radial_offset" and isinstance(f.offset, float):
                    offsets.add(round(f.offset * 100.0, 2))
        return offsets.pop() if len(offsets) == 1 else None


def load(path: Path) -> Experiment:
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
    for name in ("metrics", "config", "versions", "dataset"):
        try:
            parts[name] = json.loads((path / f"{name}.json").read_text())
        except json.JSONDecodeError as exc:
            raise DataContractError(f"{path / (name + '.json')}: not valid JSON ({exc})") from None
    return Experiment(path, **parts)


def latest(artifacts: Path) -> Path:
    """The most recently trained experiment in ``artifacts``."""
    found = [p.parent for p in Path(artifacts).glob("*/metrics.json")]
    if not found:
        raise DataContractError(f"{artifacts}: no experiment here; run `fdd train` first")
    return max(found, key=lambda p: (p / "metrics.json").stat().st_mtime)
