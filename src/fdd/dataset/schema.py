"""The raw run file's schema (DESIGN section 5), defined once: names, Arrow types, units, frames.

Column names are a contract: add columns freely, but renaming or removing one needs a bump of
``SCHEMA_VERSION``. ``docs/dataset.md`` is generated from ``COLUMNS`` (``python -m
fdd.dataset.schema``) and a test keeps the two equal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyarrow as pa

SCHEMA_VERSION = "1"
COMPRESSION = "zstd"

_STR = pa.dictionary(pa.int32(), pa.string())


@dataclass(frozen=True)
class Column:
    name: str
    type: pa.DataType
    unit: str
    frame: str
    description: str


def _c(name, type_, unit, frame, description) -> Column:
    return Column(name, type_, unit, frame, description)


F64, I32, BOOL = pa.float64(), pa.int32(), pa.bool_()

COLUMNS: tuple[Column, ...] = (
    _c("t", F64, "s", "", "simulated time of the scan; rows are 10 Hz, the first at t = 0"),
    _c("run_id", _STR, "", "", "`<scenario>-<index>`, unique in a dataset"),
    _c("scenario", _STR, "", "", "scenario name (file name in configs/scenarios)"),
    _c("seed", pa.int64(), "", "", "the run's seed: every random draw of the run follows it"),
    _c("label", _STR, "", "", "class of the sample; the first-listed active fault wins"),
    _c("labels", pa.list_(_STR), "", "", "classes of every fault active at the sample"),
    _c("fault_active", BOOL, "", "", "a fault is active at the sample (label != Normal)"),
    _c(
        "fault_magnitude",
        F64,
        "fault unit",
        "",
        "magnitude of the labelled fault (m, p, %, m/s^2); 0 if Normal",
    ),
    _c(
        "ranges",
        None,
        "m",
        "laser",
        "the logged scan: the faulty raw scan downsampled to n_logged beams; "
        "r_inf (20 m) where no return or dropped",
    ),
    _c("gt_x", F64, "m", "map", "ground-truth base_link x from the simulator"),
    _c("gt_y", F64, "m", "map", "ground-truth base_link y"),
    _c("gt_yaw", F64, "rad", "map", "ground-truth base_link yaw, in [-pi, pi)"),
    _c("odom_x", F64, "m", "odom", "wheel odometry (encoders at 50 Hz) x; odom = the start pose"),
    _c("odom_y", F64, "m", "odom", "wheel odometry y"),
    _c("odom_yaw", F64, "rad", "odom", "wheel odometry yaw, unwrapped"),
    _c("tf_x", F64, "m", "odom", "published odom -> base_link x (drifted under ACC_Fault)"),
    _c("tf_y", F64, "m", "odom", "published odom -> base_link y"),
    _c("tf_yaw", F64, "rad", "odom", "published odom -> base_link yaw, unwrapped"),
    _c("amcl_x", F64, "m", "map", "last published amcl_pose x (mean of the heaviest cluster)"),
    _c("amcl_y", F64, "m", "map", "last published amcl_pose y"),
    _c("amcl_yaw", F64, "rad", "map", "last published amcl_pose yaw"),
    _c("amcl_cov_xx", F64, "m^2", "map", "whole-set particle covariance, x x"),
    _c("amcl_cov_xy", F64, "m^2", "map", "whole-set particle covariance, x y"),
    _c("amcl_cov_yy", F64, "m^2", "map", "whole-set particle covariance, y y"),
    _c("amcl_cov_yaw", F64, "rad^2", "map", "-2 ln of the mean resultant length of particle yaws"),
    _c("amcl_cov_trace", F64, "m^2 + rad^2", "map", "amcl_cov_xx + amcl_cov_yy + amcl_cov_yaw"),
    _c(
        "map_x",
        F64,
        "m",
        "map",
        "pose the navigator drives on: map -> odom composed with the published TF",
    ),
    _c("map_y", F64, "m", "map", "see map_x"),
    _c("map_yaw", F64, "rad", "map", "see map_x"),
    _c("particle_count", I32, "", "", "particles in the set (KLD sampling, 500 to 2000)"),
    _c("particle_mean_x", F64, "m", "map", "particle mean x"),
    _c("particle_mean_y", F64, "m", "map", "particle mean y"),
    _c("particle_mean_yaw", F64, "rad", "map", "circular mean of particle yaws"),
    _c("particle_std_x", F64, "m", "map", "population std of particle x"),
    _c("particle_std_y", F64, "m", "map", "population std of particle y"),
    _c("particle_std_yaw", F64, "rad", "map", "circular std of particle yaws, sqrt(amcl_cov_yaw)"),
    _c("n_eff", F64, "", "", "effective sample size 1 / sum(w^2) at the last filter update"),
    _c("n_clusters", I32, "", "", "clusters of 26-connected KLD bins"),
    _c("amcl_updated", BOOL, "", "", "the filter ran on this scan (odometry moved past its gate)"),
    _c("cmd_v", F64, "m/s", "base_link", "commanded forward speed"),
    _c("cmd_w", F64, "rad/s", "base_link", "commanded yaw rate"),
    _c(
        "cmd_wheel_left",
        F64,
        "m/s",
        "",
        "commanded left wheel surface speed after the wheel limits",
    ),
    _c("cmd_wheel_right", F64, "m/s", "", "commanded right wheel surface speed"),
    _c("wheel_rate_left", F64, "rad/s", "", "measured left wheel rate"),
    _c("wheel_rate_right", F64, "rad/s", "", "measured right wheel rate"),
    _c("imu_acc_x", F64, "m/s^2", "imu", "accelerometer x (specific force, with noise)"),
    _c("imu_acc_y", F64, "m/s^2", "imu", "accelerometer y"),
    _c("imu_acc_z", F64, "m/s^2", "imu", "accelerometer z (about +9.81 at rest)"),
    _c("imu_gyro_z", F64, "rad/s", "imu", "gyro z (yaw rate, with noise)"),
    _c("nav_state", _STR, "", "", "navigator mode: navigate, spin or backup"),
    _c("goal_index", I32, "", "", "index of the current goal in the run's goal loop"),
    _c("goals_reached", I32, "", "", "goals reached so far"),
    _c("goal_x", F64, "m", "map", "current goal x"),
    _c("goal_y", F64, "m", "map", "current goal y"),
    _c("collision", BOOL, "", "", "a robot geom touches a wall or obstacle at this scan"),
)
NAMES = tuple(c.name for c in COLUMNS)


def arrow_schema(n_logged: int) -> pa.Schema:
    """The schema of a run file whose scans keep ``n_logged`` beams."""
    fields = []
    for c in COLUMNS:
        type_ = pa.list_(pa.float32(), n_logged) if c.name == "ranges" else c.type
        fields.append(pa.field(c.name, type_, nullable=False))
    return pa.schema(fields)


def to_table(
    columns: dict[str, np.ndarray],
    labels: list[tuple[str, ...]],
    *,
    run_id: str,
    scenario: str,
    seed: int,
    metadata: dict[str, str],
) -> pa.Table:
    """An episode's columns as an Arrow table of the schema, with key-value metadata."""
    n = len(columns["t"])
    ranges = np.ascontiguousarray(columns["ranges"], dtype=np.float32)
    schema = arrow_schema(ranges.shape[1])
    constants = {"run_id": run_id, "scenario": scenario, "seed": seed}
    arrays = []
    for field in schema:
        name = field.name
        if name == "ranges":
            flat = pa.array(ranges.ravel(), pa.float32())
            arrays.append(pa.FixedSizeListArray.from_arrays(flat, ranges.shape[1]))
        elif name == "labels":
            arrays.append(
                pa.array([list(x) for x in labels], pa.list_(pa.string())).cast(field.type)
            )
        elif name in constants:
            arrays.append(pa.array([constants[name]] * n).cast(field.type))
        elif pa.types.is_dictionary(field.type):
            arrays.append(pa.array(columns[name].astype(str)).cast(field.type))
        else:
            arrays.append(pa.array(columns[name]).cast(field.type))
    meta = {f"fdd.{k}": v for k, v in metadata.items()}
    return pa.Table.from_arrays(arrays, schema=schema.with_metadata(meta))


def markdown() -> str:
    """docs/dataset.md's column table."""
    rows = [
        f"| `{c.name}` | {'float32 x n_logged' if c.name == 'ranges' else _type_name(c.type)} "
        f"| {c.unit} | {c.frame} | {c.description} |"
        for c in COLUMNS
    ]
    return "\n".join(["| column | type | unit | frame | meaning |", "|---|---|---|---|---|", *rows])


def _type_name(t: pa.DataType) -> str:
    if pa.types.is_dictionary(t):
        return "string (dictionary)"
    if pa.types.is_list(t):
        return "list of string"
    return str(t)


if __name__ == "__main__":
    print(markdown())
