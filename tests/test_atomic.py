"""Atomic writes: the new file or the old one, never a partial one, and readable as any file."""

from __future__ import annotations

import os

import pytest

from fdd.atomic import atomic_path, write_text


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_a_written_file_has_the_mode_open_would_give(tmp_path):
    path = write_text(tmp_path / "card" / "README.md", "text")
    assert path.read_text() == "text"
    assert path.stat().st_mode & 0o777 == 0o666 & ~_umask()  # not mkstemp's 0600


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    path = write_text(tmp_path / "a.json", "old")
    with pytest.raises(RuntimeError), atomic_path(path) as tmp:
        tmp.write_text("half")
        raise RuntimeError("interrupted")
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.json"]
