"""``fdd import``: a recorded bag (rosbag2 in SQLite3 or MCAP, or ROS 1) as a run file.

Rows are a 10 Hz grid from the first scan to the last (the simulator's scan rate); every
topic is read as of each row's time (its latest message stamped at or before it, as a causal
diagnoser sees it), so a bag at other rates lines up the same way. Scans of any beam count
and field of view are resampled by angle to the logged beams (the nearest beam; r_inf where no
beam lies within half a beam step, where the reading is non-finite or outside the scan's own
[range_min, range_max]). Yaws read from quaternions are unwrapped where the schema's are.

A bag that ``fdd export`` wrote (it carries ``/fdd/run``) comes back as the same run, with its
map and laser mount taken from the bag's ``/map`` and ``/tf_static``. A bag from a robot has
no ground truth, labels or fdd internals: those columns are null, named in the metadata's
``recorded.missing``, and the run is diagnosed, not trained on.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Reader1Error
from rosbags.rosbag2 import ReaderError as Reader2Error

from fdd.config.sim import SimConfig, load_sim_config
from fdd.config.topics import TopicConfig, load_topics
from fdd.dataset.schema import CONSTANTS, RunMetadata, to_table
from fdd.dataset.store import RunIndex, parquet_bytes, run_path, write_bytes
from fdd.errors import DataContractError
from fdd.provenance import provenance
from fdd.ros.messages import typestore
from fdd.se2 import compose_rows
from fdd.sim.lidar import beam_angles, logged_indices
from fdd.sim.occupancy import FREE, OCCUPIED, OccupancyGrid, grid_record
from fdd.sim.robot import yaw_from_quat

RECORDED_SCENARIO = "recorded"
UNKNOWN_CLASS = "unknown"
OCCUPIED_THRESHOLD = 65  # map_server's occupied_thresh 0.65: cells at or above are walls
_ACCEPTED = {  # topic key -> message types read from it
    "scan": ("sensor_msgs/msg/LaserScan",),
    "odom": ("nav_msgs/msg/Odometry",),
    "tf": ("tf2_msgs/msg/TFMessage",),
    "tf_static": ("tf2_msgs/msg/TFMessage",),
    "amcl_pose": ("geometry_msgs/msg/PoseWithCovarianceStamped",),
    "imu": ("sensor_msgs/msg/Imu",),
    "cmd_vel": ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"),
    "joint_states": ("sensor_msgs/msg/JointState",),
    "map": ("nav_msgs/msg/OccupancyGrid",),
    "filter_state": ("fdd_msgs/msg/FilterState",),
    "nav_state": ("fdd_msgs/msg/NavState",),
    "ground_truth": ("nav_msgs/msg/Odometry",),
    "wheel_odom": ("nav_msgs/msg/Odometry",),
    "collision": ("std_msgs/msg/Bool",),
    "label": ("std_msgs/msg/String",),
    "run": ("std_msgs/msg/String",),
}
_ROS1_NAMES = {  # ROS 1 spells types without "/msg/"
    t.replace("/msg/", "/"): t for types in _ACCEPTED.values() for t in types
}


class BagError(DataContractError):
    """A bag that cannot be read into a run: missing, corrupt, or without what a run needs."""


@dataclass
class _Stream:
    """One topic's messages in stamp order: stamps (ns) and decoded messages."""

    topic: str
    stamps: np.ndarray
    msgs: list
    bag_stamps: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


