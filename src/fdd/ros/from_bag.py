"""``fdd import``: a recorded bag (rosbag2 in SQLite3 or MCAP, or ROS 1) as a run file.

Rows are a 10 Hz grid from the first scan to the last (the simulator's scan rate), each
with the latest scan stamped up to half a period after its grid time; every other topic is
read as of that scan's stamp (its latest message stamped at or before it), so a bag at other
rates lines up the same way. Header stamps say when the data was taken, not when it was
published (AMCL's pose carries its scan's stamp but comes later), so on a robot's bag this
is what the data was, a little ahead of what a live diagnoser would have had.

Scans of any beam count and field of view are resampled by angle to the logged beams (the
nearest beam; r_inf where no beam lies within half a beam step, where the reading is
non-finite or outside the scan's own [range_min, range_max]). Yaws read from quaternions are
unwrapped where the schema's are.

A bag that ``fdd export`` wrote (it carries ``/fdd/run``) comes back as the same run, with its
map and laser mount taken from the bag's ``/map`` and ``/tf_static``. A bag from a robot has
no ground truth, labels or fdd internals: those columns are null, named in the metadata's
``recorded.missing``, and the run is diagnosed, not trained on.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import replace
from functools import cached_property
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as Reader1Error
from rosbags.rosbag2 import ReaderError as Reader2Error

from fdd import rep117
from fdd.config.sim import SimConfig, load_sim_config
from fdd.config.topics import TopicConfig, load_topics
from fdd.dataset.schema import CONSTANTS, SCHEMA_VERSION, RunMetadata, to_table
from fdd.dataset.store import RunIndex, parquet_bytes, run_path, write_bytes
from fdd.errors import DataContractError
from fdd.provenance import provenance
from fdd.ros import cdr
from fdd.ros.integrity import mcap_problem
from fdd.ros.messages import COUNTS, FILTER_COLUMNS, NAV_COLUMNS, typestore
from fdd.se2 import compose_rows, quaternion_yaw
from fdd.sim.lidar import logged_grid, nearest_beams
from fdd.sim.occupancy import FREE, OCCUPIED, OccupancyGrid, grid_record

RECORDED_SCENARIO = "recorded"
UNKNOWN_CLASS = "unknown"
_ACCEPTED = {  # topic key -> message types read from it
    "scan": ("sensor_msgs/msg/LaserScan",),
    "scan_raw": ("sensor_msgs/msg/LaserScan",),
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


class _Stream:
    """One topic's messages in bag order: raw CDR (rosbag2) or decoded (ROS 1) messages,
    their stamps, and their fields as arrays: from one numpy view when every message shares
    the first one's byte layout (``fdd.ros.cdr``), else decoded one by one."""

    def __init__(self, topic: str, msgtype: str, bag_stamps, *, raws=None, store=None, msgs=None):
        self.topic, self.msgtype = topic, msgtype
        self.bag_stamps = np.asarray(bag_stamps, np.int64)
        self._raws, self._store = raws, store
        if msgs is not None:
            self.msgs = msgs

    def __len__(self) -> int:
        return len(self.bag_stamps)

    def _decode(self, raw: bytes):
        return self._store.deserialize_cdr(raw, self.msgtype)

    @cached_property
    def msgs(self) -> list:
        return [self._decode(r) for r in self._raws]

    @cached_property
    def first(self):
        return self._decode(self._raws[0]) if self._raws is not None else self.msgs[0]

    @cached_property
    def last(self):
        return self._decode(self._raws[-1]) if self._raws is not None else self.msgs[-1]

    @cached_property
    def _block(self) -> tuple[np.ndarray, cdr.Layout] | None:
        if self._raws is None:
            return None
        try:
            first = cdr.layout(self._store, self.msgtype, self.first)
        except KeyError:  # a field type the layout does not model (wstring): one by one
            return None
        block = cdr.stack(self._raws, first)
        if block is None:
            return None
        for path in first.fields:  # the layout read back equals the decoder's first and last
            ends = cdr.column(block[[0, -1]], first, path)
            want = np.array([cdr.field_of(self.first, path), cdr.field_of(self.last, path)])
            if not np.array_equal(np.asarray(ends, dtype=want.dtype), want, equal_nan=True):
                return None
        return block, first

    @property
    def uniform(self) -> bool:
        """Every message has the first one's layout: same strings, same array lengths."""
        return self._block is not None

    def values(self, paths: tuple[str, ...]) -> np.ndarray:
        """(messages, len(paths)) float64 of scalar fields (dotted paths, list indices as
        numbers)."""
        if self._block is not None:
            block, first = self._block
            return np.column_stack([cdr.column(block, first, p).astype(np.float64) for p in paths])
        return np.array(
            [[cdr.field_of(m, p) for p in paths] for m in self.msgs], np.float64
        ).reshape(len(self), len(paths))

    def array(self, path: str) -> np.ndarray | None:
        """(messages, count) of an array field when every message has one of one length."""
        if self._block is not None:
            block, first = self._block
            return cdr.column(block, first, path)
        return None

    @cached_property
    def stamps(self) -> np.ndarray:
        """Header stamps (ns) where the type has a header, else when the bag received them."""
        if not hasattr(self.first, "header"):
            return self.bag_stamps
        v = self.values(("header.stamp.sec", "header.stamp.nanosec")).astype(np.int64)
        stamps = v[:, 0] * 1_000_000_000 + v[:, 1]
        if len(stamps) > 1 and not stamps.any():  # an unstamped header (teleop TwistStamped)
            return self.bag_stamps
        return stamps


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
    path: Path, *, topics: TopicConfig | None = None, profile: str | None = None
) -> tuple[dict[str, np.ndarray], RunMetadata]:
    """The run columns (by schema name) and metadata of a bag. ``profile`` (default: the
    topic config's) gives a recorded bag's beam layout, range limits and scan rate
    (``configs/profiles``); a bag fdd wrote keeps its own."""
    cfg = topics or load_topics()
    paths = bag_paths(path)
    streams, storage = _read_streams(paths, cfg)
    if "scan" not in streams:
        have = ", ".join(sorted(s.topic for s in streams.values())) or "none of the mapped ones"
        raise BagError(
            f"{path}: no scans on {cfg.topics.scan} or {cfg.topics.scan_raw} "
            f"(sensor_msgs/msg/LaserScan); topics read: "
            f"{have}; name the scan topic in a --topics file"
        )
    original = _original_metadata(streams, path)
    sim = (
        SimConfig.model_validate(original.sim_config)
        if original
        else load_sim_config(profile=profile or cfg.profile)
    )
    rows = _Rows(streams["scan"].stamps, sim.rates.row_hz)
    cols: dict[str, np.ndarray] = {"t": rows.t}
    missing: list[str] = []
    scan = streams["scan"].first
    range_max = min(sim.lidar.range_max, float(scan.range_max))
    cols["ranges"], cols["range_code"] = _ranges(streams["scan"], rows, sim, range_max)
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
    grid = _occupancy(streams, cfg.occupied_threshold)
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
        # the file written now is this schema's, whatever the exported run's was
        meta = replace(original, recorded=recorded, schema_version=SCHEMA_VERSION)
    else:
        meta = _recorded_metadata(paths, cfg, sim, rows, start, range_max, recorded)
    return cols, meta


