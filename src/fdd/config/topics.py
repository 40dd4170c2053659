"""Topic and frame names of a bag (``configs/ros/topics.yaml``), one mapping for export and
import so that what ``fdd export`` writes ``fdd import`` reads by default."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, StringConstraints

from fdd.config.load import load_model
from fdd.params import Strict
from fdd.paths import CONFIG_DIR

Topic = Annotated[str, StringConstraints(pattern=r"^/[A-Za-z0-9_/]*[A-Za-z0-9_]$")]
Frame = Annotated[str, StringConstraints(pattern=r"^[A-Za-z0-9_/]+$")]


class Topics(Strict):
    scan: Topic  # the scan the diagnoser reads (a Stretch's laser filter output)
    scan_raw: Topic  # the driver's own; read when a bag lacks ``scan``
    odom: Topic
    tf: Topic
    tf_static: Topic
    amcl_pose: Topic
    imu: Topic
    cmd_vel: Topic
    joint_states: Topic
    map: Topic
    filter_state: Topic
    nav_state: Topic
    ground_truth: Topic
    wheel_odom: Topic
    collision: Topic
    label: Topic
    run: Topic
    diagnostics: Topic


class Frames(Strict):
    map: Frame
    odom: Frame
    base: Frame
    laser: Frame
    imu: Frame


class TopicConfig(Strict):
    topics: Topics
    frames: Frames
    wheels: Annotated[list[str], Field(min_length=2, max_length=2)]  # left, right joint names
    profile: Literal["ideal", "stretch"]  # a recorded bag's beam layout and scan rate
    occupied_threshold: Annotated[int, Field(ge=1, le=100)]  # /map cells at or above: walls


def load_topics(path: Path | None = None) -> TopicConfig:
    """``configs/ros/topics.yaml`` (Stretch's names), or the mapping at ``path``."""
    return load_model(TopicConfig, Path(path or CONFIG_DIR / "ros" / "topics.yaml"))
