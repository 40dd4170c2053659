"""The message types fdd writes and reads, and the conversions every topic shares.

Standard types come from rosbags' typestore of the chosen distro. What no standard message
carries (AMCL's particle-set statistics, the navigator's mode and goals) goes in two small
types of our own, ``fdd_msgs/msg/FilterState`` and ``fdd_msgs/msg/NavState``; their
definitions travel inside every bag (MCAP schema records, rosbag2 metadata), so Foxglove and
any ROS 2 reader decode them without a package installed.
"""

from __future__ import annotations

from functools import cache

import numpy as np
from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

DISTROS = {"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY}

FILTER_STATE = "fdd_msgs/msg/FilterState"
NAV_STATE = "fdd_msgs/msg/NavState"
_DEFINITIONS = {
    FILTER_STATE: """\
# fdd's AMCL particle set after a filter update; published on every update only.
std_msgs/Header header
int32 particle_count
float64 mean_x
float64 mean_y
float64 mean_yaw
float64 std_x
float64 std_y
float64 std_yaw
float64 n_eff
int32 n_clusters
""",
    NAV_STATE: """\
# fdd's navigator at a scan: its mode (navigate, spin, backup), its goal and what it asked
# of the wheels (surface speeds in m/s after the wheel limits).
std_msgs/Header header
string mode
int32 goal_index
int32 goals_reached
float64 goal_x
float64 goal_y
float64 wheel_cmd_left
float64 wheel_cmd_right
""",
}


# Run columns carried by fdd's two messages: field -> column.
FILTER_COLUMNS = {
    "particle_count": "particle_count", "mean_x": "particle_mean_x",
    "mean_y": "particle_mean_y", "mean_yaw": "particle_mean_yaw", "std_x": "particle_std_x",
    "std_y": "particle_std_y", "std_yaw": "particle_std_yaw", "n_eff": "n_eff",
    "n_clusters": "n_clusters",
}  # fmt: skip
NAV_COLUMNS = {
    "goal_index": "goal_index", "goals_reached": "goals_reached", "goal_x": "goal_x",
    "goal_y": "goal_y", "wheel_cmd_left": "cmd_wheel_left", "wheel_cmd_right": "cmd_wheel_right",
}  # fmt: skip

COUNTS = ("particle_count", "n_clusters", "goal_index", "goals_reached")  # int32, both sides


@cache
def typestore(distro: str = "humble") -> Typestore:
    """The distro's standard messages plus fdd's own."""
    if distro not in DISTROS:
        raise ValueError(f"distro must be one of {sorted(DISTROS)}; got {distro!r}")
    store = get_typestore(DISTROS[distro])
    for name, text in _DEFINITIONS.items():
        store.register(get_types_from_msg(text, name))
    return store


def _qos(durability: QosDurability, depth: int, reliability=QosReliability.RELIABLE) -> Qos:
    zero = QosTime(sec=0, nsec=0)  # deadline, lifespan, lease: unspecified (infinite)
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=reliability,
        durability=durability,
        deadline=zero,
        lifespan=zero,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=zero,
        avoid_ros_namespace_conventions=False,
    )


# What each publisher offers (reference/ros_interop.md): drivers the sensor-data profile
# (rclcpp's SensorDataQoS: best effort, depth 5), tf2's broadcasters depth 100 on /tf and
# transient local on /tf_static (also the map server's /map), everything else the default.
LATCHED = _qos(QosDurability.TRANSIENT_LOCAL, 1)
SENSOR = _qos(QosDurability.VOLATILE, 5, QosReliability.BEST_EFFORT)
TF = _qos(QosDurability.VOLATILE, 100)
STREAM = _qos(QosDurability.VOLATILE, 10)


def stamp_ns(t: np.ndarray, start: int = 0) -> np.ndarray:
    """Simulated seconds as integer nanoseconds after ``start`` (ns), the bag's clock."""
    return start + np.rint(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64)


def yaw_quaternion(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by ``yaw`` about z."""
    return 0.0, 0.0, float(np.sin(yaw / 2.0)), float(np.cos(yaw / 2.0))


def header(ts: Typestore, st: int, frame: str):
    """A std_msgs/Header stamped ``st`` ns in ``frame``."""
    t = ts.types["builtin_interfaces/msg/Time"](
        sec=int(st // 1_000_000_000), nanosec=int(st % 1_000_000_000)
    )
    return ts.types["std_msgs/msg/Header"](stamp=t, frame_id=frame)