def import_bag(
    path: Path, out: Path, *, topics: TopicConfig | None = None, profile: str | None = None
) -> Path:
    """Write the bag at ``path`` as a run file of the dataset ``out`` (and its index); return
    the file. Written atomically; an existing run of that id is refused."""
    cols, meta = read_bag(path, topics=topics, profile=profile)
    dest = run_path(out, meta.scenario, meta.run_id)
    if dest.exists():
        raise FileExistsError(f"{dest} exists; remove it or choose another --out")
    table = to_table({k: v for k, v in cols.items() if k not in CONSTANTS}, meta)
    write_bytes(dest, parquet_bytes(table))
    index = RunIndex(out)
    index.record(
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
    index.flush()
    return dest


# --- reading the bag ---------------------------------------------------------------------------


def _read_streams(paths: list[Path], cfg: TopicConfig) -> tuple[dict[str, _Stream], str]:
    for folder in paths:
        for file in sorted(Path(folder).glob("*.mcap")) if Path(folder).is_dir() else []:
            if problem := mcap_problem(file):
                raise BagError(f"{file}: unreadable bag ({problem})")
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
                    if conn not in wanted:  # one topic may serve two keys
                        wanted.append(conn)
                    chosen.setdefault(key, conn.topic)
            raw: dict[str, list] = {topic: [] for topic in chosen.values()}
            types = {conn.topic: conn.msgtype for conn in wanted}
            for conn, stamp, data in reader.messages(connections=wanted):
                item = data if reader.is2 else reader.deserialize(data, conn.msgtype)
                raw[conn.topic].append((stamp, item))
            store = reader.typestore
            is2 = reader.is2
    except (AnyReaderError, Reader1Error, Reader2Error) as exc:
        raise BagError(f"{paths[0]}: unreadable bag ({exc})") from None
    streams = {}
    for key, topic in chosen.items():
        entries = raw[topic]
        if not entries:
            continue
        bag_stamps = [s for s, _ in entries]
        items = [m for _, m in entries]
        msgtype = _ROS1_NAMES.get(types[topic], types[topic])
        if is2:
            streams[key] = _Stream(topic, types[topic], bag_stamps, raws=items, store=store)
        else:
            streams[key] = _Stream(topic, msgtype, bag_stamps, msgs=items)
    raw = streams.pop("scan_raw", None)
    if "scan" not in streams and raw is not None:  # no filtered scan: the driver's own
        streams["scan"] = raw
    for s in streams.values():
        if (bad := np.flatnonzero(np.diff(s.stamps) <= 0)).size:
            # Refused, not merged: a row takes its topic's latest message by stamp, so two
            # messages of one stamp (a driver that stamps a burst at once) leave no latest
            # one, and keeping either would decide for the data.
            k = int(bad[0]) + 1
            why = (
                "two messages with one stamp; fdd reads each topic's latest message by stamp, "
                "so a repeated stamp is ambiguous"
                if s.stamps[k] == s.stamps[k - 1]
                else "a stamp that goes back"
            )
            raise BagError(
                f"{paths[0]}: stamps of {s.topic} are not increasing (message {k} at "
                f"{s.stamps[k] / 1e9:.9f} s after {s.stamps[k - 1] / 1e9:.9f} s: {why})"
            )
    return streams, storage


def _storage(reader: AnyReader) -> str:
    if not reader.is2:
        return "rosbag1"
    names = {p.suffix for p in Path(reader.paths[0]).iterdir()}
    return "mcap" if ".mcap" in names else "sqlite3" if ".db3" in names else "rosbag2"


def _stamp(header) -> int:
    return int(header.stamp.sec) * 1_000_000_000 + int(header.stamp.nanosec)


class _Rows:
    """The 10 Hz row grid from the first scan to the last. Each row takes the latest scan
    stamped up to half a period after its grid time (a driver's scans jitter about the
    grid), and every other topic as of that scan's stamp."""

    def __init__(self, scan_stamps: np.ndarray, hz: float):
        self.t0 = int(scan_stamps[0])
        span = (int(scan_stamps[-1]) - self.t0) / 1e9
        self.n = int(np.floor(span * hz + 0.5)) + 1
        self.t = np.arange(self.n) / hz
        grid = self.t0 + np.rint(self.t * 1e9).astype(np.int64)
        half = round(0.5e9 / hz)
        scan = np.searchsorted(scan_stamps, grid + half, side="right") - 1
        self.stamps = scan_stamps[scan]  # each row's scan, the time the row is read at
        self.scan_rate = float((len(scan_stamps) - 1) / span) if span > 0 else 0.0

    def latest(self, stamps: np.ndarray) -> np.ndarray:
        """Per row, the index of the latest message stamped at or before it (-1: none yet)."""
        return np.searchsorted(stamps, self.stamps, side="right") - 1

    def arrived(self, stamps: np.ndarray) -> np.ndarray:
        """Per row, whether a message was stamped since the previous row."""
        k = self.latest(stamps)
        return np.diff(np.r_[-1, k]) > 0


def _take(stream: _Stream, rows: _Rows, paths: tuple[str, ...]) -> np.ndarray:
    """The fields ``paths`` as of every row; NaN before the first message."""
    return _as_of(rows, stream.stamps, stream.values(paths))


def _pose_paths(prefix: str) -> tuple[str, ...]:
    return tuple(
        f"{prefix}.{p}"
        for p in (
            "position.x",
            "position.y",
            "orientation.w",
            "orientation.x",
            "orientation.y",
            "orientation.z",
        )
    )


def _poses(v: np.ndarray) -> np.ndarray:
    """(x, y, w, qx, qy, qz) columns as (x, y, yaw)."""
    return np.column_stack([v[:, 0], v[:, 1], quaternion_yaw(*v[:, 2:6].T)])


def _pose_of(p) -> tuple[float, float, float]:
    q = p.orientation
    return p.position.x, p.position.y, float(quaternion_yaw(q.w, q.x, q.y, q.z))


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
    "filter": [*FILTER_COLUMNS.values(), "amcl_updated"],
    "imu": ["imu_acc_x", "imu_acc_y", "imu_acc_z", "imu_gyro_z"],
    "cmd": ["cmd_v", "cmd_w"],
    "wheels": ["wheel_rate_left", "wheel_rate_right"],
    "nav": ["nav_state", *NAV_COLUMNS.values()],
    "gt": ["gt_x", "gt_y", "gt_yaw"],
    "odom": ["odom_x", "odom_y", "odom_yaw"],
    "collision": ["collision"],
    "label": ["label", "labels", "fault_active", "fault_magnitude"],
}


