"""A dataset's card: ``croissant.json`` (MLCommons Croissant 1.1, written and checked through
``mlcroissant``) and a datasheet ``README.md`` (the questions of Gebru et al., "Datasheets for
Datasets"), written beside the runs by ``fdd info DIR --card``.

The Croissant file describes what a loader needs: the run index, the run files and (when it
sits beside the runs, as ``fdd features`` writes it) the features table, each a record set
whose fields carry the schema's type, unit, frame and role (``schema.COLUMNS``) or the
feature's formula (the feature registry); the distribution lists every file with its SHA-256.
Provenance (profiles, seeds, config hashes, fdd's version and commit, schema version) comes
from the runs' own metadata, so the card says what produced these files, not what the
current checkout would produce.
"""

from __future__ import annotations

import hashlib
import json
from datetime import UTC, datetime
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from fdd.atomic import atomic_path, write_text
from fdd.config.card import load_card_config
from fdd.dataset.info import finished_runs, profiles, summarize, total
from fdd.dataset.schema import COLUMNS, ROLES, SCHEMA_VERSION
from fdd.dataset.store import read_metadata, run_path
from fdd.errors import DataContractError

INDEX = "runs.parquet"
RUNS_GLOB = "scenario=*/*.parquet"
FEATURES = Path("..") / "features" / "windows.parquet"  # where fdd features writes the table
CARD, DATASHEET = "croissant.json", "README.md"
_PARQUET = "application/x-parquet"


def write_card(data: Path, *, license: str | None = None) -> tuple[Path, Path]:
    """Write ``croissant.json`` and ``README.md`` into the dataset folder ``data``; return
    both paths. The Croissant file is validated by mlcroissant before it is kept."""
    import mlcroissant as mlc

    license = license or load_card_config().license
    data = Path(data)
    runs = finished_runs(data)
    if not runs:
        raise DataContractError(f"{data}: no finished runs to describe")
    if not (data / INDEX).is_file():
        raise DataContractError(f"{data}: no run index ({INDEX}); fdd simulate writes one")
    metas = [read_metadata(run_path(data, r["scenario"], r["run_id"])) for r in runs]
    features = data / FEATURES
    prov = _provenance(metas)
    files = [
        mlc.FileObject(
            id="run-index",
            name="run-index",
            content_url=INDEX,
            encoding_formats=[_PARQUET],
            sha256=_sha256(data / INDEX),
            description="one row per run: id, scenario, class, profile, "
            "seed, duration, rows, status, config hash, path",
        )
    ]
    files.append(
        mlc.FileSet(
            id="run-files",
            name="run-files",
            includes=[RUNS_GLOB],
            encoding_formats=[_PARQUET],
            description="one Parquet file per run, 10 Hz rows (docs/dataset.md); "
            "each file's metadata holds its configs and provenance",
        )
    )
    sets = [
        _record_set(mlc, "runs", "run-index", "file_object", data / INDEX, _INDEX_TEXTS),
        _record_set(
            mlc,
            "samples",
            "run-files",
            "file_set",
            run_path(data, runs[0]["scenario"], runs[0]["run_id"]),
            _COLUMNS,
        ),
    ]
    if features.is_file():
        files.append(
            mlc.FileObject(
                id="features-table",
                name="features-table",
                content_url=str(FEATURES),
                encoding_formats=[_PARQUET],
                sha256=_sha256(features),
                description="the sliding windows' features (fdd features)",
            )
        )
        sets.append(
            _record_set(mlc, "windows", "features-table", "file_object", features, _feature_texts())
        )
    summary = total(summarize(data))
    name = dataset_name(data)
    written = max(run_path(data, r["scenario"], r["run_id"]).stat().st_mtime for r in runs)
    metadata = mlc.Metadata(
        name=name,
        cite_as=f"{name}: a simulated fault-diagnosis dataset made by fdd {prov['fdd_version']}",
        date_published=datetime.fromtimestamp(written, UTC).replace(microsecond=0),
        description=(
            f"{len(runs)} simulated runs of a Hello Robot Stretch base in MuJoCo "
            f"({summary.sim_hours:.2f} h, {summary.samples:,} samples at 10 Hz), profile "
            f"{', '.join(profiles(data))}, with injected LiDAR and odometry faults, labelled "
            "per sample, for fault detection and diagnosis. Made by fdd."
        ),
        license=[license],
        version=prov["fdd_version"],
        creators=[mlc.Organization(name="fdd")],
        keywords=[
            "robotics",
            "fault detection",
            "fault diagnosis",
            "LiDAR",
            "odometry",
            "simulation",
            "MuJoCo",
            "Stretch",
        ],
        data_collection=_collection_text(prov),
        data_limitations=[_LIMITATIONS],
        data_use_cases=[_USES],
        distribution=files,
        record_sets=sets,
    )
    card = data / CARD
    with atomic_path(card) as tmp:
        Path(tmp).write_text(json.dumps(metadata.to_json(), indent=2, default=str) + "\n")
        try:  # beside the files it names, so that their paths resolve
            mlc.Dataset(jsonld=tmp)
        except (mlc.ValidationError, mlc.GenerationError) as exc:
            raise DataContractError(f"{card}: not a valid Croissant card ({exc})") from None
    return card, write_text(data / DATASHEET, datasheet(data, metas, prov, license))