def bag_paths(path: Path) -> list[Path]:
    """The reader paths of a bag given as a rosbag2 folder (or a file in one) or a ROS 1
    ``.bag`` file; a BagError says what else it is."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag (a rosbag2 folder or a ROS 1 .bag file)")
    if path.is_file() and path.suffix == ".bag":
        return [path]
    folder = path if path.is_dir() else path.parent
    if (folder / "metadata.yaml").is_file():
        return [folder]
    raise BagError(f"{path}: not a bag (no metadata.yaml of a rosbag2 folder, not a .bag file)")


def is_bag(path: Path) -> bool:
    try:
        bag_paths(path)
    except BagError:
        return False
    return True


def read_bag(
    path: Path, *, topics: TopicConfig | None = None, profile: str = "stretch"
) -> tuple[dict[str, np.ndarray], RunMetadata]:
    """The run columns (by schema name) and metadata of a bag. ``profile`` gives a recorded
    bag's beam layout, range limits and scan rate (``configs/profiles``); a bag fdd wrote
    keeps its own."""
    cfg = topics or load_topics()
    paths = bag_paths(path)
    streams, storage = _read_streams(paths, cfg)
    if "scan" not in streams:
        have = ", ".join(sorted(s.topic for s in streams.values())) or "none of the mapped ones"
        raise BagError(
            f"{path}: no scans on {cfg.topics.scan} (sensor_msgs/msg/LaserScan); topics read: "
            f"{have}; name the scan topic in a --topics file"
        )
    original = _original_metadata(streams, path)
    sim = (
        SimConfig.model_validate(original.sim_config)
        if original
        else load_sim_config(profile=profile)
    )
    rows = _Rows(streams["scan"].stamps, sim.rates.lidar_hz)
    cols: dict[str, np.ndarray] = {"t": rows.t}
    missing: list[str] = []
    scan = streams["scan"].msgs[0]
    range_max = min(sim.lidar.range_max, float(scan.range_max))
    cols["ranges"] = _ranges(streams["scan"], rows, sim, range_max)
    laser = _laser_mount(streams, cfg)
    tf = _odometry(streams, cfg, rows)
    if tf is None:
        raise BagError(
            f"{path}: no odometry: neither {cfg.topics.odom} nor odom -> base_link in "
            f"{cfg.topics.tf}"
        )
    _put_pose(cols, "tf", tf)
    map_odom = _map_odom(streams, cfg, rows)
    readers = (
        ("map", lambda: None if map_odom is None else compose_rows(map_odom, tf)),
        ("amcl", lambda: _amcl(streams, rows, cols)),
        ("filter", lambda: _filter(streams, rows, cols)),
        ("imu", lambda: _imu(streams, rows, cols)),
        ("cmd", lambda: _cmd(streams, rows, cols)),
        ("wheels", lambda: _wheels(streams, rows, cols, cfg.wheels)),
        ("nav", lambda: _nav(streams, rows, cols)),
        ("gt", lambda: _odometry_topic(streams, "ground_truth", rows, unwrap=False)),
        ("odom", lambda: _odometry_topic(streams, "wheel_odom", rows, unwrap=True)),
        ("collision", lambda: _collision(streams, rows, cols)),
        ("label", lambda: _labels(streams, rows, cols)),
    )
    for group, read in readers:
        got = read()
        if isinstance(got, np.ndarray):
            _put_pose(cols, group, got)
        elif got is None:
            missing += _GROUPS[group]
    grid = _occupancy(streams)
    start = _start_pose(map_odom)
    recorded = {
        "bag": Path(path).name,
        "storage": storage,
        "topics": {k: s.topic for k, s in sorted(streams.items())},
        "missing": sorted(missing),
        "scan": {
            "beams": len(scan.ranges),
            "angle_min": float(scan.angle_min),
            "angle_increment": float(scan.angle_increment),
            "range_min": float(scan.range_min),
            "range_max": float(scan.range_max),
            "rate_hz": rows.scan_rate,
        },
    }
    if grid is not None:
        recorded["map"] = grid_record(grid)
    if laser is not None:
        recorded["laser"] = list(laser)
    if original is not None:
        if original.rows != rows.n:
            raise BagError(f"{path}: {rows.n} scans on the 10 Hz grid, the run had {original.rows}")
        meta = replace(original, recorded=recorded)
    else:
        meta = _recorded_metadata(paths, cfg, sim, rows, start, range_max, recorded)
    return cols, meta


def import_bag(
    path: Path, out: Path, *, topics: TopicConfig | None = None, profile: str = "stretch"
) -> Path:
    """Write the bag at ``path`` as a run file of the dataset ``out`` (and its index); return
    the file. Written atomically; an existing run of that id is refused."""
    cols, meta = read_bag(path, topics=topics, profile=profile)
    dest = run_path(out, meta.scenario, meta.run_id)
    if dest.exists():
        raise FileExistsError(f"{dest} exists; remove it or choose another --out")
    table = to_table({k: v for k, v in cols.items() if k not in CONSTANTS}, meta)
    write_bytes(dest, parquet_bytes(table))
    RunIndex(out).record(
        {
            "run_id": meta.run_id,
            "scenario": meta.scenario,
            "class": meta.cls,
            "profile": meta.profile,
            "index": 0,
            "seed": meta.seed,
            "duration_s": meta.duration_s,
            "rows": meta.rows,
            "contact_rows": meta.contact_rows,
            "status": "ok",
            "end_reason": meta.end_reason,
            "wall_time_s": float("nan"),
            "error": "",
            "config_hash": meta.config_hash,
            "path": str(dest.relative_to(out)),
        }
    )
    return dest


# --- reading the bag ---------------------------------------------------------------------------


def _read_streams(paths: list[Path], cfg: TopicConfig) -> tuple[dict[str, _Stream], str]:
    by_topic = {}
    for key, topic in cfg.topics.model_dump().items():
        by_topic.setdefault(topic, []).append(key)
    try:
        with AnyReader(paths, default_typestore=typestore("humble")) as reader:
            storage = _storage(reader)
            wanted, chosen = [], {}
            for conn in reader.connections:
                for key in by_topic.get(conn.topic, []):
                    msgtype = _ROS1_NAMES.get(conn.msgtype, conn.msgtype)
                    if msgtype not in _ACCEPTED[key]:
                        raise BagError(
                            f"{paths[0]}: topic {conn.topic} is {conn.msgtype}; fdd reads it as "
                            f"{' or '.join(_ACCEPTED[key])}"
                        )
                    wanted.append(conn)
                    chosen.setdefault(key, conn.topic)
            raw: dict[str, list] = {topic: [] for topic in chosen.values()}
            for conn, stamp, data in reader.messages(connections=wanted):
                raw[conn.topic].append((stamp, reader.deserialize(data, conn.msgtype)))
    except (AnyReaderError, Reader1Error, Reader2Error) as exc:
        raise BagError(f"{paths[0]}: unreadable bag ({exc})") from None
    streams = {}
    for key, topic in chosen.items():
        entries = raw[topic]
        if not entries:
            continue
        bag_stamps = np.array([s for s, _ in entries], np.int64)
        msgs = [m for _, m in entries]
        stamps = np.array([_stamp(m, s) for s, m in entries], np.int64)
        streams[key] = _Stream(topic, stamps, msgs, bag_stamps)
    for key in ("scan", "odom", "amcl_pose", "imu", "filter_state"):
        s = streams.get(key)
        if s is not None and (bad := np.flatnonzero(np.diff(s.stamps) <= 0)).size:
            k = int(bad[0]) + 1
            raise BagError(
                f"{paths[0]}: stamps of {s.topic} are not increasing (message {k} at "
                f"{s.stamps[k] / 1e9:.9f} s after {s.stamps[k - 1] / 1e9:.9f} s)"
            )
    return streams, storage


def _storage(reader: AnyReader) -> str:
    if not reader.is2:
        return "rosbag1"
    names = {p.suffix for p in Path(reader.paths[0]).iterdir()}
    return "mcap" if ".mcap" in names else "sqlite3" if ".db3" in names else "rosbag2"


def _stamp(msg, bag_stamp: int) -> int:
    """The header stamp (ns) where the message has one, else when the bag received it."""
    header = getattr(msg, "header", None)
    if header is None:
        return int(bag_stamp)
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


class _Rows:
    """The 10 Hz row grid from the first scan to the last, and each stream's message at it."""

    def __init__(self, scan_stamps: np.ndarray, hz: float):
        self.t0 = int(scan_stamps[0])
        span = (int(scan_stamps[-1]) - self.t0) / 1e9
        self.n = int(np.floor(span * hz + 1e-6)) + 1
        self.t = np.arange(self.n) / hz
        self.stamps = self.t0 + np.rint(self.t * 1e9).astype(np.int64)
        self.scan_rate = float((len(scan_stamps) - 1) / span) if span > 0 else 0.0

    def latest(self, stamps: np.ndarray) -> np.ndarray:
        """Per row, the index of the latest message stamped at or before it (-1: none yet)."""
        return np.searchsorted(stamps, self.stamps, side="right") - 1

    def arrived(self, stamps: np.ndarray) -> np.ndarray:
        """Per row, whether a message was stamped since the previous row."""
        k = self.latest(stamps)
        return np.diff(np.r_[-1, k]) > 0