def _ranges(
    stream: _Stream, rows: _Rows, sim: SimConfig, range_max: float
) -> tuple[np.ndarray, np.ndarray]:
    """(rows, n_logged) float32 ranges and uint8 REP 117 codes: each row's scan at the logged
    beams' angles; no measurement is r_inf, its code what the scan said (``rep117.read``),
    INVALID where no beam of the scan points."""
    lidar = sim.lidar
    target = logged_grid(lidar)
    k = np.maximum(rows.latest(stream.stamps), 0)
    limits = stream.values(("angle_min", "angle_increment", "range_min"))
    block = stream.array("ranges")  # (messages, beams) when every scan has as many
    out = np.empty((rows.n, lidar.n_logged), np.float32)
    codes = np.empty((rows.n, lidar.n_logged), np.uint8)
    used = np.unique(k)
    scans = {
        j: (block[j] if block is not None else np.asarray(stream.msgs[j].ranges, np.float32))
        for j in used
    }
    groups: dict[tuple, list[int]] = {}
    for j in used:
        groups.setdefault((len(scans[j]), *limits[j]), []).append(j)
    r_inf = np.float32(lidar.r_inf)
    for (n, angle_min, inc, range_min), members in groups.items():
        idx, inside = nearest_beams(n, angle_min, inc, target)
        picked = np.stack([scans[j] for j in members])[:, idx]
        code = rep117.read(picked, max(float(range_min), lidar.range_min), range_max)
        code[:, ~inside] = rep117.INVALID
        values = np.where(code == rep117.RETURN, picked, r_inf)
        at = np.searchsorted(np.asarray(members), k)
        hit = np.isin(k, members)
        out[hit] = values[at[hit]]
        codes[hit] = code[at[hit]]
    return out, codes