def dataset_name(data: Path) -> str:
    """A dataset's name: its folder's, or its parent's for fdd's ``<name>/raw`` layout."""
    folder = Path(data).resolve()
    return folder.parent.name if folder.name == "raw" else folder.name


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


_COLUMNS = {
    c.name: f"{c.description} [{c.unit or 'no unit'}{', frame ' + c.frame if c.frame else ''}; "
    f"role {c.role}: {ROLES[c.role]}]"
    for c in COLUMNS
}


_INDEX_TEXTS = {
    "drawn": "a randomised profile's draw as JSON: sim-config parameter path -> the value the "
    "run drew (a factor for a scale range); null for a run of a fixed world",
}


def _feature_texts() -> dict[str, str]:
    from fdd.features.pool import pool

    return {name: f"{f.formula} (family {f.family})" for name, f in pool().items()}


def _record_set(mlc, name: str, source: str, kind: str, example: Path, texts: dict[str, str]):
    """A record set of every column of the Parquet file ``example`` (one of ``source``)."""
    fields = []
    for col in pq.read_schema(example):
        dtype, array = _data_type(mlc, col.type)
        fields.append(
            mlc.Field(
                id=f"{name}/{col.name}",
                name=col.name,
                description=texts.get(col.name, col.name),
                data_types=[dtype],
                is_array=array or None,
                array_shape="-1" if array else None,
                source=mlc.Source(**{kind: source}, extract=mlc.Extract(column=col.name)),
            )
        )
    return mlc.RecordSet(id=name, name=name, fields=fields)


def _data_type(mlc, t: pa.DataType):
    """Croissant's type of an Arrow column, and whether each value is an array."""
    if pa.types.is_list(t) or pa.types.is_fixed_size_list(t):
        return _data_type(mlc, t.value_type)[0], True
    if pa.types.is_dictionary(t):
        return _data_type(mlc, t.value_type)
    if pa.types.is_boolean(t):
        return mlc.DataType.BOOL, False
    if pa.types.is_integer(t):
        return (mlc.DataType.INT32 if t.bit_width <= 32 else mlc.DataType.INT64), False
    if pa.types.is_floating(t):
        return (mlc.DataType.FLOAT32 if t.bit_width == 32 else mlc.DataType.FLOAT64), False
    return mlc.DataType.TEXT, False


