"""The one-view decoder gives rosbags' own values, and declines whenever the layout is not
proven the same for every message."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fdd.ros import cdr
from fdd.ros.messages import typestore

TS = typestore("humble")
T = TS.types


def _odometry(k: float, frame: str = "odom"):
    stamp = T["builtin_interfaces/msg/Time"](sec=int(k), nanosec=int(1e9 * (k % 1)))
    point = T["geometry_msgs/msg/Point"](x=k, y=-2 * k, z=0.5)
    quat = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=np.sin(k), w=np.cos(k))
    vec = T["geometry_msgs/msg/Vector3"](x=k, y=0.0, z=-k)
    return T["nav_msgs/msg/Odometry"](
        header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame),
        child_frame_id="base_link",
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](position=point, orientation=quat),
            covariance=np.arange(36.0) * k,
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](linear=vec, angular=vec), covariance=np.zeros(36)
        ),
    )


def _decoded(msgs, msgtype):
    raws = [bytes(TS.serialize_cdr(m, msgtype)) for m in msgs]
    first = cdr.layout(TS, msgtype, TS.deserialize_cdr(raws[0], msgtype))
    return raws, first, cdr.stack(raws, first)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=20))
def test_every_field_equals_rosbags_decoding(values):
    msgs = [_odometry(v) for v in values]
    raws, first, block = _decoded(msgs, "nav_msgs/msg/Odometry")
    assert block is not None and first.size == len(raws[0])
    for path in (
        "header.stamp.sec",
        "header.stamp.nanosec",
        "pose.pose.position.x",
        "pose.pose.position.y",
        "pose.pose.orientation.z",
        "twist.twist.angular.z",
        "pose.covariance.35",
    ):
        got = cdr.column(block, first, path)
        want = [cdr.field_of(TS.deserialize_cdr(r, "nav_msgs/msg/Odometry"), path) for r in raws]
        np.testing.assert_array_equal(got, want, err_msg=path)
    np.testing.assert_array_equal(
        cdr.column(block, first, "pose.covariance")[-1], np.arange(36.0) * values[-1]
    )


def test_scans_joint_states_and_transforms_decode_in_one_view():
    inc = 2 * np.pi / 7
    scans = []
    for k in range(3):
        scans.append(
            T["sensor_msgs/msg/LaserScan"](
                header=T["std_msgs/msg/Header"](
                    stamp=T["builtin_interfaces/msg/Time"](sec=k, nanosec=0), frame_id="laser"
                ),
                angle_min=-np.pi,
                angle_max=np.pi - inc,
                angle_increment=inc,
                time_increment=0.0,
                scan_time=0.1,
                range_min=0.15,
                range_max=12.0,
                ranges=np.arange(7, dtype=np.float32) + k,
                intensities=np.zeros(0, np.float32),
            )
        )
    _, first, block = _decoded(scans, "sensor_msgs/msg/LaserScan")
    np.testing.assert_array_equal(cdr.column(block, first, "ranges")[2], np.arange(7) + 2)
    np.testing.assert_allclose(cdr.column(block, first, "angle_increment"), inc, rtol=1e-7)
    joints = [
        T["sensor_msgs/msg/JointState"](
            header=T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=k, nanosec=0), frame_id=""
            ),
            name=["joint_lift", "joint_left_wheel"],
            position=np.zeros(2),
            velocity=np.array([0.1, k]),
            effort=np.zeros(0),
        )
        for k in range(3)
    ]
    _, first, block = _decoded(joints, "sensor_msgs/msg/JointState")
    np.testing.assert_array_equal(cdr.column(block, first, "velocity.1"), [0, 1, 2])


def test_layouts_that_differ_are_declined():
    same_length = [_odometry(1.0, "odom"), _odometry(2.0, "mapx")]  # one string, other bytes
    assert _decoded(same_length, "nav_msgs/msg/Odometry")[2] is None
    longer = [_odometry(1.0, "odom"), _odometry(2.0, "odom_long")]
    assert _decoded(longer, "nav_msgs/msg/Odometry")[2] is None
    big_endian = [bytes(TS.serialize_cdr(_odometry(1.0), "nav_msgs/msg/Odometry"))]
    first = cdr.layout(TS, "nav_msgs/msg/Odometry", _odometry(1.0))
    assert cdr.stack([b"\x00\x00" + big_endian[0][2:]], first) is None
