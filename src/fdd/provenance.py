"""What made a file: fdd's and its main libraries' versions, and the git commit."""

from __future__ import annotations

import subprocess

import numpy as np

from fdd.paths import REPO_ROOT


def provenance() -> dict[str, str]:
    """Versions and the git commit of this checkout ('+dirty' with uncommitted changes)."""
    import mujoco
    import pyarrow

    from fdd import __version__

    def git(*args: str) -> str:
        try:
            return subprocess.run(
                ["git", "-C", str(REPO_ROOT), *args], capture_output=True, text=True, timeout=10
            ).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    commit = git("rev-parse", "HEAD") or "unknown"
    if commit != "unknown" and git("status", "--porcelain", "--untracked-files=no"):
        commit += "+dirty"
    return {
        "fdd_version": __version__,
        "git_commit": commit,
        "mujoco_version": mujoco.__version__,
        "numpy_version": np.__version__,
        "pyarrow_version": pyarrow.__version__,
    }
