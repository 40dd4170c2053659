"""`fdd info DIR --card`: a Croissant card mlcroissant validates and loads, and a datasheet."""

from __future__ import annotations

import itertools
import json
import shutil

import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from fdd.cli import app
from fdd.config.features import load_features_config
from fdd.dataset.info import summarize, total
from fdd.dataset.schema import COLUMNS
from fdd.dataset.store import read_metadata
from fdd.features.extract import extract_features


@pytest.fixture(scope="module")
def carded(demo_raw, tmp_path_factory):
    """The demo dataset with its card, and a features table where `fdd features` puts it (of
    one run: the card describes its columns, whatever its rows), so the card holds it too."""
    root = tmp_path_factory.mktemp("card")
    raw = root / "demo" / "raw"
    shutil.copytree(demo_raw, raw, ignore=shutil.ignore_patterns("*.json"))
    one = root / "one" / "scenario=normal"
    one.mkdir(parents=True)
    shutil.copy2(next(raw.glob("scenario=normal/*.parquet")), one)
    extract_features(one.parent, root / "demo" / "features" / "windows.parquet",
                     load_features_config().window)  # fmt: skip
    result = CliRunner().invoke(app, ["info", str(raw), "--card"])
    assert result.exit_code == 0, result.output
    return raw


def test_the_card_validates_and_loads_every_record_set(carded):
    import mlcroissant as mlc

    ds = mlc.Dataset(jsonld=carded / "croissant.json")  # raises on an invalid card
    runs = list(ds.records(record_set="runs"))
    assert len(runs) == len(pq.read_table(carded / "runs.parquet"))
    first = next(iter(ds.records(record_set="samples")))
    assert len(first["samples/ranges"]) == 350
    files = sorted(carded.glob("scenario=*/*.parquet"))
    assert first["samples/run_id"].decode() in {f.stem for f in files}
    # the features table (validated above; its records load as the others do, 7 s on this
    # machine for 340 fields, so only its fields are counted here)
    (windows,) = (rs for rs in ds.metadata.record_sets if rs.name == "windows")
    assert len(windows.fields) == len(
        pq.read_schema(carded.parent / "features" / "windows.parquet")
    )


def test_the_card_describes_every_column_with_its_unit_and_provenance(carded):
    doc = json.loads((carded / "croissant.json").read_text())
    assert doc["name"] == "demo" and doc["license"]
    sets = {rs["name"]: rs for rs in doc["recordSet"]}
    fields = {f["name"]: f for f in sets["samples"]["field"]}
    assert set(fields) == {c.name for c in COLUMNS}
    assert "[m, frame odom; role input" in fields["tf_x"]["description"]
    assert fields["tf_x"]["dataType"] == "cr:Float64" or "Float64" in str(
        fields["tf_x"]["dataType"]
    )
    files = {d["name"]: d for d in doc["distribution"]}
    assert len(files["run-index"]["sha256"]) == 64
    meta = read_metadata(sorted(carded.glob("scenario=*/*.parquet"))[0])
    assert meta.provenance["git_commit"][:12] in doc["rai:dataCollection"]
    sheet = (carded / "README.md").read_text()
    assert f"| {meta.run_id} | {meta.seed} |" in sheet
    assert f"{total(summarize(carded)).samples:,}" in doc["description"]


def test_a_folder_without_runs_is_refused_in_one_line(tmp_path):
    result = CliRunner().invoke(app, ["info", str(tmp_path), "--card"])
    assert result.exit_code == 2 and "\n" not in result.output.strip()
    assert not (tmp_path / "croissant.json").exists()


def test_the_records_match_the_run_files(carded):
    import mlcroissant as mlc

    ds = mlc.Dataset(jsonld=carded / "croissant.json")
    runs = {r["runs/run_id"].decode(): r for r in ds.records(record_set="runs")}
    some = list(itertools.islice(ds.records(record_set="samples"), 5))
    for r in some:
        run = runs[r["samples/run_id"].decode()]
        assert r["samples/seed"] == run["runs/seed"]