def _provenance(metas) -> dict:
    def one(key: str) -> list[str]:
        return sorted({str(m.provenance.get(key, "")) for m in metas} - {""})

    return {
        "fdd_version": ", ".join(one("fdd_version")) or "unknown",
        "git_commit": one("git_commit"),
        "mujoco_version": one("mujoco_version"),
        "schema_version": sorted({m.schema_version for m in metas}),
        "profiles": sorted({m.profile for m in metas}),
        "scenarios": sorted({m.scenario for m in metas}),
        "classes": sorted({m.cls for m in metas}),
        "seeds": {m.run_id: m.seed for m in metas},
        "config_hashes": sorted({m.config_hash for m in metas}),
    }


def _collection_text(prov: dict) -> str:
    return (
        "Simulated, not recorded: each run is fdd's closed loop (MuJoCo physics, a 2,000-beam "
        "LiDAR cast by ray casting and logged at 350 beams, wheel odometry, an IMU, a particle "
        "filter and a waypoint navigator) with its faults injected by a seeded schedule. "
        f"Profiles {', '.join(prov['profiles'])}; fdd {prov['fdd_version']} at commit(s) "
        f"{', '.join(c[:12] for c in prov['git_commit']) or 'unknown'}; MuJoCo "
        f"{', '.join(prov['mujoco_version'])}; run schema {', '.join(prov['schema_version'])} "
        f"(this fdd writes {SCHEMA_VERSION}); {len(prov['seeds'])} runs, each with its own "
        "seed (listed in the datasheet and in the run index) and config hash."
    )


_LIMITATIONS = (
    "A simulator's world: a flat floor, rigid walls and obstacles of one map, sensor models "
    "that are sourced or marked as assumptions (docs/realism.md), faults injected by the "
    "paper's equations or physical models; no real robot's data. A diagnoser trained here "
    "must be checked on a robot before it is trusted."
)
_USES = (
    "Training and evaluating fault detection and diagnosis for a mobile base's LiDAR and "
    "odometry, with evaluation grouped by run (windows of one run must not reach both train "
    "and test)."
)


def datasheet(data: Path, metas, prov: dict, license: str) -> str:
    """The datasheet: motivation, composition, collection, labels, uses and known gaps."""
    rows = summarize(data)
    table = "\n".join(
        f"| {r.cls} | {r.scenario} | {r.runs} | {r.samples:,} | {r.sim_hours:.2f} |" for r in rows
    )
    seeds = "\n".join(f"| {run} | {seed} |" for run, seed in sorted(prov["seeds"].items()))
    return f"""# Datasheet: {dataset_name(data)}

Written by `fdd info {data} --card` beside `croissant.json` (MLCommons Croissant: the
files, their SHA-256 and every column's type, unit and meaning, for loaders).

## Motivation

Labelled data for fault detection and diagnosis in mobile robots: a Hello Robot Stretch base
driving a room, with LiDAR and odometry faults injected on a schedule, so that diagnosers can
be trained and scored on runs they never saw, faster than real-time ROS/Gazebo runs allow.

## Composition

{len(metas)} runs of {len(prov["classes"])} classes ({", ".join(prov["classes"])}); one
Parquet file per run under `scenario=<name>/`, one row per LiDAR scan at 10 Hz, columns in
docs/dataset.md (scan, published odometry and TF, AMCL, IMU, commands, wheels, ground truth,
labels). `runs.parquet` indexes them.

| class | scenario | runs | samples | simulated hours |
|---|---|---|---|---|
{table}

## Collection process

{_collection_text(prov)}

Seeds per run:

| run | seed |
|---|---|
{seeds}

## Labels

Each sample carries the class of the first-listed fault active at it (`label`), every active
fault (`labels`), whether one is active and its magnitude: the injector's schedule, exact by
construction, not annotated by people. Columns of role `truth`, `label` and `nav` are the
simulator's knowledge and must never be features (docs/dataset.md, roles).

## Intended uses

{_USES}

## Known gaps

{_LIMITATIONS}

## License

{license}
"""