def _take(stream: _Stream, rows: _Rows, fn, width: int) -> np.ndarray:
    """``fn(msg)`` (a tuple of ``width`` floats) as of every row; NaN before the first."""
    values = np.array([fn(m) for m in stream.msgs], dtype=np.float64).reshape(-1, width)
    k = rows.latest(stream.stamps)
    out = np.where((k >= 0)[:, None], values[np.maximum(k, 0)], np.nan)
    return out


def _pose_of(p) -> tuple[float, float, float]:
    q = p.orientation
    return p.position.x, p.position.y, yaw_from_quat((q.w, q.x, q.y, q.z))


def _put_pose(cols: dict, prefix: str, pose: np.ndarray) -> None:
    for k, axis in enumerate(("x", "y", "yaw")):
        cols[f"{prefix}_{axis}"] = pose[:, k]


def _unwrap_yaw(pose: np.ndarray) -> np.ndarray:
    ok = np.isfinite(pose[:, 2])
    pose[ok, 2] = np.unwrap(pose[ok, 2])
    return pose


# --- the columns -------------------------------------------------------------------------------

_GROUPS = {
    "map": ["map_x", "map_y", "map_yaw"],
    "amcl": [
        "amcl_x",
        "amcl_y",
        "amcl_yaw",
        "amcl_cov_xx",
        "amcl_cov_xy",
        "amcl_cov_yy",
        "amcl_cov_yaw",
        "amcl_cov_trace",
    ],
    "filter": [
        "particle_count",
        "particle_mean_x",
        "particle_mean_y",
        "particle_mean_yaw",
        "particle_std_x",
        "particle_std_y",
        "particle_std_yaw",
        "n_eff",
        "n_clusters",
        "amcl_updated",
    ],
    "imu": ["imu_acc_x", "imu_acc_y", "imu_acc_z", "imu_gyro_z"],
    "cmd": ["cmd_v", "cmd_w"],
    "wheels": ["wheel_rate_left", "wheel_rate_right"],
    "nav": [
        "nav_state",
        "goal_index",
        "goals_reached",
        "goal_x",
        "goal_y",
        "cmd_wheel_left",
        "cmd_wheel_right",
    ],
    "gt": ["gt_x", "gt_y", "gt_yaw"],
    "odom": ["odom_x", "odom_y", "odom_yaw"],
    "collision": ["collision"],
    "label": ["label", "labels", "fault_active", "fault_magnitude"],
}


