"""``fdd export``: a run file as a rosbag2 (MCAP or SQLite3), one bag per run.

What a robot running the scenario would have recorded, on Stretch's topics (REP 103 / 105
frames; stamps in simulated time after a start time, the topics file's ``start_time`` unless
told, recorded in the bag's custom data; each publisher's QoS, ``_QOS``): the logged scan, the
published (possibly faulty) odometry and TF, AMCL's pose on every filter update and its map ->
odom, the IMU, the commands, the wheel rates, the map and the laser mount (latched); and on
``/fdd/*`` what only the simulator knows: the filter's and navigator's internals, the ground
truth, the fault-free wheel odometry, collisions, the labels and the run's metadata. ``fdd
import`` reads it back into the same run, so the bag is a lossless second form of the run file.

The scan keeps the run's raw beam grid (``angle_increment`` = 2 pi / n_beams): the logged beams
sit at their true angles and the beams the dataset did not keep are NaN (REP 117: no
measurement); a logged beam without a measurement is +inf (nothing in range), -inf (too close)
or NaN (filtered, dropped or lost) as its ``range_code`` says.
"""

from __future__ import annotations

import functools
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pyarrow as pa

from fdd import rep117
from fdd.config.sim import SimConfig
from fdd.config.topics import TopicConfig, load_topics, start_ns
from fdd.dataset.schema import RunMetadata
from fdd.dataset.store import read_metadata, read_run
from fdd.errors import DataContractError
from fdd.features.extract import run_grid
from fdd.ros import cdr
from fdd.ros.bag_writer import STORAGES, BagWriter
from fdd.ros.messages import (
    COUNTS,
    FILTER_COLUMNS,
    FILTER_STATE,
    LATCHED,
    NAV_COLUMNS,
    NAV_STATE,
    SENSOR,
    STREAM,
    TF,
    header,
    stamp_ns,
    typestore,
)
from fdd.se2 import compose_rows, inverse_rows
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.robot import body_returns, site_mount


def export_run(
    run: Path,
    out: Path,
    *,
    storage: str = "mcap",
    distro: str = "humble",
    topics: TopicConfig | None = None,
    start: int | None = None,
) -> Path:
    """Write the run file ``run`` as the bag ``out/<run_id>`` and return its folder; its
    clock starts at ``start`` ns since 1970 (default: the topics file's ``start_time``),
    recorded in the bag.

    The bag appears by an atomic rename of a complete one; an existing bag is refused.
    """
    if storage not in STORAGES:
        raise ValueError(f"storage must be one of {list(STORAGES)}; got {storage!r}")
    meta = read_metadata(run)
    table = read_run(run)
    dest = Path(out) / meta.run_id
    if dest.exists():
        raise FileExistsError(f"{dest} exists; remove it or choose another --out")
    Path(out).mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out, prefix=f".{meta.run_id}.", suffix=".tmp"))
    cfg = topics or load_topics()
    begin = start_ns(cfg.start_time) if start is None else int(start)
    try:
        _write(tmp / meta.run_id, table, meta, storage, distro, cfg, begin)
        os.replace(tmp / meta.run_id, dest)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return dest


