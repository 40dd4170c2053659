"""The features table's contract (``data/features/windows.parquet``): one row per window.

Columns: the window's metadata (``META``), then one float64 column per feature of the pool.
Key-value metadata: the window settings it was cut with, the runs it was cut from (each run's
``RunMetadata.record()``, fault episodes included, so training and reports need nothing else)
and the provenance of the extraction. Written and read only here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from fdd.atomic import atomic_path
from fdd.errors import DataContractError

TABLE_VERSION = "1"
META = {  # name -> Arrow type, in column order
    "run_id": pa.string(),
    "scenario": pa.string(),
    "label": pa.string(),
    "t_start": pa.float64(),  # s, first sample of the window
    "t_end": pa.float64(),  # s, last sample
    "fault_fraction": pa.float64(),  # share of the window's samples with a fault active
    "window_start": pa.int64(),  # row of the run where the window starts
}


@dataclass(frozen=True)
class FeatureTable:
    """A features table read back: its rows, the window settings, the runs it covers."""

    frame: pd.DataFrame
    window: dict  # size, stride, policy
    runs: dict[str, dict]  # run_id -> RunMetadata.record()
    provenance: dict[str, str]

    @property
    def features(self) -> list[str]:
        return [c for c in self.frame.columns if c not in META]


def write_table(
    path: Path,
    columns: dict,
    *,
    window: dict,
    runs: dict[str, dict],
    provenance: dict[str, str],
) -> pa.Table:
    """Write the table atomically; ``columns`` holds ``META`` then the features, by name."""
    missing = [m for m in META if m not in columns]
    if missing:
        raise ValueError(f"features table without its metadata columns {missing}")
    arrays = {n: pa.array(v, type=META.get(n, pa.float64())) for n, v in columns.items()}
    meta = {
        "fdd.table_version": TABLE_VERSION,
        "fdd.window": json.dumps(window, sort_keys=True),
        "fdd.runs": json.dumps(runs, sort_keys=True),
        "fdd.provenance": json.dumps(provenance, sort_keys=True),
    }
    table = pa.table(arrays).replace_schema_metadata(meta)
    with atomic_path(Path(path)) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    return table


def read_header(path: Path) -> tuple[dict, dict[str, dict], list[str]]:
    """The window settings, the runs and the column names, from the file footer alone."""
    try:
        schema = pq.read_schema(path)
    except (OSError, pa.ArrowException) as exc:
        raise DataContractError(f"{path}: not a readable features table ({exc})") from None
    version = (schema.metadata or {}).get(b"fdd.table_version", b"").decode()
    if version != TABLE_VERSION:
        found = f"version {version}" if version else "no fdd table version"
        raise DataContractError(
            f"{path}: not a features table of this fdd ({found}; this fdd writes version "
            f"{TABLE_VERSION})"
        )
    meta = schema.metadata
    return (
        json.loads(meta[b"fdd.window"]),
        json.loads(meta[b"fdd.runs"]),
        list(schema.names),
    )


def written_by_fdd(path: Path) -> bool:
    """Whether ``path`` is a Parquet file with fdd metadata (a features table of any version)."""
    try:
        meta = pq.read_schema(path).metadata or {}
    except (OSError, pa.ArrowException):
        return False
    return any(k.startswith(b"fdd.") for k in meta)


def read_table(path: Path) -> FeatureTable:
    """A features table written by ``write_table``; a clear error otherwise."""
    window, runs, _ = read_header(path)
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise DataContractError(f"{path}: corrupt features table ({exc})") from None
    provenance = json.loads(table.schema.metadata[b"fdd.provenance"])
    return FeatureTable(table.to_pandas(), window, runs, provenance)
