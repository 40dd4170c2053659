"""``fdd diagnose``: a run (a run file or a bag) streamed through a trained Diagnoser, window
by window as on the robot, with the alarms its decision layer raises and, where the run has
labels, both compared with them.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from fdd.config.topics import TopicConfig
from fdd.dataset.schema import SIGNALS, RunMetadata
from fdd.dataset.store import read_metadata, read_run
from fdd.errors import DataContractError
from fdd.faults.catalog import NORMAL
from fdd.features.extract import scan_map_of
from fdd.learn.alarms import Alarm
from fdd.learn.diagnose import Diagnoser
from fdd.ros.from_bag import bag_paths, is_bag, read_bag


def sources(path: Path) -> list[Path]:
    """The runs under ``path``: a run file, a bag, or a folder searched for bags and for run
    files of datasets (``scenario=*/<run>.parquet``)."""
    path = Path(path)
    if not path.exists():
        raise DataContractError(f"{path}: no such run file, bag or folder")
    if is_bag(path):
        return [bag_paths(path)[0]]
    if path.is_file():
        if path.suffix != ".parquet":
            raise DataContractError(f"{path}: not a run file (.parquet) or a bag")
        return [path]
    bags = sorted(p.parent for p in path.rglob("metadata.yaml"))
    files = sorted(p for p in path.rglob("scenario=*/*.parquet") if not p.name.startswith("."))
    found = bags + sorted(path.rglob("*.bag")) + files
    if not found:
        raise DataContractError(f"{path}: no run files or bags in this folder")
    return found


def load_run(
    path: Path, *, topics: TopicConfig | None = None, profile: str | None = None
) -> tuple[dict[str, np.ndarray], RunMetadata]:
    """A run's columns and metadata, from a run file or a bag (``fdd.ros.from_bag``)."""
    if path.suffix == ".parquet":
        table = read_run(path)
        meta = read_metadata(path)
        return {name: _numpy(table.column(name)) for name in table.column_names}, meta
    return read_bag(path, topics=topics, profile=profile)


def _numpy(col: pa.ChunkedArray) -> np.ndarray:
    if pa.types.is_fixed_size_list(col.type):
        flat = col.combine_chunks().flatten().to_numpy(zero_copy_only=False)
        return flat.reshape(len(col), -1)
    if pa.types.is_list(col.type):
        return np.array([tuple(v) for v in col.to_pylist()], dtype=object)
    if col.null_count and (pa.types.is_integer(col.type) or pa.types.is_boolean(col.type)):
        return col.cast(pa.float64()).to_numpy(zero_copy_only=False)
    return col.to_numpy(zero_copy_only=False)


BLOCK_WINDOWS = 20  # windows a block of samples completes: the progress bar's step
COLUMNS = ("t_start", "t_end", "predicted", "probability", "magnitude", "unit", "alarm", "p_fault")


