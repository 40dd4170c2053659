"""An MCAP file's checksums, checked before it is read: the data section's and the summary's
CRC-32 (MCAP specification: DataEnd's ``data_section_crc`` over every byte before it, from
the leading magic; the footer's ``summary_crc`` over the summary and the footer's fields before
it). rosbags' reader checks each chunk's CRC but not these two, so a flipped byte outside a
chunk's records, in an index or the statistics, would pass unnoticed. A CRC of 0 means "not
computed" (rosbags' writer, older bags): nothing to check.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"
FOOTER, DATA_END = 0x02, 0x0F
_FOOTER = struct.Struct("<BQQQI")  # opcode, length 20, summary start, offsets start, crc
_DATA_END = struct.Struct("<BQI")  # opcode, length 4, data section crc


def mcap_problem(path: Path) -> str | None:
    """What is wrong with the MCAP file at ``path``, or None when its checksums hold."""
    raw = Path(path).read_bytes()
    if len(raw) < 2 * len(MAGIC) + _FOOTER.size or raw[: len(MAGIC)] != MAGIC:
        return "not an MCAP file (no leading magic)"
    if raw[-len(MAGIC) :] != MAGIC:
        return "truncated MCAP file (no trailing magic)"
    footer_at = len(raw) - len(MAGIC) - _FOOTER.size
    opcode, length, summary_start, _, summary_crc = _FOOTER.unpack_from(raw, footer_at)
    if opcode != FOOTER or length != 20 or summary_start > footer_at:
        return "corrupt MCAP footer"
    if summary_crc:
        covered = raw[summary_start or footer_at : footer_at + _FOOTER.size - 4]
        if zlib.crc32(covered) != summary_crc:
            return "MCAP summary checksum mismatch (the index or statistics changed)"
    data_end_at = (summary_start or footer_at) - _DATA_END.size
    if data_end_at < len(MAGIC):
        return "corrupt MCAP file (no data end record)"
    opcode, length, data_crc = _DATA_END.unpack_from(raw, data_end_at)
    if opcode != DATA_END or length != 4:
        return "corrupt MCAP file (no data end record before the summary)"
    if data_crc and zlib.crc32(raw[:data_end_at]) != data_crc:
        return "MCAP data checksum mismatch (a message, schema or channel changed)"
    return None
