"""Features read only what a deployed robot has: perturbing every column outside the inputs
(``fdd.dataset.schema.SIGNALS``, the scan and the navigator's mode) leaves every feature of the
pool unchanged, bit for bit."""

from __future__ import annotations

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from fdd.config.features import load_features_config
from fdd.dataset.schema import COLUMNS, SIGNALS
from fdd.features.extract import run_windows
from fdd.features.pool import pool

# the whitelist, as docs/features.md states it
INPUTS = {*SIGNALS, "ranges", "range_code", "nav_state"}
NOT_INPUTS = [c.name for c in COLUMNS if c.name not in INPUTS]


def _perturbed(column: pa.ChunkedArray, rng: np.random.Generator) -> pa.Array:
    """Another value of the column's own type in every row."""
    t = column.type
    n = len(column)
    if pa.types.is_dictionary(t):
        values = np.array(column.to_pylist(), dtype=object)
        other = np.where(values == values[0], "Normal" if values[0] != "Normal" else "G_Noise",
                         values[0])  # fmt: skip
        return pa.array(other.tolist()).dictionary_encode().cast(t)
    if pa.types.is_list(t):
        return pa.array([["Beam_Loss"]] * n).cast(t)
    if pa.types.is_boolean(t):
        return pa.array(~column.to_numpy(zero_copy_only=False))
    if pa.types.is_integer(t):
        return pa.array(rng.integers(0, 1000, n)).cast(t)
    return pa.array(rng.normal(0.0, 5.0, n)).cast(t)


def test_columns_outside_the_inputs_change_no_feature(demo_raw, tmp_path):
    window = load_features_config().window.model_copy(update={"policy": "last"})
    rng = np.random.default_rng(0)
    for path in sorted(demo_raw.glob("scenario=*/*.parquet"))[::4]:
        table = pq.read_table(path)
        changed = table
        for name in NOT_INPUTS:
            i = changed.schema.get_field_index(name)
            changed = changed.set_column(i, changed.schema.field(i), _perturbed(table[name], rng))
        assert changed.schema.metadata == table.schema.metadata
        out = tmp_path / path.parent.name / path.name
        out.parent.mkdir(exist_ok=True)
        pq.write_table(changed, out)
        a, _ = run_windows(path, window)
        b, _ = run_windows(out, window)
        assert len(a["window_start"]) > 0
        for name in pool():
            assert np.array_equal(a[name], b[name]), f"{name} reads a column it must not"


def test_the_guard_sees_a_feature_that_reads_ground_truth(demo_raw, tmp_path, monkeypatch):
    """The guard itself: a feature reading gt_x is caught."""
    import fdd.features.extract as extract

    real = extract.signals_of

    def leaky(table):
        cols = real(table)
        cols["tf_x"] = table.column("gt_x").to_numpy()  # as if a feature read ground truth
        return cols

    monkeypatch.setattr(extract, "signals_of", leaky)
    monkeypatch.setattr(extract, "READ", (*extract.READ, "gt_x"))  # reading it, too
    path = sorted(demo_raw.glob("scenario=*/*.parquet"))[0]
    table = pq.read_table(path)
    i = table.schema.get_field_index("gt_x")
    changed = table.set_column(
        i, table.schema.field(i), _perturbed(table["gt_x"], np.random.default_rng(1))
    )
    out = tmp_path / path.name
    pq.write_table(changed, out)
    window = load_features_config().window.model_copy(update={"policy": "last"})
    a, _ = run_windows(path, window)
    b, _ = run_windows(out, window)
    assert any(not np.array_equal(a[n], b[n]) for n in pool())
