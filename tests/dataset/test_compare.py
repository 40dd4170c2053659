"""scripts/compare_datasets.py --sizes on a run moved by known amounts: where it departs and by
how much (what scripts/rerecord.py --before reports for an upgrade)."""

import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from fdd.paths import REPO_ROOT
from tests.guards import REFERENCE_RUNS

RUN = "scenario=normal/normal-0000.parquet"


def _write(table: pa.Table, folder, **columns) -> None:
    path = folder / RUN
    path.parent.mkdir(parents=True)
    for name, values in columns.items():
        i = table.schema.get_field_index(name)
        table = table.set_column(i, table.schema.field(i), pa.array(values, table.schema[i].type))
    pq.write_table(table, path)


def test_sizes_say_where_a_run_departs_and_by_how_much(tmp_path):
    table = pq.read_table(REFERENCE_RUNS / "ideal-normal-0000.parquet")
    ranges = table.column("ranges").combine_chunks().values.to_numpy().reshape(table.num_rows, -1)
    moved_x, moved_ranges = table.column("gt_x").to_numpy().copy(), ranges.copy()
    moved_x[100:] += 0.5  # from t = 10 s on
    moved_ranges[120, 3] += 2.0
    _write(table, tmp_path / "a")
    _write(
        table,
        tmp_path / "b",
        gt_x=moved_x,
        ranges=pa.FixedSizeListArray.from_arrays(pa.array(moved_ranges.ravel()), ranges.shape[1]),
    )
    script = REPO_ROOT / "scripts" / "compare_datasets.py"
    cmd = [sys.executable, str(script), str(tmp_path / "a"), str(tmp_path / "b"), "--sizes"]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO_ROOT)
    assert out.returncode == 1 and "columns differ: ranges, gt_x" in out.stdout
    row = next(line for line in out.stdout.splitlines() if line.startswith("normal-0000 |"))
    cells = [c.strip() for c in row.split("|")]
    assert cells[1:3] == ["10.0", "-"]  # departs at 10 s; no wall contact
    np.testing.assert_allclose([float(c) for c in cells[3:6]], [0.5, 0.0, 2.0], rtol=1e-6)
    assert cells[6:] == ["301 -> 301", "0 -> 0", "time_limit -> time_limit"]