def _transforms(streams: dict, key: str, parent: str, child: str):
    """(stamps, poses) of one parent -> child transform in a TF topic, in stamp order."""
    s = streams.get(key)
    if s is None:
        return None

    def match(tr) -> bool:
        return tr.header.frame_id.lstrip("/") == parent and tr.child_frame_id.lstrip("/") == child

    if s.uniform:  # every message carries the same transforms in the same order
        k = next((k for k, tr in enumerate(s.first.transforms) if match(tr)), None)
        if k is None:
            return None
        base = f"transforms.{k}"
        v = s.values(
            (
                f"{base}.header.stamp.sec",
                f"{base}.header.stamp.nanosec",
                f"{base}.transform.translation.x",
                f"{base}.transform.translation.y",
                f"{base}.transform.rotation.w",
                f"{base}.transform.rotation.x",
                f"{base}.transform.rotation.y",
                f"{base}.transform.rotation.z",
            )
        )
        stamps = v[:, 0].astype(np.int64) * 1_000_000_000 + v[:, 1].astype(np.int64)
        poses = _poses(v[:, 2:])
    else:
        found = [
            (_stamp(tr.header), _pose_of_transform(tr))
            for m in s.msgs
            for tr in m.transforms
            if match(tr)
        ]
        if not found:
            return None
        stamps = np.array([a for a, _ in found], np.int64)
        poses = np.array([b for _, b in found], np.float64)
    order = np.argsort(stamps, kind="stable")
    return stamps[order], poses[order]


def _pose_of_transform(tr) -> tuple[float, float, float]:
    v, q = tr.transform.translation, tr.transform.rotation
    return v.x, v.y, float(quaternion_yaw(q.w, q.x, q.y, q.z))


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
    pose = _poses(_take(s, rows, _pose_paths("pose.pose")))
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


def _occupancy(streams: dict, threshold: int) -> OccupancyGrid | None:
    s = streams.get("map")
    if s is None:
        return None
    msg = s.last
    info = msg.info
    o = info.origin
    if abs(_pose_of(o)[2]) > 1e-9:
        raise BagError(
            f"{s.topic}: a rotated map (origin yaw {_pose_of(o)[2]:.3f} rad) is not supported"
        )
    cells = np.asarray(msg.data, dtype=np.int8).reshape(info.height, info.width)
    data = np.where(cells >= threshold, OCCUPIED, FREE).astype(np.uint8)
    # The message's float32 resolution read back as the shortest decimal it holds (the map
    # yaml's 0.05, not 0.0500000007): every distance on the map scales with it.
    resolution = float(str(np.float32(info.resolution)))
    return OccupancyGrid(data, (float(o.position.x), float(o.position.y)), resolution)