def _write(
    path: Path,
    table: pa.Table,
    meta: RunMetadata,
    storage: str,
    distro: str,
    cfg: TopicConfig,
    start: int,
) -> None:
    if meta.missing:
        raise DataContractError(
            f"run {meta.run_id} was imported without {', '.join(meta.missing)}; "
            "only complete runs are exported"
        )
    ts = typestore(distro)
    m = _Messages(ts, cfg)
    sim = SimConfig.model_validate(meta.sim_config)
    col = {name: table.column(name).to_numpy() for name in table.column_names if name != "ranges"}
    n = len(col["t"])
    stamps = stamp_ns(col["t"], start)
    custom = _custom_data(meta) | {"fdd.start_time_ns": str(start)}
    t = cfg.topics
    with BagWriter(path, storage, distro, custom) as writer:
        conns = {
            key: writer.add_connection(
                getattr(t, key), msgtype, [_QOS.get(key, STREAM)], typestore=ts
            )
            for key, msgtype in _TYPES.items()
        }

        def put(key: str, i: int, msg) -> None:
            writer.write(conns[key], int(stamps[i]), ts.serialize_cdr(msg, _TYPES[key]))

        laser = site_mount(sim.robot.mjcf, "laser")
        imu = site_mount(sim.robot.mjcf, "imu")
        mounts = [(cfg.frames.laser, laser), (cfg.frames.imu, imu)]
        statics = [
            m.transform(int(stamps[0]), cfg.frames.base, child, x, y, z, *_half_angles(yaw))
            for child, (x, y, z, yaw) in mounts
        ]
        put("tf_static", 0, m.tf(statics))
        put("map", 0, m.occupancy(run_grid(meta), int(stamps[0])))
        put("run", 0, m.string(json.dumps(meta.to_parquet(), sort_keys=True)))
        encoded = _encode_rows(ts, m, table, col, stamps, sim, cfg)
        rows_of = {
            key: np.flatnonzero(col["amcl_updated"]) if key in _ON_UPDATE else None
            for key in encoded
        }
        cursor = dict.fromkeys(encoded, 0)
        for i in range(n):
            for key, data in encoded.items():
                at = rows_of[key]
                if at is None:
                    writer.write(conns[key], int(stamps[i]), data[i])
                elif cursor[key] < len(at) and at[cursor[key]] == i:
                    writer.write(conns[key], int(stamps[i]), data[cursor[key]])
                    cursor[key] += 1


_ON_UPDATE = ("amcl_pose", "filter_state")  # published on filter updates only, as AMCL does


def _half_angles(yaw) -> tuple:
    """(qz, qw) of rotations by ``yaw`` about z (arrays or numbers)."""
    return np.sin(np.asarray(yaw) / 2.0), np.cos(np.asarray(yaw) / 2.0)