def diagnose_columns(
    diagnoser: Diagnoser,
    cols: dict[str, np.ndarray],
    on_window: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """Every window's verdict, fed in blocks (the same verdicts as one sample at a time):
    t_start, t_end (s), predicted, probability, magnitude and unit, then the decision layer's
    active alarm (Normal when none) and P(fault); with the label at the window's last sample
    when the run has labels. ``on_window(done, total)`` reports progress."""
    n = len(cols["t"])
    size, stride = diagnoser.size, diagnoser.stride
    total = 0 if n < size else (n - size) // stride + 1
    modes = cols["nav_state"] if "nav_state" in cols else np.full(n, None, dtype=object)
    absent = np.full(n, np.nan)  # an input the source lacks
    inputs = {name: cols.get(name, absent) for name in SIGNALS} | {"ranges": cols["ranges"]}
    rows, t = [], cols["t"]
    step = BLOCK_WINDOWS * stride
    for a in range(0, n, step):
        block = {name: v[a : a + step] for name, v in inputs.items()}
        block["nav_state"] = modes[a : a + step]
        for verdict in diagnoser.push_many(block):
            end = size - 1 + len(rows) * stride
            rows.append(
                {
                    "t_start": float(t[end - size + 1]),
                    "t_end": float(t[end]),
                    "predicted": verdict.cls,
                    "probability": verdict.probability,
                    "magnitude": np.nan if verdict.magnitude is None else verdict.magnitude,
                    "unit": verdict.unit,
                    "alarm": verdict.alarm or NORMAL,
                    "p_fault": verdict.fault_probability,
                }
            )
        if on_window is not None:
            on_window(len(rows), total)
    frame = pd.DataFrame(rows, columns=[*COLUMNS])
    labels = cols.get("label")
    if labels is not None and len(frame) and labels[0] is not None:
        ends = np.searchsorted(cols["t"], frame["t_end"].to_numpy())
        frame["label"] = np.asarray(labels, dtype=object)[ends]
    return frame


def load_diagnoser(exp_dir: Path, meta: RunMetadata, model: str) -> Diagnoser:
    """The experiment's ``model`` ready for this run: its map, odom origin and range limit."""
    return Diagnoser.load(
        exp_dir,
        start_pose=meta.start_pose,
        range_max=meta.range_max,
        scan_map=scan_map_of(meta),
        model=model,
        missing=tuple(meta.missing),
    )


def alarm_records(alarms: list[Alarm]) -> list[dict]:
    """The alarms as ``fdd diagnose`` writes them: class, raised and cleared (s; None while
    active at the run's end), peak probability and the median estimated size."""
    return [
        {
            "class": a.cls,
            "raised_s": a.raised_at,
            "cleared_s": a.cleared_at,
            "peak_probability": a.probability,
            "magnitude": a.size,
            "unit": a.unit,
        }
        for a in alarms
    ]


def agreement(frame: pd.DataFrame, cols: dict[str, np.ndarray], alarms: list[dict]) -> dict | None:
    """With labels: the share of windows whose verdict is the label at their end, per label,
    and how many labelled fault episodes (ON phases) an alarm of their class overlaps."""
    if "label" not in frame or frame.empty:
        return None
    hit = frame["predicted"] == frame["label"]
    per_class = {str(k): float(v) for k, v in hit.groupby(frame["label"]).mean().items()}
    truth = _labelled_episodes(cols)
    end, span = float(cols["t"][-1]), _window_s(frame)
    caught = sum(
        any(e["class"] == cls and e["raised_s"] <= b + span
            and (e["cleared_s"] if e["cleared_s"] is not None else end) >= a for e in alarms)
        for cls, a, b in truth
    )  # fmt: skip
    return {
        "windows": len(frame),
        "accuracy": float(hit.mean()),
        "per_class": per_class,
        "fault_episodes": len(truth),
        "episodes_found": int(caught),
    }


def _window_s(frame: pd.DataFrame) -> float:
    """A window's span (s), from its first sample to its last."""
    return float((frame["t_end"] - frame["t_start"]).median())


def _labelled_episodes(cols: dict[str, np.ndarray]) -> list[tuple[str, float, float]]:
    labels = np.asarray(cols["label"], dtype=object)
    t = cols["t"]
    breaks = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    return [
        (str(labels[a]), float(t[a]), float(t[b - 1]))
        for a, b in zip(np.r_[0, breaks], np.r_[breaks, len(labels)], strict=True)
        if labels[a] != NORMAL
    ]


def diagnosed_bag(
    source: Path,
    out: Path,
    frame: pd.DataFrame,
    alarms: list[dict],
    cols: dict[str, np.ndarray],
    topics: TopicConfig,
) -> Path:
    """The bag ``out``: the rosbag2 ``source`` (a run file is exported to one first) with the
    windows' alarms on /diagnostics (``fdd.ros.diagnostics``)."""
    import shutil
    import tempfile

    from fdd.ros.diagnostics import write_diagnosed
    from fdd.ros.to_bag import export_run

    source = Path(source)
    if source.suffix == ".bag":
        raise DataContractError(
            f"{source}: a ROS 1 bag; --bag-out writes rosbag2 bags from rosbag2 sources or "
            "run files (convert it with `rosbags-convert`)"
        )
    if source.suffix != ".parquet":
        return write_diagnosed(source, out, frame, alarms, float(cols["t"][0]), topics)
    scratch = Path(tempfile.mkdtemp(prefix=".fdd-export-"))
    try:
        bag = export_run(source, scratch, topics=topics)
        return write_diagnosed(bag, out, frame, alarms, float(cols["t"][0]), topics)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
