"""An MCAP file's checksums, checked before it is read: the data section's and the summary's
CRC-32 (MCAP specification: DataEnd's ``data_section_crc`` over every byte before it, from
the leading magic; the footer's ``summary_crc`` over the summary and the footer's fields before
it). rosbags' reader checks each chunk's CRC but not these two, so a flipped byte outside a
chunk's records, in an index or the statistics, would pass unnoticed. A CRC of 0 means "not
computed" (rosbags' writer, older bags): nothing to check. The file is read in blocks, so a
recording of many gigabytes costs one pass, not its size in memory.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path
from typing import BinaryIO

MAGIC = b"\x89MCAP0\r\n"
FOOTER, DATA_END = 0x02, 0x0F
_FOOTER = struct.Struct("<BQQQI")  # opcode, length 20, summary start, offsets start, crc
_DATA_END = struct.Struct("<BQI")  # opcode, length 4, data section crc
BLOCK = 1 << 20  # bytes read at a time


def mcap_problem(path: Path) -> str | None:
    """What is wrong with the MCAP file at ``path``, or None when its checksums hold."""
    with Path(path).open("rb") as f:
        size = f.seek(0, 2)
        if size < 2 * len(MAGIC) + _FOOTER.size or _read(f, 0, len(MAGIC)) != MAGIC:
            return "not an MCAP file (no leading magic)"
        if _read(f, size - len(MAGIC), len(MAGIC)) != MAGIC:
            return "truncated MCAP file (no trailing magic)"
        footer_at = size - len(MAGIC) - _FOOTER.size
        opcode, length, summary_start, _, summary_crc = _FOOTER.unpack(
            _read(f, footer_at, _FOOTER.size)
        )
        if opcode != FOOTER or length != 20 or summary_start > footer_at:
            return "corrupt MCAP footer"
        start = summary_start or footer_at
        if summary_crc and _crc(f, start, footer_at + _FOOTER.size - 4) != summary_crc:
            return "MCAP summary checksum mismatch (the index or statistics changed)"
        data_end_at = start - _DATA_END.size
        if data_end_at < len(MAGIC):
            return "corrupt MCAP file (no data end record)"
        opcode, length, data_crc = _DATA_END.unpack(_read(f, data_end_at, _DATA_END.size))
        if opcode != DATA_END or length != 4:
            return "corrupt MCAP file (no data end record before the summary)"
        if data_crc and _crc(f, 0, data_end_at) != data_crc:
            return "MCAP data checksum mismatch (a message, schema or channel changed)"
    return None


def _read(f: BinaryIO, at: int, n: int) -> bytes:
    f.seek(at)
    return f.read(n)


def _crc(f: BinaryIO, start: int, end: int) -> int:
    """CRC-32 of bytes [start, end) of ``f``."""
    f.seek(start)
    crc, left = 0, end - start
    while left > 0:
        block = f.read(min(BLOCK, left))
        if not block:
            break
        crc, left = zlib.crc32(block, crc), left - len(block)
    return crc
