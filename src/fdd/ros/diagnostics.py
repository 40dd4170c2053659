"""``fdd diagnose --bag-out``: the source bag again, with the diagnoser's alarms on
``/diagnostics`` beside its topics, so a replay shows them in Foxglove or rqt_robot_monitor.

Every message of the source is copied as it is (same topics, types, definitions, QoS and
stamps); at each window's end a ``diagnostic_msgs/DiagnosticArray`` carries one status per
sensor the diagnoser watches, named as ``diagnostic_updater`` names a robot's ("fdd: LiDAR",
"fdd: odometry", hardware id the sensor's frame), plus "fdd: diagnoser" for faults of unknown
type: OK while no alarm of that sensor is active, ERROR while one is (WARN for Unknown), the
message the class, and key-values class, probability, size and raised (s).
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from rosbags.rosbag2 import Reader

from fdd.config.topics import TopicConfig
from fdd.faults.base import UNKNOWN
from fdd.faults.catalog import FAULT_TYPES, NORMAL
from fdd.ros.bag_writer import STORAGES, BagWriter
from fdd.ros.messages import STREAM, header, typestore

MSGTYPE = "diagnostic_msgs/msg/DiagnosticArray"
OK, WARN, ERROR = 0, 1, 2  # DiagnosticStatus levels
SENSOR_OF = {"scan": "LiDAR", "odometry": "odometry"}  # FaultType.acts_on -> status name
DIAGNOSER = "diagnoser"  # the status of faults whose sensor is unknown


_SENSORS = {t.label: SENSOR_OF[t.acts_on] for t in FAULT_TYPES.values()}


def sensor(cls: str) -> str:
    """The status an alarm of class ``cls`` shows on."""
    return _SENSORS.get(cls, DIAGNOSER)


def diagnostic_arrays(
    frame: pd.DataFrame, alarms: list[dict], stamps: np.ndarray, cfg: TopicConfig, distro: str
) -> list[bytes]:
    """One serialised DiagnosticArray per window of ``frame`` (``fdd.learn.verdicts``'
    columns), stamped ``stamps`` (ns); ``alarms`` (``alarm_records``) give each raise time."""
    ts = typestore(distro)
    T = ts.types
    hardware = {"LiDAR": cfg.frames.laser, "odometry": cfg.frames.odom, DIAGNOSER: ""}
    out = []
    for i, w in enumerate(frame.itertuples(index=False)):
        active = None if w.alarm == NORMAL else w.alarm
        raised = next(
            (a["raised_s"] for a in reversed(alarms)
             if a["class"] == active and a["raised_s"] <= w.t_end),
            None,
        )  # fmt: skip
        statuses = []
        for name, frame_id in hardware.items():
            mine = active is not None and sensor(active) == name
            level = (WARN if active == UNKNOWN else ERROR) if mine else OK
            values = {"class": active if mine else NORMAL}
            if mine:
                probability = w.p_fault if active == UNKNOWN else w.probability
                values["probability"] = f"{probability:.4f}"
                if np.isfinite(w.magnitude) and w.predicted == active:
                    values["size"] = f"{w.magnitude:.4g} {w.unit}".strip()
                if raised is not None:
                    values["raised_s"] = f"{raised:.1f}"
            kv = [T["diagnostic_msgs/msg/KeyValue"](key=k, value=v) for k, v in values.items()]
            statuses.append(
                T["diagnostic_msgs/msg/DiagnosticStatus"](
                    level=level,
                    name=f"fdd: {name}",
                    message=active if mine else "OK",
                    hardware_id=frame_id,
                    values=kv,
                )
            )
        msg = T[MSGTYPE](header=header(ts, int(stamps[i]), ""), status=statuses)
        out.append(bytes(ts.serialize_cdr(msg, MSGTYPE)))
    return out


def _layout(bag: Path) -> tuple[str, str]:
    """The source's storage plugin and distro (by its metadata.yaml's version: Jazzy's 9,
    Humble's below), written again for the copy, so it stays readable where the source was."""
    import yaml

    info = yaml.safe_load((Path(bag) / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    name = info["storage_identifier"]
    return (name if name in STORAGES else "mcap"), ("jazzy" if info["version"] >= 9 else "humble")


def write_diagnosed(
    source: Path,
    out: Path,
    frame: pd.DataFrame,
    alarms: list[dict],
    t_first: float,
    cfg: TopicConfig,
    *,
    distro: str = "humble",
) -> Path:
    """Copy the rosbag2 ``source`` to the bag ``out`` (refused when it exists) with the
    windows' diagnostics added; a window ending at run time ``t_end`` is stamped at the
    source's first scan plus ``t_end - t_first`` (``t_first`` the run's first row time)."""
    out = Path(out)
    if out.exists():
        raise FileExistsError(f"{out} exists; remove it or choose another --bag-out")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.", suffix=".tmp"))
    try:
        with Reader(source) as reader:
            scans = [c for c in reader.connections if c.topic == cfg.topics.scan]
            first = next(reader.messages(connections=scans))[1] if scans else reader.start_time
            stamps = first + np.rint((frame["t_end"].to_numpy() - t_first) * 1e9).astype(np.int64)
            storage, layout = _layout(source)
            with BagWriter(tmp / out.name, storage, layout) as writer:
                copies = {
                    c.id: writer.add_connection(
                        c.topic,
                        c.msgtype,
                        c.ext.offered_qos_profiles,
                        msgdef=c.msgdef.data,
                        digest=c.digest,
                    )
                    for c in reader.connections
                }
                diag = writer.add_connection(
                    cfg.topics.diagnostics, MSGTYPE, [STREAM], typestore=typestore(distro)
                )
                arrays = diagnostic_arrays(frame, alarms, stamps, cfg, distro)
                k = 0
                for conn, stamp, data in reader.messages():
                    while k < len(arrays) and stamps[k] <= stamp:
                        writer.write(diag, int(stamps[k]), arrays[k])
                        k += 1
                    writer.write(copies[conn.id], stamp, data)
                for j in range(k, len(arrays)):
                    writer.write(diag, int(stamps[j]), arrays[j])
        os.replace(tmp / out.name, out)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out