def _ranges(stream: _Stream, rows: _Rows, sim: SimConfig, range_max: float) -> np.ndarray:
    """(rows, n_logged) float32: each row's scan at the logged beams' angles."""
    lidar = sim.lidar
    target = beam_angles(lidar.n_beams)[logged_indices(lidar.n_beams, lidar.n_logged)]
    k = np.maximum(rows.latest(stream.stamps), 0)
    out = np.empty((rows.n, lidar.n_logged), np.float32)
    layouts: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
    for j in np.unique(k):
        msg = stream.msgs[j]
        r = np.asarray(msg.ranges, dtype=np.float32)
        key = (len(r), float(msg.angle_min), float(msg.angle_increment))
        if key not in layouts:
            layouts[key] = _beam_map(len(r), msg.angle_min, msg.angle_increment, target)
        idx, inside = layouts[key]
        v = r[idx]
        bad = (
            ~inside | ~np.isfinite(v) | (v < max(msg.range_min, lidar.range_min)) | (v > range_max)
        )
        out[k == j] = np.where(bad, np.float32(lidar.r_inf), v)
    return out


def _beam_map(n: int, angle_min: float, inc: float, target: np.ndarray):
    """For every target angle the nearest beam of a scan, and whether one lies within half a
    step of it (a scan of less than 360 degrees leaves the rest without)."""
    if n == 0 or inc == 0:
        return np.zeros(len(target), np.int64), np.zeros(len(target), bool)
    off = np.mod(target - angle_min + np.pi, 2 * np.pi) - np.pi  # in [-pi, pi)
    if inc < 0:
        off, inc = -off, -inc
    pos = np.where(off < -inc / 2, off + 2 * np.pi, off) / inc
    idx = np.rint(pos).astype(np.int64)
    inside = (idx >= 0) & (idx < n) & (np.abs(pos - idx) <= 0.5 + 1e-6)
    return np.clip(idx, 0, n - 1), inside


