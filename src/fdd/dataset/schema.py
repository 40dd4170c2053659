"""The raw run file's contract (DESIGN section 5), defined once: its columns (names, Arrow
types, units, frames, roles) and its metadata (``RunMetadata``, written and read here only).

Column names are a contract: add columns freely, but renaming or removing one needs a bump of
``SCHEMA_VERSION``. ``docs/dataset.md`` is generated from ``COLUMNS`` (``python -m
fdd.dataset.schema``) and a test keeps the two equal. A column's role says who may read it:
features read only ``input`` columns (what a deployed robot has); ground truth, labels and
the navigator's goals never reach them.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from fdd.errors import DataContractError

SCHEMA_VERSION = "4"  # 2: fault episodes and contact rows; 3: the sim profile and realism
# models; 4: range_code, each beam's REP 117 reason for having no range
READABLE = ("3", SCHEMA_VERSION)  # a version 3 file reads with codes from its ranges (``upgrade``)
COMPRESSION = "zstd"


class SchemaVersionError(DataContractError):
    """A run file written under another schema version."""


_STR = pa.dictionary(pa.int32(), pa.string())
F64, I32, BOOL = pa.float64(), pa.int32(), pa.bool_()

ROLES = {
    "key": "identifies the run; constant in a file",
    "label": "the truth to learn: never a feature input",
    "truth": "simulator ground truth, unavailable on a robot: never a feature input",
    "nav": "the navigator's goals, which identify a run: never a feature input",
    "input": "what a deployed robot has: the only columns features may read",
}
KEY, LABEL, TRUTH, NAV, INPUT = ROLES


@dataclass(frozen=True)
class Column:
    name: str
    type: pa.DataType | None  # None: a fixed-size list of n_logged (``SCAN_TYPES``)
    unit: str
    frame: str
    role: str
    description: str


# fmt: off
COLUMNS: tuple[Column, ...] = (
    Column("t", F64, "s", "", INPUT,
           "simulated time of the scan; rows are 10 Hz, the first at t = 0"),
    Column("run_id", _STR, "", "", KEY,
           "`<scenario>-<index>`, after `fdd simulate --id-prefix` if one was given; unique "
           "in a dataset"),
    Column("scenario", _STR, "", "", KEY, "scenario name (file name in configs/scenarios)"),
    Column("seed", pa.int64(), "", "", KEY,
           "the run's seed: every random draw of the run follows it"),
    Column("label", _STR, "", "", LABEL, "class of the sample; the first-listed active fault wins"),
    Column("labels", pa.list_(_STR), "", "", LABEL, "classes of every fault active at the sample"),
    Column("fault_active", BOOL, "", "", LABEL,
           "a fault is active at the sample (label != Normal)"),
    Column("fault_magnitude", F64, "fault unit", "", LABEL,
           "magnitude of the labelled fault (m, p, %, m/s^2); 0 if Normal"),
    Column("ranges", None, "m", "laser", INPUT,
           "the logged scan: the faulty raw scan at the n_logged beams (another laser's "
           "resampled by angle); r_inf (20 m) where no measurement (range_code says why)"),
    Column("range_code", None, "", "laser", INPUT,
           "per logged beam, why it has no range (fdd.rep117, REP 117): 0 a measurement, "
           "1 nothing within range_max (+inf), 2 closer than range_min (-inf), 3 invalid, "
           "filtered or missing (NaN: the mast's sector, a dropped or lost beam)"),
    Column("gt_x", F64, "m", "map", TRUTH, "ground-truth base_link x from the simulator"),
    Column("gt_y", F64, "m", "map", TRUTH, "ground-truth base_link y"),
    Column("gt_yaw", F64, "rad", "map", TRUTH, "ground-truth base_link yaw, in [-pi, pi)"),
    Column("odom_x", F64, "m", "odom", TRUTH,
           "wheel odometry (encoders at 50 Hz) x; odom = the start pose"),
    Column("odom_y", F64, "m", "odom", TRUTH, "wheel odometry y"),
    Column("odom_yaw", F64, "rad", "odom", TRUTH, "wheel odometry yaw, unwrapped"),
    Column("tf_x", F64, "m", "odom", INPUT,
           "published odom -> base_link x (drifted under ACC_Fault)"),
    Column("tf_y", F64, "m", "odom", INPUT, "published odom -> base_link y"),
    Column("tf_yaw", F64, "rad", "odom", INPUT, "published odom -> base_link yaw, unwrapped"),
    Column("amcl_x", F64, "m", "map", INPUT,
           "last published amcl_pose x (mean of the heaviest cluster)"),
    Column("amcl_y", F64, "m", "map", INPUT, "last published amcl_pose y"),
    Column("amcl_yaw", F64, "rad", "map", INPUT, "last published amcl_pose yaw"),
    Column("amcl_cov_xx", F64, "m^2", "map", INPUT, "whole-set particle covariance, x x"),
    Column("amcl_cov_xy", F64, "m^2", "map", INPUT, "whole-set particle covariance, x y"),
    Column("amcl_cov_yy", F64, "m^2", "map", INPUT, "whole-set particle covariance, y y"),
    Column("amcl_cov_yaw", F64, "rad^2", "map", INPUT,
           "-2 ln of the mean resultant length of particle yaws"),
    Column("amcl_cov_trace", F64, "m^2 + rad^2", "map", INPUT,
           "amcl_cov_xx + amcl_cov_yy + amcl_cov_yaw"),
    Column("map_x", F64, "m", "map", INPUT,
           "pose the navigator drives on: map -> odom composed with the published TF"),
    Column("map_y", F64, "m", "map", INPUT, "see map_x"),
    Column("map_yaw", F64, "rad", "map", INPUT, "see map_x"),
    Column("particle_count", I32, "", "", INPUT,
           "particles in the set (KLD sampling, 500 to 2000)"),
    Column("particle_mean_x", F64, "m", "map", INPUT, "particle mean x"),
    Column("particle_mean_y", F64, "m", "map", INPUT, "particle mean y"),
    Column("particle_mean_yaw", F64, "rad", "map", INPUT, "circular mean of particle yaws"),
    Column("particle_std_x", F64, "m", "map", INPUT, "population std of particle x"),
    Column("particle_std_y", F64, "m", "map", INPUT, "population std of particle y"),
    Column("particle_std_yaw", F64, "rad", "map", INPUT,
           "circular std of particle yaws, sqrt(amcl_cov_yaw)"),
    Column("n_eff", F64, "", "", INPUT,
           "effective sample size 1 / sum(w^2) at the last filter update"),
    Column("n_clusters", I32, "", "", INPUT, "clusters of 26-connected KLD bins"),
    Column("amcl_updated", BOOL, "", "", INPUT,
           "the filter ran on this scan (odometry moved past its gate)"),
    Column("cmd_v", F64, "m/s", "base_link", INPUT, "commanded forward speed"),
    Column("cmd_w", F64, "rad/s", "base_link", INPUT, "commanded yaw rate"),
    Column("cmd_wheel_left", F64, "m/s", "", INPUT,
           "commanded left wheel surface speed after the wheel limits"),
    Column("cmd_wheel_right", F64, "m/s", "", INPUT, "commanded right wheel surface speed"),
    Column("wheel_rate_left", F64, "rad/s", "", INPUT, "measured left wheel rate"),
    Column("wheel_rate_right", F64, "rad/s", "", INPUT, "measured right wheel rate"),
    Column("imu_acc_x", F64, "m/s^2", "imu", INPUT, "accelerometer x (specific force, with noise)"),
    Column("imu_acc_y", F64, "m/s^2", "imu", INPUT, "accelerometer y"),
    Column("imu_acc_z", F64, "m/s^2", "imu", INPUT, "accelerometer z (about +9.81 at rest)"),
    Column("imu_gyro_z", F64, "rad/s", "imu", INPUT, "gyro z (yaw rate, with noise)"),
    Column("nav_state", _STR, "", "", INPUT, "navigator mode: navigate, spin or backup"),
    Column("goal_index", I32, "", "", NAV, "index of the current goal in the run's goal loop"),
    Column("goals_reached", I32, "", "", NAV, "goals reached so far"),
    Column("goal_x", F64, "m", "map", NAV, "current goal x"),
    Column("goal_y", F64, "m", "map", NAV, "current goal y"),
    Column("collision", BOOL, "", "", TRUTH,
           "a robot geom touches a wall or obstacle at this scan"),
)
# fmt: on
NAMES = tuple(c.name for c in COLUMNS)
CONSTANTS = ("run_id", "scenario", "seed")  # filled from the run's metadata, not recorded
SIGNALS = tuple(  # the numeric feature inputs, one value per row
    c.name for c in COLUMNS if c.role == INPUT and c.type is not None and c.type != _STR
)


SCAN_TYPES = {"ranges": pa.float32(), "range_code": pa.uint8()}  # per logged beam


def arrow_schema(n_logged: int, missing: tuple[str, ...] = ()) -> pa.Schema:
    """The schema of a run file whose scans keep ``n_logged`` beams; the ``missing`` columns
    (a recorded run's, ``RunMetadata.missing``) are nullable and null."""
    fields = []
    for c in COLUMNS:
        type_ = pa.list_(SCAN_TYPES[c.name], n_logged) if c.name in SCAN_TYPES else c.type
        fields.append(pa.field(c.name, type_, nullable=c.name in missing))
    return pa.schema(fields)


def upgrade(table: pa.Table, meta: RunMetadata) -> pa.Table:
    """A version 3 run's table in this version's schema: its codes from its ranges alone
    (r_inf: no return, the only reason version 3 recorded)."""
    if meta.schema_version == SCHEMA_VERSION or "range_code" in table.column_names:
        return table
    from fdd.rep117 import NO_RETURN, RETURN

    ranges = table.column("ranges").combine_chunks()
    n = ranges.type.list_size
    flat = ranges.values.to_numpy(zero_copy_only=False)
    r_inf = float(meta.sim_config["lidar"]["r_inf"])
    codes = np.where(flat >= r_inf, NO_RETURN, RETURN).astype(np.uint8)
    column = pa.FixedSizeListArray.from_arrays(pa.array(codes, pa.uint8()), n)
    at = table.schema.get_field_index("ranges") + 1
    return table.add_column(at, pa.field("range_code", column.type), column)


EARLY_ENDS = ("stuck", "collision")  # a run's end reasons other than its time limit


@dataclass(frozen=True)
class RunMetadata:
    """What a run file says about itself, beside its rows: who it is, how it was made, and
    its fault episodes, so no later stage re-reads ``configs/`` to know it.

    ``faults`` lists per fault, in the scenario's order: ``type``, ``class``, ``magnitude``
    (this run's, in the fault's unit), ``fixed`` (configured as one value rather than drawn
    from a range) and ``phases``, the [start, stop] s of every ON phase before the run ended.
    """

    run_id: str
    scenario: str
    cls: str
    seed: int
    layout_seed: int | None
    duration_s: float  # planned
    rows: int
    end_reason: str  # time_limit, or one of EARLY_ENDS
    contact_rows: int  # rows (scans) at which a robot geom touches a wall or obstacle
    goals: list[list[float]]  # (n_goals, 2) m, map frame
    goals_reached: int
    goals_abandoned: int
    room: dict  # the room the run drove in: size, counts, materials, people (Layout.summary)
    config_hash: str
    scenario_config: dict
    sim_config: dict
    faults: list[dict]
    provenance: dict[str, str] = field(default_factory=dict)  # versions, git commit
    schema_version: str = SCHEMA_VERSION
    # A run read from a bag (``fdd import``): the bag, its topics, its map and laser mount, and
    # ``missing``, the columns the bag could not give (null in the file). None: simulated.
    recorded: dict | None = None

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """(x m, y m, yaw rad) of the odom frame in the map frame: where the run started."""
        x, y, yaw = self.sim_config["room"]["start_pose"]
        return float(x), float(y), float(yaw)

    @property
    def profile(self) -> str:
        """The simulation profile the run was made under (``configs/profiles``)."""
        return str(self.sim_config["profile"])

    @property
    def drawn(self) -> dict[str, float]:
        """A randomised profile's parameters as this run drew them (path -> value or factor)."""
        return dict(self.sim_config.get("drawn", {}))

    @property
    def missing(self) -> list[str]:
        """Columns the source could not give, null in the run file (none for a simulated run)."""
        return list(self.recorded.get("missing", [])) if self.recorded else []

    @property
    def range_max(self) -> float:
        """m; LiDAR returns at or beyond are not valid."""
        return float(self.sim_config["lidar"]["range_max"])

    def record(self) -> dict[str, Any]:
        """The run as later stages carry it (features table, experiment): everything but the
        full configs and the goals."""
        out = {k: v for k, v in asdict(self).items() if k not in _HEAVY}
        out["class"] = out.pop("cls")
        if self.recorded is None:
            del out["recorded"]
        else:  # the bag's map stays in the run file
            out["recorded"] = {k: v for k, v in self.recorded.items() if k != "map"}
        out |= {"start_pose": list(self.start_pose), "range_max": self.range_max,
                "profile": self.profile}  # fmt: skip
        if self.drawn:
            out["drawn"] = self.drawn
        return out

    def to_parquet(self) -> dict[str, str]:
        """Key-value metadata of the run file (keys prefixed ``fdd.``)."""
        values = {
            **self.provenance,
            "schema_version": self.schema_version,
            "run_id": self.run_id,
            "scenario": self.scenario,
            "class": self.cls,
            "seed": str(self.seed),
            "layout_seed": "" if self.layout_seed is None else str(self.layout_seed),
            "duration_s": repr(self.duration_s),
            "rows": str(self.rows),
            "end_reason": self.end_reason,
            "contact_rows": str(self.contact_rows),
            "goals": json.dumps(self.goals),
            "goals_reached": str(self.goals_reached),
            "goals_abandoned": str(self.goals_abandoned),
            "room": canonical_json(self.room),
            "config_hash": self.config_hash,
            "scenario_config": canonical_json(self.scenario_config),
            "sim_config": canonical_json(self.sim_config),
            "faults": canonical_json(self.faults),
        }
        if self.recorded is not None:
            values["recorded"] = canonical_json(self.recorded)
        return {f"fdd.{k}": v for k, v in values.items()}

    @classmethod
    def from_parquet(cls, meta: dict[bytes, bytes] | None, where: str) -> RunMetadata:
        """Parse a run file's key-value metadata; a DataContractError names what is wrong."""
        kv = {k.decode()[4:]: v.decode() for k, v in (meta or {}).items() if k.startswith(b"fdd.")}
        if "schema_version" not in kv:
            raise DataContractError(f"{where}: no fdd metadata; not a run file written by fdd")
        if kv["schema_version"] not in READABLE:
            raise SchemaVersionError(
                f"{where}: schema version {kv['schema_version']}; this fdd reads "
                f"{', '.join(READABLE)}: simulate it again (fdd simulate --overwrite)"
            )
        try:
            layout = kv.pop("layout_seed")
            recorded = kv.pop("recorded", None)
            return cls(
                run_id=kv.pop("run_id"),
                scenario=kv.pop("scenario"),
                cls=kv.pop("class"),
                seed=int(kv.pop("seed")),
                layout_seed=int(layout) if layout else None,
                duration_s=float(kv.pop("duration_s")),
                rows=int(kv.pop("rows")),
                end_reason=kv.pop("end_reason"),
                contact_rows=int(kv.pop("contact_rows")),
                goals=json.loads(kv.pop("goals")),
                goals_reached=int(kv.pop("goals_reached")),
                goals_abandoned=int(kv.pop("goals_abandoned")),
                room=json.loads(kv.pop("room")),
                config_hash=kv.pop("config_hash"),
                scenario_config=json.loads(kv.pop("scenario_config")),
                sim_config=json.loads(kv.pop("sim_config")),
                faults=json.loads(kv.pop("faults")),
                schema_version=kv.pop("schema_version"),
                recorded=None if recorded is None else json.loads(recorded),
                provenance=kv,
            )
        except KeyError as exc:
            raise DataContractError(f"{where}: run metadata lacks {exc.args[0]!r}") from None
        except ValueError as exc:
            raise DataContractError(f"{where}: malformed run metadata ({exc})") from None


_HEAVY = ("scenario_config", "sim_config", "goals")


def canonical_json(value) -> str:
    """Sorted, compact JSON: the form hashed and stored, so equal values give equal text."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def to_table(columns: dict[str, np.ndarray], metadata: RunMetadata) -> pa.Table:
    """An episode's columns (by schema name) as an Arrow table of the schema, with metadata.

    Every recorded column of the schema must be there and nothing else, but those the
    metadata names ``missing``, which are written as nulls; a floating column recorded as
    integers (a value typed wrongly at the first row) is refused.
    """
    missing = tuple(metadata.missing)
    expected = set(NAMES) - set(CONSTANTS) - set(missing)
    if set(columns) != expected:
        missing, extra = sorted(expected - set(columns)), sorted(set(columns) - expected)
        raise DataContractError(f"episode columns differ from the schema: missing {missing}, "
                                f"not in the schema {extra}")  # fmt: skip
    n = len(columns["t"])
    ranges = np.ascontiguousarray(columns["ranges"], dtype=np.float32)
    schema = arrow_schema(ranges.shape[1], missing)
    constants = {"run_id": metadata.run_id, "scenario": metadata.scenario, "seed": metadata.seed}
    arrays = []
    for f in schema:
        name = f.name
        if name in missing:
            arrays.append(pa.nulls(n, f.type))
        elif name in SCAN_TYPES:
            block = np.ascontiguousarray(columns[name], dtype=SCAN_TYPES[name].to_pandas_dtype())
            flat = pa.array(block.ravel(), SCAN_TYPES[name])
            arrays.append(pa.FixedSizeListArray.from_arrays(flat, ranges.shape[1]))
        elif name == "labels":
            labels = [list(x) for x in columns[name]]
            arrays.append(pa.array(labels, pa.list_(pa.string())).cast(f.type))
        elif name in constants:
            arrays.append(pa.array([constants[name]] * n).cast(f.type))
        elif pa.types.is_dictionary(f.type):
            arrays.append(pa.array(columns[name].astype(str)).cast(f.type))
        else:
            values = columns[name]
            if pa.types.is_floating(f.type) and not np.issubdtype(values.dtype, np.floating):
                raise DataContractError(f"column {name!r} was recorded as {values.dtype}")
            arrays.append(pa.array(values).cast(f.type))
    return pa.Table.from_arrays(arrays, schema=schema.with_metadata(metadata.to_parquet()))


def markdown() -> str:
    """docs/dataset.md's column table and the roles."""
    rows = [
        f"| `{c.name}` | {_type_name(SCAN_TYPES.get(c.name, c.type), c.name in SCAN_TYPES)} "
        f"| {c.unit} | {c.frame} | {c.role} | {c.description} |"
        for c in COLUMNS
    ]
    roles = [f"- `{r}`: {text}" for r, text in ROLES.items()]
    table = ["| column | type | unit | frame | role | meaning |", "|---|---|---|---|---|---|"]
    return "\n".join([*table, *rows, "", "Roles:", "", *roles])


def _type_name(t: pa.DataType, per_beam: bool = False) -> str:
    if per_beam:  # arrow names float32 "float"
        return f"{'float32' if t == pa.float32() else t} x n_logged"
    if pa.types.is_dictionary(t):
        return "string (dictionary)"
    if pa.types.is_list(t):
        return "list of string"
    return str(t)


if __name__ == "__main__":
    print(markdown())
