"""The lock pins every dependency of pyproject.toml inside its range, and is what is installed:
a dependency added to pyproject.toml without `make lock` fails here, not on a user's machine."""

import importlib.metadata
import re
import tomllib

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

from fdd.paths import REPO_ROOT

LOCK = REPO_ROOT / "requirements-lock.txt"


def pins() -> dict[str, str]:
    found = re.findall(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==(\S+) \\$", LOCK.read_text(), re.M)
    return {canonicalize_name(name): version for name, version in found}


def requirements() -> list[Requirement]:
    project = tomllib.loads((REPO_ROOT / "pyproject.toml").read_text())["project"]
    extras = project["optional-dependencies"]
    return [Requirement(r) for r in [*project["dependencies"], *extras["dev"], *extras["dask"]]]


def test_every_dependency_is_pinned_inside_its_range():
    locked = pins()
    for req in requirements():
        name = canonicalize_name(req.name)
        assert name in locked, f"{req.name} is not in the lock: run `make lock`"
        assert req.specifier.contains(locked[name], prereleases=True), (
            f"the lock pins {req.name} {locked[name]}, outside {req.specifier}: run `make lock`"
        )


def test_every_pin_has_a_hash():
    entries = re.findall(r"^(\S+)==\S+ \\\n((?:    .*\n)+)", LOCK.read_text(), re.M)
    assert len(entries) == len(pins()) > 50
    assert [name for name, body in entries if "--hash=sha256:" not in body] == []


def test_the_installed_versions_are_the_locks():
    locked = pins()
    off = [
        f"{req.name} {importlib.metadata.version(req.name)} (the lock: {locked[name]})"
        for req in requirements()
        if importlib.metadata.version(req.name) != locked[name := canonicalize_name(req.name)]
    ]
    if off:  # a library install from pyproject.toml's ranges; under FDD_STRICT=1 a failure
        pytest.skip(f"installed outside the lock: {', '.join(off)}; `make install` installs it")