def _columns(streams, key, rows, cols, names: tuple[str, ...], paths: tuple[str, ...]):
    """The fields ``paths`` of the ``key`` stream as of every row into ``cols`` as ``names``;
    None when the bag has no such stream."""
    s = streams.get(key)
    if s is None:
        return None
    v = _take(s, rows, paths)
    for k, name in enumerate(names):
        cols[name] = v[:, k].astype(np.int32) if name in COUNTS else v[:, k]
    return True


def _amcl(streams, rows, cols) -> bool | None:
    s = streams.get("amcl_pose")
    if s is None:
        return None
    v = _take(
        s, rows, _pose_paths("pose.pose") + tuple(f"pose.covariance.{i}" for i in (0, 1, 7, 35))
    )
    pose = _poses(v[:, :6])
    names = _GROUPS["amcl"][:-1]  # the trace is their sum, below
    for k, name in enumerate(names):
        cols[name] = pose[:, k] if k < 3 else v[:, 6 + k - 3]
    cols["amcl_cov_trace"] = cols["amcl_cov_xx"] + cols["amcl_cov_yy"] + cols["amcl_cov_yaw"]
    return True


def _filter(streams, rows, cols) -> bool | None:
    fields, names = tuple(FILTER_COLUMNS), tuple(FILTER_COLUMNS.values())
    if _columns(streams, "filter_state", rows, cols, names, fields) is None:
        return None
    cols["amcl_updated"] = rows.arrived(streams["filter_state"].stamps)
    return True


def _imu(streams, rows, cols) -> bool | None:
    names = ("imu_acc_x", "imu_acc_y", "imu_acc_z", "imu_gyro_z")
    paths = (
        "linear_acceleration.x",
        "linear_acceleration.y",
        "linear_acceleration.z",
        "angular_velocity.z",
    )
    return _columns(streams, "imu", rows, cols, names, paths)


def _cmd(streams, rows, cols) -> bool | None:
    s = streams.get("cmd_vel")
    if s is None:
        return None
    inner = "twist." if s.msgtype.endswith("TwistStamped") else ""  # it carries a Twist
    paths = (f"{inner}linear.x", f"{inner}angular.z")
    return _columns(streams, "cmd_vel", rows, cols, ("cmd_v", "cmd_w"), paths)


def _wheels(streams, rows, cols, names: list[str]) -> bool | None:
    s = streams.get("joint_states")
    if s is None:
        return None
    if s.uniform:  # the same joints in the same order in every message
        joints = list(s.first.name)
        if not all(n in joints for n in names) or len(s.first.velocity) != len(joints):
            return None
        paths = tuple(f"velocity.{joints.index(n)}" for n in names)
        v = _take(s, rows, paths)
    else:

        def rate(m, name):
            ok = name in m.name and len(m.velocity) == len(m.name)
            return float(m.velocity[list(m.name).index(name)]) if ok else np.nan

        values = np.array([[rate(m, n) for n in names] for m in s.msgs], np.float64)
        v = _as_of(rows, s.stamps, values)
    if np.isnan(v).all():
        return None
    cols["wheel_rate_left"], cols["wheel_rate_right"] = v[:, 0], v[:, 1]
    return True


def _nav(streams, rows, cols) -> bool | None:
    fields, names = tuple(NAV_COLUMNS), tuple(NAV_COLUMNS.values())
    if _columns(streams, "nav_state", rows, cols, names, fields) is None:
        return None
    s = streams["nav_state"]
    k = np.maximum(rows.latest(s.stamps), 0)
    if s.uniform:  # one mode throughout
        cols["nav_state"] = np.full(rows.n, s.first.mode, dtype=object)
    else:
        cols["nav_state"] = np.array([m.mode for m in s.msgs], dtype=object)[k]
    return True


def _collision(streams, rows, cols) -> bool | None:
    if _columns(streams, "collision", rows, cols, ("collision",), ("data",)) is None:
        return None
    cols["collision"] = cols["collision"] > 0.5
    return True


def _labels(streams, rows, cols) -> bool | None:
    s = streams.get("label")
    if s is None:
        return None
    try:
        values = [json.loads(m.data) for m in s.msgs]  # JSON strings differ: no one layout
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
        kv = json.loads(s.last.data)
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
