"""A rosbag2 bag as the chosen distro's ``ros2 bag record`` writes it, with its integrity checked.

``metadata.yaml`` follows the distro's rosbag2 (rosbag2_storage's metadata encoder on its
branch): Humble writes version 5 with each topic's ``offered_qos_profiles`` as one YAML
*string* of integer enums, and cannot parse the version 9 that Jazzy writes, whose profiles
are YAML maps with named enums, beside ``type_description_hash``, ``custom_data`` and
``ros_distro`` (rosbag2 issue 2013: "yaml-cpp: bad conversion").

MCAP goes through the ``mcap`` library's writer, as rosbag2's MCAP plugin lays it out (profile
``ros2``, ``ros2msg`` schemas, ``cdr`` channels carrying their offered QoS, a ``rosbag2``
metadata record), with what rosbags' writer leaves at 0: CRCs of every chunk, of the data
section and of the summary, so that a corrupted byte is found on reading, and each channel's
messages numbered from 1. SQLite3 goes through rosbags' writer; its metadata.yaml is then the
distro's too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml
from rosbags.interfaces import Qos
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys.store import Typestore

from fdd import __version__

STORAGES = ("mcap", "sqlite3")
METADATA_VERSION = {"humble": 5, "jazzy": 9}  # what each distro's rosbag2 writes
CHUNK_BYTES = 1 << 20  # MCAP chunk size before compression (the library's and rosbag2's default)


@dataclass
class _Topic:
    name: str
    msgtype: str
    qos: list[Qos]
    digest: str  # RIHS01 type hash (Jazzy's type_description_hash)
    count: int = 0


class BagWriter:
    """Write one bag folder ``path`` (refused when it exists); ``close`` (or the ``with`` block's
    end) completes it. Connections are topic ids for ``write``."""

    def __init__(
        self, path: Path, storage: str, distro: str, custom_data: dict[str, str] | None = None
    ):
        if storage not in STORAGES:
            raise ValueError(f"storage must be one of {list(STORAGES)}; got {storage!r}")
        if distro not in METADATA_VERSION:
            raise ValueError(f"distro must be one of {sorted(METADATA_VERSION)}; got {distro!r}")
        self.path, self.storage, self.distro = Path(path), storage, distro
        self.custom_data = dict(custom_data or {})
        self.topics: list[_Topic] = []
        self.start, self.end = None, None
        ext = {"mcap": "mcap", "sqlite3": "db3"}[storage]
        self.file = self.path / f"{self.path.name}.{ext}"
        if storage == "mcap":
            from mcap.writer import CompressionType
            from mcap.writer import Writer as McapWriter

            self.path.mkdir(parents=True, exist_ok=False)
            self._stream = self.file.open("wb")
            self._mcap = McapWriter(
                self._stream,
                chunk_size=CHUNK_BYTES,
                compression=CompressionType.ZSTD,
                enable_crcs=True,
                enable_data_crcs=True,
            )
            self._mcap.start(profile="ros2", library=f"fdd {__version__}")
            self._schemas: dict[str, int] = {}
            self._channels: list[int] = []
        else:
            # rosbags writes versions 8 and 9; metadata.yaml is rewritten as the distro's
            version = 9 if METADATA_VERSION[distro] >= 9 else 8
            self._rosbags = Writer(self.path, version=version, storage_plugin=StoragePlugin.SQLITE3)
            for key, value in self.custom_data.items():
                self._rosbags.set_custom_data(key, value)
            self._rosbags.open()
            self._conns: list = []

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, kind, *_) -> None:
        if kind is None:
            self.close()
        else:
            self._abandon()

    def add_connection(
        self,
        topic: str,
        msgtype: str,
        qos: list[Qos],
        *,
        typestore: Typestore | None = None,
        msgdef: str | None = None,
        digest: str | None = None,
    ) -> int:
        """A topic of ``msgtype``, its definition from ``typestore`` or given (a copied bag's)."""
        if msgdef is None or digest is None:
            msgdef, _ = typestore.generate_msgdef(msgtype, ros_version=2)
            digest = typestore.hash_rihs01(msgtype)
        self.topics.append(_Topic(topic, msgtype, list(qos), digest))
        if self.storage == "sqlite3":
            self._conns.append(self._rosbags.add_connection(
                topic, msgtype, msgdef=msgdef, rihs01=digest, offered_qos_profiles=qos,
            ))  # fmt: skip
            return len(self.topics) - 1
        if msgtype not in self._schemas:
            self._schemas[msgtype] = self._mcap.register_schema(msgtype, "ros2msg", msgdef.encode())
        meta = {"offered_qos_profiles": qos_string(qos, self.distro)}
        if self.distro != "humble":
            meta["topic_type_hash"] = digest
        self._channels.append(
            self._mcap.register_channel(topic, "cdr", self._schemas[msgtype], meta)
        )
        return len(self.topics) - 1

    def write(self, conn: int, stamp_ns: int, data: bytes) -> None:
        topic = self.topics[conn]
        topic.count += 1
        self.start = stamp_ns if self.start is None else min(self.start, stamp_ns)
        self.end = stamp_ns if self.end is None else max(self.end, stamp_ns)
        if self.storage == "sqlite3":
            self._rosbags.write(self._conns[conn], stamp_ns, data)
        else:
            self._mcap.add_message(self._channels[conn], stamp_ns, bytes(data), stamp_ns,
                                   sequence=topic.count)  # fmt: skip

    def close(self) -> None:
        info = self.metadata()
        if self.storage == "sqlite3":
            self._rosbags.close()
        else:
            self._mcap.add_metadata("rosbag2", {"serialized_metadata": _dump(info)})
            self._mcap.finish()
            self._stream.close()
        (self.path / "metadata.yaml").write_text(_dump({"rosbag2_bagfile_information": info}))

    def _abandon(self) -> None:
        if self.storage == "mcap":
            self._stream.close()
        else:
            self._rosbags.close()

    def metadata(self) -> dict:
        """The bag's metadata.yaml body, as the distro's rosbag2 encodes it."""
        version = METADATA_VERSION[self.distro]
        start = self.start or 0
        duration = {"nanoseconds": (self.end or 0) - start}
        since = {"nanoseconds_since_epoch": start}
        count = sum(t.count for t in self.topics)

        def topic_metadata(t: _Topic) -> dict:
            out = {"name": t.name, "type": t.msgtype, "serialization_format": "cdr"}
            if version >= 9:
                out["offered_qos_profiles"] = qos_profiles(t.qos, named=True)
                out["type_description_hash"] = t.digest
            else:
                out["offered_qos_profiles"] = qos_string(t.qos, self.distro)
            return out

        info = {
            "version": version,
            "storage_identifier": self.storage,
            "duration": duration,
            "starting_time": since,
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": topic_metadata(t), "message_count": t.count} for t in self.topics
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file.name],
            "files": [
                {
                    "path": self.file.name,
                    "starting_time": since,
                    "duration": duration,
                    "message_count": count,
                }
            ],
        }
        if version >= 9:
            info["custom_data"] = self.custom_data or None
            info["ros_distro"] = self.distro
        return info


