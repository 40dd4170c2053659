"""Run files on disk: atomic writes, validated reads, and the run index.

Layout: ``<out>/scenario=<name>/<run_id>.parquet``, one file per run, and
``<out>/runs.parquet``, the index of every run attempted (finished or failed). A file only
ever appears by an atomic rename of a complete one, so a reader never sees a partial run.
"""

from __future__ import annotations

import io
import math
import time
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from fdd.atomic import atomic_path
from fdd.dataset.schema import COMPRESSION, RunMetadata, upgrade
from fdd.errors import DataContractError

INDEX_NAME = "runs.parquet"
INDEX_SCHEMA = pa.schema(
    [
        ("run_id", pa.string()),
        ("scenario", pa.string()),
        ("class", pa.string()),
        ("profile", pa.string()),  # the simulation profile (configs/profiles)
        ("index", pa.int32()),
        ("seed", pa.int64()),
        ("duration_s", pa.float64()),
        ("rows", pa.int64()),
        ("contact_rows", pa.int64()),  # scans in contact with a wall or obstacle
        ("status", pa.string()),  # ok | failed
        ("end_reason", pa.string()),
        ("wall_time_s", pa.float64()),
        ("error", pa.string()),
        ("config_hash", pa.string()),
        ("path", pa.string()),
        ("drawn", pa.string()),  # a randomised profile's draw as JSON (path -> value), else null
    ]
)


def run_path(out: Path, scenario: str, run_id: str) -> Path:
    return Path(out) / f"scenario={scenario}" / f"{run_id}.parquet"


def parquet_bytes(table: pa.Table) -> bytes:
    """A table as Parquet file bytes (zstd), ready to be written atomically elsewhere.

    Only string columns are dictionary-encoded; floats use byte-stream-split, which zstd
    compresses better (a run file shrinks by a third).
    """
    strings, floats = [], []
    for f in table.schema:
        t = (
            f.type.value_type
            if pa.types.is_list(f.type) or pa.types.is_fixed_size_list(f.type)
            else f.type
        )
        if pa.types.is_dictionary(t) or pa.types.is_string(t):
            strings.append(f.name)
        elif pa.types.is_floating(t):
            floats.append(f.name)
    sink = io.BytesIO()
    pq.write_table(
        table,
        sink,
        compression=COMPRESSION,
        use_dictionary=strings,
        use_byte_stream_split=floats,
    )
    return sink.getvalue()


def run_files(out: Path) -> list[Path]:
    """A dataset's run files in name order (no hidden partial file); a DataContractError
    when it has none."""
    files = sorted(p for p in Path(out).glob("scenario=*/*.parquet") if not p.name.startswith("."))
    if not files:
        raise DataContractError(f"{out}: no run files (scenario=*/*.parquet); run fdd simulate")
    return files


def write_bytes(path: Path, data: bytes) -> None:
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def read_metadata(path: Path) -> RunMetadata:
    """The typed metadata of a run file, from its footer alone (no rows are read)."""
    try:
        meta = pq.read_schema(path).metadata
    except (OSError, pa.ArrowException) as exc:
        raise DataContractError(f"{path}: not a readable Parquet run file ({exc})") from None
    return RunMetadata.from_parquet(meta, str(path))


def read_run(path: Path, columns: list[str] | None = None) -> pa.Table:
    """One run's table, checked: readable, of this schema version, all rows present. With
    ``columns``, only those (in that order), so a reader that needs a few of a run's columns
    does not decode the rest (the range codes are as large as the ranges)."""
    meta = read_metadata(path)
    try:
        if columns is None:
            table = pq.read_table(path)
        else:  # the ranges too: an older version's range codes are made from them
            stored = pq.read_schema(path).names
            table = pq.read_table(path, columns=[c for c in stored if c in {*columns, "ranges"}])
    except (OSError, pa.ArrowException) as exc:
        raise DataContractError(f"{path}: corrupt or truncated run file ({exc})") from None
    if table.num_rows != meta.rows:
        raise DataContractError(f"{path}: {table.num_rows} rows, metadata says {meta.rows}")
    table = upgrade(table, meta)
    if columns is None:
        return table
    missing = [c for c in columns if c not in table.column_names]
    if missing:
        raise DataContractError(f"{path}: no column {', '.join(missing)} in this run file")
    return table.select(columns)


def clean_partials(out: Path) -> int:
    """Remove temporary files that an interrupted write left behind; return how many."""
    stale = list(Path(out).glob("**/.*.tmp*"))
    for p in stale:
        p.unlink(missing_ok=True)
    return len(stale)


class RunIndex:
    """``runs.parquet``: one row per run, rewritten atomically.

    Rewritten at most every ``FLUSH_S`` seconds while a batch records its runs (a rewrite
    per run costs O(runs) each, 9 ms at 7,000 runs) and by ``flush`` at the end. Nothing is
    lost if a batch dies between two writes: its run files are the record, and a resumed
    batch puts the finished runs the index lacks back into it and runs the failed ones again.
    """

    FLUSH_S = 1.0

    def __init__(self, out: Path):
        self.path = Path(out) / INDEX_NAME
        self.rows: dict[str, dict] = {}
        self._dirty, self._written = False, -math.inf
        if self.path.exists():
            try:
                table = pq.read_table(self.path)
            except (OSError, pa.ArrowException) as exc:
                raise DataContractError(f"{self.path}: corrupt run index ({exc})") from None
            self.rows = {r["run_id"]: r for r in table.to_pylist()}

    def record(self, row: dict) -> None:
        self.rows[row["run_id"]] = {name: row.get(name) for name in INDEX_SCHEMA.names}
        self._dirty = True
        if time.monotonic() - self._written >= self.FLUSH_S:
            self.flush()

    def flush(self) -> None:
        """Write the index now if it changed since it was last written."""
        if not self._dirty:
            return
        table = pa.Table.from_pylist(list(self.rows.values()), schema=INDEX_SCHEMA)
        write_bytes(self.path, parquet_bytes(table))
        self._dirty, self._written = False, time.monotonic()