def _transforms(streams: dict, key: str, parent: str, child: str):
    """(stamps, poses) of one parent -> child transform in a TF topic, in stamp order."""
    s = streams.get(key)
    if s is None:
        return None
    stamps, poses = [], []
    for msg in s.msgs:
        for tr in msg.transforms:
            if tr.header.frame_id.lstrip("/") == parent and tr.child_frame_id.lstrip("/") == child:
                q, v = tr.transform.rotation, tr.transform.translation
                stamps.append(_stamp(tr, 0))
                poses.append((v.x, v.y, yaw_from_quat((q.w, q.x, q.y, q.z))))
    if not stamps:
        return None
    order = np.argsort(np.array(stamps), kind="stable")
    return np.array(stamps, np.int64)[order], np.array(poses, np.float64)[order]


def _as_of(rows: _Rows, stamps: np.ndarray, values: np.ndarray) -> np.ndarray:
    k = rows.latest(stamps)
    return np.where((k >= 0)[:, None], values[np.maximum(k, 0)], np.nan)


def _odometry(streams: dict, cfg: TopicConfig, rows: _Rows) -> np.ndarray | None:
    """The published odom -> base_link: ``/odom``, else the TF, yaw unwrapped."""
    got = _odometry_topic(streams, "odom", rows, unwrap=True)
    if got is not None:
        return got
    tr = _transforms(streams, "tf", cfg.frames.odom, cfg.frames.base)
    return None if tr is None else _unwrap_yaw(_as_of(rows, *tr))


def _odometry_topic(streams: dict, key: str, rows: _Rows, *, unwrap: bool) -> np.ndarray | None:
    s = streams.get(key)
    if s is None:
        return None
    pose = _take(s, rows, lambda m: _pose_of(m.pose.pose), 3)
    return _unwrap_yaw(pose) if unwrap else pose


def _map_odom(streams: dict, cfg: TopicConfig, rows: _Rows) -> np.ndarray | None:
    tr = _transforms(streams, "tf", cfg.frames.map, cfg.frames.odom)
    return None if tr is None else _as_of(rows, *tr)


def _laser_mount(streams: dict, cfg: TopicConfig) -> tuple[float, float, float] | None:
    for key in ("tf_static", "tf"):
        tr = _transforms(streams, key, cfg.frames.base, cfg.frames.laser)
        if tr is not None:
            return tuple(float(v) for v in tr[1][0])
    return None