def qos_string(qos: list[Qos], distro: str) -> str:
    """Offered QoS profiles as one YAML string: integer enums up to version 8 (Humble), named
    ones from 9 (Jazzy's MCAP channels hold the string of its own version)."""
    return _dump(qos_profiles(qos, named=METADATA_VERSION[distro] >= 9)).strip()


def qos_profiles(qos: list[Qos], *, named: bool) -> list[dict]:
    """The profiles in rosbag2's key order; enums by rmw name (``keep_last``) or value."""

    def enum(e) -> str | int:
        return e.name.lower() if named else int(e.value)

    def span(t) -> dict:
        return {"sec": int(t.sec), "nsec": int(t.nsec)}

    return [
        {
            "history": enum(q.history),
            "depth": int(q.depth),
            "reliability": enum(q.reliability),
            "durability": enum(q.durability),
            "deadline": span(q.deadline),
            "lifespan": span(q.lifespan),
            "liveliness": enum(q.liveliness),
            "liveliness_lease_duration": span(q.liveliness_lease_duration),
            "avoid_ros_namespace_conventions": bool(q.avoid_ros_namespace_conventions),
        }
        for q in qos
    ]


def _dump(doc) -> str:
    """Block YAML in the given key order, each string on one line, no anchors."""

    class Plain(yaml.SafeDumper):
        def ignore_aliases(self, data) -> bool:
            return True

    return yaml.dump(doc, Dumper=Plain, sort_keys=False, default_flow_style=False,
                     width=float("inf"))  # fmt: skip