def _encode_rows(ts, m: _Messages, table, col, stamps, sim, cfg) -> dict[str, list[bytes]]:
    """Every per-scan topic's messages, serialised, in _TYPES order."""
    n = len(stamps)
    sec, nsec = stamps // 1_000_000_000, stamps % 1_000_000_000
    head = {"header.stamp.sec": sec, "header.stamp.nanosec": nsec}
    ranges = np.asarray(table.column("ranges").combine_chunks().flatten(), np.float32)
    scan = _ScanGrid(sim)
    codes = np.asarray(table.column("range_code").combine_chunks().flatten(), np.uint8)
    full = scan.fill(ranges.reshape(n, -1), codes.reshape(n, -1))
    raw = scan.unfiltered(full, sim)
    tf = np.column_stack([col["tf_x"], col["tf_y"], col["tf_yaw"]])
    map_pose = np.column_stack([col["map_x"], col["map_y"], col["map_yaw"]])
    map_odom = compose_rows(map_pose, inverse_rows(tf))  # map (+) tf^-1
    twist = _body_twist(tf, col["t"])
    moves = {  # the truth's and the wheels' own twists, as an Odometry message carries them
        "gt": _body_twist(np.column_stack([col["gt_x"], col["gt_y"], np.unwrap(col["gt_yaw"])]),
                          col["t"]),
        "odom": _body_twist(np.column_stack([col["odom_x"], col["odom_y"], col["odom_yaw"]]),
                            col["t"]),
    }  # fmt: skip
    wheels = _wheel_positions(col)
    q = {name: _half_angles(col[f"{name}_yaw"]) for name in ("tf", "gt", "odom", "amcl")}
    q["map_odom"] = _half_angles(map_odom[:, 2])
    f = cfg.frames

    def pose_columns(prefix: str, xy: tuple, quat: tuple, at=slice(None)) -> dict:
        return {
            f"{prefix}.position.x": xy[0][at],
            f"{prefix}.position.y": xy[1][at],
            f"{prefix}.orientation.z": quat[0][at],
            f"{prefix}.orientation.w": quat[1][at],
        }

    def odometry(frame, name, tw=None):
        def build(i):
            pose = (col[f"{name}_x"][i], col[f"{name}_y"][i], q[name][0][i], q[name][1][i])
            return m.odometry(stamps[i], frame, pose, (0.0, 0.0, 0.0) if tw is None else tw[i])

        cols = head | pose_columns("pose.pose", (col[f"{name}_x"], col[f"{name}_y"]), q[name])
        if tw is not None:
            cols |= {
                "twist.twist.linear.x": tw[:, 0],
                "twist.twist.linear.y": tw[:, 1],
                "twist.twist.angular.z": tw[:, 2],
            }
        return build, cols

    def tf_build(i):
        return m.tf(
            [
                m.transform(
                    stamps[i], f.odom, f.base, tf[i, 0], tf[i, 1], 0.0, q["tf"][0][i], q["tf"][1][i]
                ),
                m.transform(
                    stamps[i],
                    f.map,
                    f.odom,
                    map_odom[i, 0],
                    map_odom[i, 1],
                    0.0,
                    q["map_odom"][0][i],
                    q["map_odom"][1][i],
                ),
            ]
        )

    tf_cols = {}
    for k, (xy, quat) in enumerate(
        (((tf[:, 0], tf[:, 1]), q["tf"]), ((map_odom[:, 0], map_odom[:, 1]), q["map_odom"]))
    ):
        base = f"transforms.{k}"
        tf_cols |= {
            f"{base}.header.stamp.sec": sec,
            f"{base}.header.stamp.nanosec": nsec,
            f"{base}.transform.translation.x": xy[0],
            f"{base}.transform.translation.y": xy[1],
            f"{base}.transform.rotation.z": quat[0],
            f"{base}.transform.rotation.w": quat[1],
        }
    up = np.flatnonzero(col["amcl_updated"])
    cov = {
        f"pose.covariance.{i}": col[name][up]
        for i, name in (
            (0, "amcl_cov_xx"),
            (1, "amcl_cov_xy"),
            (6, "amcl_cov_xy"),
            (7, "amcl_cov_yy"),
            (35, "amcl_cov_yaw"),
        )
    }
    up_head = {"header.stamp.sec": sec[up], "header.stamp.nanosec": nsec[up]}
    modes = col["nav_state"]
    plan = {
        "scan": (lambda i: m.scan(stamps[i], scan, full[i]), head | {"ranges": full}),
        "scan_raw": (lambda i: m.scan(stamps[i], scan, raw[i]), head | {"ranges": raw}),
        "odom": odometry(f.odom, "tf", twist),
        "tf": (tf_build, tf_cols),
        "amcl_pose": (
            lambda k: m.amcl_pose(stamps[up[k]], col, up[k], q["amcl"]),
            up_head
            | pose_columns("pose.pose", (col["amcl_x"], col["amcl_y"]), q["amcl"], up)
            | cov,
        ),
        "filter_state": (
            lambda k: m.filter_state(stamps[up[k]], col, up[k]),
            up_head | {a: col[b][up] for a, b in FILTER_COLUMNS.items()},
        ),
        "imu": (
            lambda i: m.imu(stamps[i], col, i),
            head
            | {
                "angular_velocity.z": col["imu_gyro_z"],
                "linear_acceleration.x": col["imu_acc_x"],
                "linear_acceleration.y": col["imu_acc_y"],
                "linear_acceleration.z": col["imu_acc_z"],
            },
        ),
        "cmd_vel": (
            lambda i: m.twist(col["cmd_v"][i], col["cmd_w"][i]),
            {"linear.x": col["cmd_v"], "angular.z": col["cmd_w"]},
        ),
        "joint_states": (
            lambda i: m.joint_state(stamps[i], col, i, wheels[i]),
            head
            | {
                "position.0": wheels[:, 0],
                "position.1": wheels[:, 1],
                "velocity.0": col["wheel_rate_left"],
                "velocity.1": col["wheel_rate_right"],
            },
        ),
        "nav_state": (
            lambda i: m.nav_state(stamps[i], col, i),
            head | {a: col[b] for a, b in NAV_COLUMNS.items()} if len(set(modes)) == 1 else None,
        ),  # a mode of other length: one by one
        "ground_truth": odometry(f.map, "gt", moves["gt"]),
        "wheel_odom": odometry(f.odom, "odom", moves["odom"]),
        "collision": (lambda i: m.boolean(bool(col["collision"][i])), {"data": col["collision"]}),
        "label": (lambda i: m.string(_label_json(table, col, i)), None),  # JSON: one by one
    }
    out = {}
    for key, (build, columns) in plan.items():
        count = len(up) if key in _ON_UPDATE else n
        out[key] = _encode(ts, _TYPES[key], build, count, columns)
    return out