def _occupancy(streams: dict) -> OccupancyGrid | None:
    s = streams.get("map")
    if s is None:
        return None
    msg = s.msgs[-1]
    info = msg.info
    o = info.origin
    if abs(_pose_of(o)[2]) > 1e-9:
        raise BagError(
            f"{s.topic}: a rotated map (origin yaw {_pose_of(o)[2]:.3f} rad) is not supported"
        )
    cells = np.asarray(msg.data, dtype=np.int8).reshape(info.height, info.width)
    data = np.where(cells >= OCCUPIED_THRESHOLD, OCCUPIED, FREE).astype(np.uint8)
    return OccupancyGrid(data, (float(o.position.x), float(o.position.y)), float(info.resolution))


def _columns(streams, key, rows, cols, names: tuple[str, ...], read) -> bool | None:
    """``read(msg)`` (a value per name) of the ``key`` stream as of every row into ``cols``;
    None when the bag has no such stream."""
    s = streams.get(key)
    if s is None:
        return None
    v = _take(s, rows, read, len(names))
    for k, name in enumerate(names):
        cols[name] = v[:, k].astype(np.int32) if name in _COUNTS else v[:, k]
    return True


_COUNTS = ("particle_count", "n_clusters")


def _amcl(streams, rows, cols) -> bool | None:
    def read(m):
        c = m.pose.covariance
        return (*_pose_of(m.pose.pose), c[0], c[1], c[7], c[35])

    names = (
        "amcl_x",
        "amcl_y",
        "amcl_yaw",
        "amcl_cov_xx",
        "amcl_cov_xy",
        "amcl_cov_yy",
        "amcl_cov_yaw",
    )
    if _columns(streams, "amcl_pose", rows, cols, names, read) is None:
        return None
    cols["amcl_cov_trace"] = cols["amcl_cov_xx"] + cols["amcl_cov_yy"] + cols["amcl_cov_yaw"]
    return True


def _filter(streams, rows, cols) -> bool | None:
    fields = (
        "particle_count",
        "mean_x",
        "mean_y",
        "mean_yaw",
        "std_x",
        "std_y",
        "std_yaw",
        "n_eff",
        "n_clusters",
    )
    names = tuple(f if f in (*_COUNTS, "n_eff") else f"particle_{f}" for f in fields)
    read = lambda m: tuple(getattr(m, f) for f in fields)  # noqa: E731
    if _columns(streams, "filter_state", rows, cols, names, read) is None:
        return None
    cols["amcl_updated"] = rows.arrived(streams["filter_state"].stamps)
    return True


def _imu(streams, rows, cols) -> bool | None:
    def read(m):
        a = m.linear_acceleration
        return a.x, a.y, a.z, m.angular_velocity.z

    names = ("imu_acc_x", "imu_acc_y", "imu_acc_z", "imu_gyro_z")
    return _columns(streams, "imu", rows, cols, names, read)


def _cmd(streams, rows, cols) -> bool | None:
    def read(m):
        tw = getattr(m, "twist", m)  # TwistStamped carries the Twist inside
        return tw.linear.x, tw.angular.z

    return _columns(streams, "cmd_vel", rows, cols, ("cmd_v", "cmd_w"), read)


def _wheels(streams, rows, cols, names: list[str]) -> bool | None:
    s = streams.get("joint_states")
    if s is None:
        return None

    def read(m):
        out = []
        for name in names:
            ok = name in m.name and len(m.velocity) == len(m.name)
            out.append(float(m.velocity[list(m.name).index(name)]) if ok else np.nan)
        return tuple(out)

    v = _take(s, rows, read, 2)
    if np.isnan(v).all():
        return None
    cols["wheel_rate_left"], cols["wheel_rate_right"] = v[:, 0], v[:, 1]
    return True


