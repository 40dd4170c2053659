"""Running a helper script under another code tree (``PYTHONPATH=<tree>/src``), for the
benchmarks that time an older commit beside this one (``run.py --before``)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def run_under(tree: Path, script: str, *args: str) -> str:
    """The standard output of ``benchmarks/<script> ARGS`` run with ``tree``'s ``src``."""
    env = os.environ | {"PYTHONPATH": str(tree / "src")}
    path = Path(__file__).with_name(script)
    return subprocess.run([sys.executable, str(path), *args], env=env, check=True,
                          capture_output=True, text=True).stdout  # fmt: skip


def short_commit(tree: Path) -> str:
    return subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                          check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