def _encode(ts, msgtype: str, build, n: int, columns: dict | None) -> list[bytes]:
    """Messages 0..n-1 serialised: message 0's bytes with every varying field written in at
    its offset (``fdd.ros.cdr``), proven equal to rosbags' serialisation of the first, middle
    and last message; else (or without ``columns``) each serialised by rosbags."""
    if n == 0:
        return []
    one_by_one = [bytes(ts.serialize_cdr(build(i), msgtype)) for i in sorted({0, n // 2, n - 1})]
    if columns is not None:
        first = cdr.layout(ts, msgtype, build(0))
        block = np.tile(np.frombuffer(one_by_one[0], np.uint8), (n, 1))
        for path, values in columns.items():
            cdr.fill(block, first, path, values)
        rows = [row.tobytes() for row in block]
        if [rows[i] for i in sorted({0, n // 2, n - 1})] == one_by_one:
            return rows
    return [bytes(ts.serialize_cdr(build(i), msgtype)) for i in range(n)]


_TYPES = {
    "tf_static": "tf2_msgs/msg/TFMessage",
    "map": "nav_msgs/msg/OccupancyGrid",
    "run": "std_msgs/msg/String",
    "scan": "sensor_msgs/msg/LaserScan",
    "scan_raw": "sensor_msgs/msg/LaserScan",
    "odom": "nav_msgs/msg/Odometry",
    "tf": "tf2_msgs/msg/TFMessage",
    "amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
    "filter_state": FILTER_STATE,
    "imu": "sensor_msgs/msg/Imu",
    "cmd_vel": "geometry_msgs/msg/Twist",
    "joint_states": "sensor_msgs/msg/JointState",
    "nav_state": NAV_STATE,
    "ground_truth": "nav_msgs/msg/Odometry",
    "wheel_odom": "nav_msgs/msg/Odometry",
    "collision": "std_msgs/msg/Bool",
    "label": "std_msgs/msg/String",
}
_QOS = {"tf_static": LATCHED, "map": LATCHED, "run": LATCHED, "scan": SENSOR, "scan_raw": SENSOR,
        "imu": SENSOR, "tf": TF}  # fmt: skip


def _custom_data(meta: RunMetadata) -> dict[str, str]:
    """rosbag2 metadata.yaml ``custom_data``: who the run is, readable without opening it."""
    fields = {
        "run_id": meta.run_id,
        "scenario": meta.scenario,
        "class": meta.cls,
        "seed": str(meta.seed),
        "config_hash": meta.config_hash,
        "profile": meta.profile,
        "schema_version": meta.schema_version,
    }
    return {f"fdd.{k}": v for k, v in fields.items()} | {
        f"fdd.{k}": v for k, v in meta.provenance.items()
    }


def _label_json(table: pa.Table, col: dict, i: int) -> str:
    return json.dumps(
        {
            "label": str(col["label"][i]),
            "labels": [str(x) for x in table.column("labels")[i].as_py()],
            "fault_active": bool(col["fault_active"][i]),
            "fault_magnitude": float(col["fault_magnitude"][i]),
        }
    )


def _body_twist(pose: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(v_x, v_y, w) in the base frame by backward differences of the published odometry:
    the run logs poses, not the odometry's own velocity (zero at the first row)."""
    out = np.zeros_like(pose)
    if len(t) < 2:
        return out
    dt = np.diff(t)
    d = np.diff(pose, axis=0) / dt[:, None]
    c, s = np.cos(pose[1:, 2]), np.sin(pose[1:, 2])
    out[1:, 0] = c * d[:, 0] + s * d[:, 1]
    out[1:, 1] = -s * d[:, 0] + c * d[:, 1]
    out[1:, 2] = d[:, 2]
    return out


@functools.cache
def _body(mjcf: str, n_beams: int) -> np.ndarray:
    """``body_returns`` of a robot description, cast once per process (a run's export needs it
    for every scan, a campaign's for every run)."""
    out = body_returns(mjcf, beam_angles(n_beams))
    out.flags.writeable = False
    return out


def _wheel_positions(col: dict) -> np.ndarray:
    """(rows, 2) wheel angles (rad) from 0 at the first row: the measured rates integrated
    (trapezoids), what the encoders count; a URDF viewer turns the wheels by them."""
    rates = np.column_stack([col["wheel_rate_left"], col["wheel_rate_right"]])
    steps = 0.5 * (rates[1:] + rates[:-1]) * np.diff(col["t"])[:, None]
    return np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])


class _ScanGrid:
    """The logged beams placed in the raw beam grid, NaN elsewhere (REP 117: no measurement)."""

    def __init__(self, sim: SimConfig):
        lidar = sim.lidar
        self.n = lidar.n_beams
        self.logged = logged_indices(lidar.n_beams, lidar.n_logged)
        self.range_min, self.range_max = lidar.range_min, lidar.range_max
        self.scan_time = 1.0 / sim.rates.row_hz

    def unfiltered(self, full: np.ndarray, sim: SimConfig) -> np.ndarray:
        """The driver's scan before the laser filter (``/scan`` beside ``/scan_filtered``):
        under a profile whose laser sees the robot's body (Stretch's mast, the sector its
        filter removes), the beams that meet the body hold its range, -inf where closer than
        range_min (REP 117); the sector's other beams stay NaN, unrecorded. Without such a
        sector both scans are one."""
        if not sim.lidar.occluded:
            return full
        body = _body(sim.robot.mjcf, self.n)
        seen = np.where(body >= self.range_min, body, -np.inf).astype(np.float32)
        return np.where(np.isfinite(body), seen, full)

    def fill(self, logged: np.ndarray, codes: np.ndarray) -> np.ndarray:
        """(scans, n_logged) logged ranges and their REP 117 codes as (scans, n_beams) float32:
        +inf, -inf or NaN where a beam has no measurement."""
        out = np.full((len(logged), self.n), np.nan, np.float32)
        out[:, self.logged] = rep117.published(logged, codes)
        return out


def _fields(columns: dict[str, str], col: dict, i: int) -> dict:
    """Message fields from row ``i`` of the run's columns (``columns``: field -> column)."""
    return {f: (int if f in COUNTS else float)(col[c][i]) for f, c in columns.items()}


class _Messages:
    """Builders of the message objects, from the typestore's classes."""

    def __init__(self, ts, cfg: TopicConfig):
        self.ts, self.T = ts, ts.types
        self.cfg = cfg
        self._zero36 = np.zeros(36)
        self._zero9 = np.zeros(9)

    def header(self, st: int, frame: str):
        return header(self.ts, st, frame)

    def pose(self, x: float, y: float, z: float, qz: float, qw: float):
        """A pose yawed by the rotation (0, 0, qz, qw) (``_half_angles``)."""
        g = self.T
        p = g["geometry_msgs/msg/Point"](x=float(x), y=float(y), z=float(z))
        q = g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=float(qz), w=float(qw))
        return g["geometry_msgs/msg/Pose"](position=p, orientation=q)

    def transform(self, st: int, parent: str, child: str, x, y, z, qz, qw):
        g = self.T
        p = self.pose(x, y, z, qz, qw)
        v = g["geometry_msgs/msg/Vector3"](x=p.position.x, y=p.position.y, z=p.position.z)
        tr = g["geometry_msgs/msg/Transform"](translation=v, rotation=p.orientation)
        return g["geometry_msgs/msg/TransformStamped"](
            header=self.header(st, parent), child_frame_id=child, transform=tr
        )

    def tf(self, transforms: list):
        return self.T["tf2_msgs/msg/TFMessage"](transforms=transforms)

    def vector(self, x=0.0, y=0.0, z=0.0):
        return self.T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))

    def twist(self, v: float, w: float, vy: float = 0.0):
        return self.T["geometry_msgs/msg/Twist"](
            linear=self.vector(v, vy), angular=self.vector(z=w)
        )

    def odometry(self, st: int, frame: str, pose, twist=(0.0, 0.0, 0.0)):
        """``pose`` (x, y, qz, qw), ``twist`` (v_x, v_y, w) in the base frame."""
        g = self.T
        p = g["geometry_msgs/msg/PoseWithCovariance"](
            pose=self.pose(pose[0], pose[1], 0.0, pose[2], pose[3]), covariance=self._zero36
        )
        tw = g["geometry_msgs/msg/TwistWithCovariance"](
            twist=self.twist(twist[0], twist[2], twist[1]), covariance=self._zero36
        )
        return g["nav_msgs/msg/Odometry"](
            header=self.header(st, frame), child_frame_id=self.cfg.frames.base, pose=p, twist=tw
        )

    def amcl_pose(self, st: int, col: dict, i: int, q: tuple):
        g = self.T
        cov = np.zeros(36)
        cov[0], cov[1], cov[6], cov[7] = (
            col["amcl_cov_xx"][i],
            col["amcl_cov_xy"][i],
            col["amcl_cov_xy"][i],
            col["amcl_cov_yy"][i],
        )
        cov[35] = col["amcl_cov_yaw"][i]
        p = g["geometry_msgs/msg/PoseWithCovariance"](
            pose=self.pose(col["amcl_x"][i], col["amcl_y"][i], 0.0, q[0][i], q[1][i]),
            covariance=cov,
        )
        return g["geometry_msgs/msg/PoseWithCovarianceStamped"](
            header=self.header(st, self.cfg.frames.map), pose=p
        )

    def filter_state(self, st: int, col: dict, i: int):
        return self.T[FILTER_STATE](
            header=self.header(st, self.cfg.frames.map), **_fields(FILTER_COLUMNS, col, i)
        )

    def nav_state(self, st: int, col: dict, i: int):
        return self.T[NAV_STATE](
            header=self.header(st, self.cfg.frames.map),
            mode=str(col["nav_state"][i]),
            **_fields(NAV_COLUMNS, col, i),
        )

    def imu(self, st: int, col: dict, i: int):
        g = self.T
        orientation_cov = self._zero9.copy()
        orientation_cov[0] = -1.0  # sensor_msgs/Imu: no orientation estimate
        return g["sensor_msgs/msg/Imu"](
            header=self.header(st, self.cfg.frames.imu),
            orientation=g["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=orientation_cov,
            angular_velocity=self.vector(z=col["imu_gyro_z"][i]),
            angular_velocity_covariance=self._zero9,
            linear_acceleration=self.vector(
                col["imu_acc_x"][i], col["imu_acc_y"][i], col["imu_acc_z"][i]
            ),
            linear_acceleration_covariance=self._zero9,
        )

    def joint_state(self, st: int, col: dict, i: int, position: np.ndarray):
        rates = np.array([col["wheel_rate_left"][i], col["wheel_rate_right"][i]])
        return self.T["sensor_msgs/msg/JointState"](
            header=self.header(st, ""),
            name=list(self.cfg.wheels),
            position=np.asarray(position, np.float64),
            velocity=rates,
            effort=np.zeros(0),
        )

    def scan(self, st: int, grid: _ScanGrid, ranges: np.ndarray):
        """``ranges`` in the raw beam grid (``_ScanGrid.fill``)."""
        inc = 2.0 * np.pi / grid.n
        return self.T["sensor_msgs/msg/LaserScan"](
            header=self.header(st, self.cfg.frames.laser),
            angle_min=-np.pi,
            angle_max=-np.pi + (grid.n - 1) * inc,
            angle_increment=inc,
            time_increment=0.0,  # the simulator casts every beam at the scan's instant
            scan_time=grid.scan_time,
            range_min=grid.range_min,
            range_max=grid.range_max,
            ranges=ranges,
            intensities=np.zeros(0, np.float32),
        )

    def string(self, text: str):
        return self.T["std_msgs/msg/String"](data=text)

    def boolean(self, value: bool):
        return self.T["std_msgs/msg/Bool"](data=value)

    def occupancy(self, grid, st: int):
        g = self.T
        h, w = grid.shape
        info = g["nav_msgs/msg/MapMetaData"](
            map_load_time=self.header(st, "").stamp,
            resolution=float(grid.resolution),
            width=w,
            height=h,
            origin=self.pose(grid.origin[0], grid.origin[1], 0.0, 0.0, 1.0),
        )
        cells = np.ascontiguousarray(grid.data, np.uint8).view(np.int8).ravel()
        return g["nav_msgs/msg/OccupancyGrid"](
            header=self.header(st, self.cfg.frames.map), info=info, data=cells
        )
