"""Topic and frame names of a bag (``configs/ros/topics.yaml``), one mapping for export and
import so that what ``fdd export`` writes ``fdd import`` reads by default."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, StringConstraints, field_validator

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
    start_time: str  # an exported bag's clock at its run's start (``start_ns``)

    @field_validator("start_time")
    @classmethod
    def _a_time(cls, value: str) -> str:
        try:
            start_ns(value)
        except ValueError:  # the loader's message adds the value
            raise ValueError(
                "ISO 8601 (e.g. 2026-01-01T00:00:00Z) or seconds since 1970, before 2262"
            ) from None
        return value


def start_ns(value: str | float) -> int:
    """A start time as integer nanoseconds since the Unix epoch: ISO 8601 (UTC unless it says)
    or seconds."""
    from datetime import UTC, datetime

    try:
        seconds = float(value)
    except (TypeError, ValueError):
        try:
            when = datetime.fromisoformat(str(value).replace("Z", "+00:00"))
        except ValueError:
            raise ValueError(
                "start time must be ISO 8601 (e.g. 2026-01-01T00:00:00Z) or seconds since 1970; "
                f"got {value!r}"
            ) from None
        if when.tzinfo is None:
            when = when.replace(tzinfo=UTC)
        seconds = when.timestamp()
    if not 0 < seconds < 2**63 / 1e9 - 1e6:
        raise ValueError(f"start time must be after 1970 and before 2262; got {value!r}")
    return round(seconds * 1e9)


def load_topics(path: Path | None = None) -> TopicConfig:
    """``configs/ros/topics.yaml`` (Stretch's names), or the mapping at ``path``."""
    return load_model(TopicConfig, Path(path or CONFIG_DIR / "ros" / "topics.yaml"))
