"""A topic's messages decoded in one numpy view, when they all share one byte layout.

A recording's per-scan topics (odometry, TF, IMU, ...) repeat the same message with other
numbers: the same frame names, the same array lengths, so every field sits at the same byte
offset in every message. The layout is computed from the first message by the CDR rules
(XCDR1, little endian: each primitive aligned to its size from the start of the payload,
strings and sequences prefixed by a uint32 length) and is proven for every other message by
comparing all of its length prefixes and string bytes with the first one's; then each field
is one strided view over the stacked messages. Anything else (big endian, lengths that vary)
is left to rosbags' per-message decoder.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from rosbags.typesys.store import Typestore

_PRIMITIVES = {
    "bool": "u1", "byte": "u1", "char": "u1", "octet": "u1", "int8": "i1", "uint8": "u1",
    "int16": "<i2", "uint16": "<u2", "int32": "<i4", "uint32": "<u4", "int64": "<i8",
    "uint64": "<u8", "float32": "<f4", "float64": "<f8",
}  # fmt: skip
HEADER = 4  # the encapsulation header before the CDR payload
_LITTLE = bytes([0, 1])  # CDR_LE


@dataclass
class Layout:
    """Where each primitive field of a message lies: path -> (offset, dtype, count), count
    None for a scalar; ``fixed`` are the byte spans (length prefixes, string bytes) that must
    equal the first message's for the offsets to hold."""

    size: int
    fields: dict[str, tuple[int, str, int | None]] = field(default_factory=dict)
    fixed: list[tuple[int, int]] = field(default_factory=list)


def layout(store: Typestore, msgtype: str, msg) -> Layout:
    """The layout of ``msg`` (a decoded message of ``msgtype``)."""
    out = Layout(0)
    end = _walk(store, msgtype, msg, "", 0, out)
    out.size = HEADER + end
    return out


def _align(pos: int, size: int) -> int:
    return pos + (-pos) % size


def _walk(store: Typestore, msgtype: str, msg, path: str, pos: int, out: Layout) -> int:
    _, fields = store.fielddefs[msgtype]
    for name, (kind, detail) in fields:
        value = getattr(msg, name)
        here = f"{path}{name}"
        pos = _node(store, kind.name, detail, value, here, pos, out)
    return pos


def _node(store, kind: str, detail, value, path: str, pos: int, out: Layout) -> int:
    if kind == "NAME":
        return _walk(store, detail, value, f"{path}.", pos, out)
    if kind == "BASE":
        typename = detail[0]
        if typename == "string":
            pos = _align(pos, 4)
            n = len(value.encode()) + 1
            out.fixed.append((HEADER + pos, 4 + n))
            return pos + 4 + n
        dtype = _PRIMITIVES[typename]
        size = np.dtype(dtype).itemsize
        pos = _align(pos, size)
        out.fields[path] = (HEADER + pos, dtype, None)
        return pos + size
    # ARRAY (fixed length) or SEQUENCE (uint32 count first)
    (sub_kind, sub_detail), _ = detail
    if kind == "SEQUENCE":
        pos = _align(pos, 4)
        out.fixed.append((HEADER + pos, 4))
        pos += 4
    n = len(value)
    if sub_kind.name == "BASE" and sub_detail[0] != "string":
        dtype = _PRIMITIVES[sub_detail[0]]
        size = np.dtype(dtype).itemsize
        if n:
            pos = _align(pos, size)
        out.fields[path] = (HEADER + pos, dtype, n)
        return pos + n * size
    for k in range(n):
        pos = _node(store, sub_kind.name, sub_detail, value[k], f"{path}.{k}", pos, out)
    return pos


def stack(raws: list[bytes], first: Layout) -> np.ndarray | None:
    """The messages as an (n, size) byte array if every one has ``first``'s layout."""
    if not raws or any(len(r) != first.size for r in raws):
        return None
    block = np.frombuffer(b"".join(raws), np.uint8).reshape(len(raws), first.size)
    if not (block[:, :2] == np.frombuffer(_LITTLE, np.uint8)).all():
        return None
    for start, length in first.fixed:
        span = block[:, start : start + length]
        if not (span == span[0]).all():
            return None
    return block


def _locate(first: Layout, path: str) -> tuple[int, str, int | None]:
    """(offset, dtype, count) of a field, or of one element of an array field (``path.k``)."""
    if path in first.fields:
        return first.fields[path]
    head, _, index = path.rpartition(".")
    offset, dtype, count = first.fields[head]
    if not index.isdigit() or count is None or int(index) >= count:
        raise KeyError(path)
    return offset + int(index) * np.dtype(dtype).itemsize, dtype, None


def column(block: np.ndarray, first: Layout, path: str) -> np.ndarray:
    """One field of every message: (n,) for a scalar or an array's element (``path.k``),
    (n, count) for an array."""
    offset, dtype, count = _locate(first, path)
    width = np.dtype(dtype).itemsize * (count if count is not None else 1)
    values = np.ascontiguousarray(block[:, offset : offset + width]).view(dtype)
    return values[:, 0] if count is None else values


def fill(block: np.ndarray, first: Layout, path: str, values) -> None:
    """Write one field of every message (``column``'s inverse), cast to the field's type."""
    offset, dtype, count = _locate(first, path)
    n = len(block)
    typed = np.asarray(values).astype(dtype).reshape(n, 1 if count is None else count)
    typed = np.ascontiguousarray(typed)
    block[:, offset : offset + typed.shape[1] * typed.itemsize] = typed.view(np.uint8)


def field_of(msg, path: str):
    """The field at a dotted path of a decoded message (list and array indices as numbers),
    the same paths ``column`` takes."""
    for part in path.split("."):
        msg = msg[int(part)] if part.isdigit() else getattr(msg, part)
    return msg