def _nav(streams, rows, cols) -> bool | None:
    fields = (
        "goal_index",
        "goals_reached",
        "goal_x",
        "goal_y",
        "wheel_cmd_left",
        "wheel_cmd_right",
    )
    names = ("goal_index", "goals_reached", "goal_x", "goal_y", "cmd_wheel_left", "cmd_wheel_right")
    read = lambda m: tuple(getattr(m, f) for f in fields)  # noqa: E731
    if _columns(streams, "nav_state", rows, cols, names, read) is None:
        return None
    s = streams["nav_state"]
    modes = np.array([m.mode for m in s.msgs], dtype=object)
    cols["nav_state"] = modes[np.maximum(rows.latest(s.stamps), 0)]
    for name in ("goal_index", "goals_reached"):
        cols[name] = cols[name].astype(np.int32)
    return True


def _collision(streams, rows, cols) -> bool | None:
    if _columns(streams, "collision", rows, cols, ("collision",), lambda m: (m.data,)) is None:
        return None
    cols["collision"] = cols["collision"] > 0.5
    return True


def _labels(streams, rows, cols) -> bool | None:
    s = streams.get("label")
    if s is None:
        return None
    try:
        values = [json.loads(m.data) for m in s.msgs]
        k = np.maximum(rows.latest(s.stamps), 0)
        picked = [values[j] for j in k]
        cols["label"] = np.array([v["label"] for v in picked], dtype=object)
        labels = np.empty(rows.n, dtype=object)
        labels[:] = [tuple(v["labels"]) for v in picked]
        cols["labels"] = labels
        cols["fault_active"] = np.array([bool(v["fault_active"]) for v in picked])
        cols["fault_magnitude"] = np.array([float(v["fault_magnitude"]) for v in picked])
    except (ValueError, KeyError, TypeError) as exc:
        raise BagError(f"{s.topic}: not fdd's label JSON ({exc})") from None
    return True


# --- the metadata ------------------------------------------------------------------------------


def _original_metadata(streams: dict, path: Path) -> RunMetadata | None:
    s = streams.get("run")
    if s is None:
        return None
    try:
        kv = json.loads(s.msgs[-1].data)
        return RunMetadata.from_parquet({k.encode(): v.encode() for k, v in kv.items()}, str(path))
    except (ValueError, AttributeError) as exc:
        raise BagError(f"{path}: {s.topic} is not fdd run metadata ({exc})") from None


def _start_pose(map_odom: np.ndarray | None) -> list[float]:
    """The odom frame in the map: AMCL's first map -> odom, else the identity."""
    if map_odom is None or not np.isfinite(map_odom).all(axis=1).any():
        return [0.0, 0.0, 0.0]
    first = map_odom[np.isfinite(map_odom).all(axis=1)][0]
    return [float(v) for v in first]


def _recorded_metadata(paths, cfg, sim, rows, start, range_max, recorded) -> RunMetadata:
    digest = hashlib.sha256()
    files = sorted(p for base in paths for p in ([base] if base.is_file() else base.iterdir()))
    for f in files:
        digest.update(f.name.encode())
        digest.update(f.read_bytes())
    digest.update(json.dumps(cfg.model_dump(), sort_keys=True).encode())
    digest.update(sim.profile.encode())
    dump = sim.model_dump(mode="json")
    dump["room"]["start_pose"] = start
    dump["lidar"]["range_max"] = range_max
    name = paths[0].stem if paths[0].is_file() else paths[0].name
    run_id = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)
    return RunMetadata(
        run_id=run_id,
        scenario=RECORDED_SCENARIO,
        cls=UNKNOWN_CLASS,
        seed=0,
        layout_seed=None,
        duration_s=float(rows.t[-1]),
        rows=rows.n,
        end_reason="bag_end",
        contact_rows=0,
        goals=[],
        goals_reached=0,
        goals_abandoned=0,
        room={},
        config_hash=digest.hexdigest()[:16],
        scenario_config={},
        sim_config=dump,
        faults=[],
        provenance=provenance(),
        recorded=recorded,
    )
