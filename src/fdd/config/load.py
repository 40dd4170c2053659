"""Reading config files: YAML to validated models, every failure as one line.

A message names the file, the field, what is allowed and what came in, as scikit-learn's
parameter validation does, so the user knows what to change without a traceback.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from fdd.errors import ConfigError

M = TypeVar("M", bound=BaseModel)


def read_yaml(path: Path) -> dict[str, Any]:
    """Parse a YAML mapping, turning every failure into a one-line ConfigError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not a YAML file") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (not UTF-8); expected YAML") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark else ""
        raise ConfigError(f"{path}: not valid YAML{where}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: must be a YAML mapping of sections; got {_kind(data)}")
    if not all(isinstance(k, str) for k in data):
        bad = next(k for k in data if not isinstance(k, str))
        raise ConfigError(f"{path}: keys must be names; got {bad!r}")
    return data


def _kind(data: Any) -> str:
    return "an empty file" if data is None else f"a {type(data).__name__}"


def load_model(model: type[M], path: Path, overrides: dict | None = None) -> M:
    """Validate a YAML file (plus optional nested overrides) against ``model``."""
    return validate(model, path, merge(read_yaml(path), overrides or {}))


def validate(model: type[M], path: Path, data: dict) -> M:
    """Validate parsed data read from ``path``; errors name the file and the field."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_error(path, exc)) from None


def merge(base: dict, overrides: dict) -> dict:
    """``base`` with ``overrides`` applied, nested mappings merged key by key."""
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = value
    return out


def format_error(path: Path, exc: ValidationError) -> str:
    """One line: the file, the field, what is allowed and what came in.

    Of several errors the most telling is shown: for a value that may be a number or a
    range, "low <= high" says more than "not a number". Missing fields are all named.
    """
    errors = exc.errors()
    missing = [_field(e) for e in errors if e["type"] == "missing"]
    others = [e for e in errors if e["type"] != "missing"]
    if not others:
        return f"{path}: {', '.join(missing)}: Field required"
    err = min(others, key=lambda e: e["type"].endswith(("_type", "_parsing")))
    rest = len(others) - 1
    more = [f"{rest} more error{'s' * (rest > 1)}"] if rest else []
    more += [f"missing {', '.join(missing)}"] if missing else []
    value = err.get("input")
    # A whole section as "input" means the message itself names the value.
    got = "" if isinstance(value, dict | list) else f"; got {value!r}"
    msg = err["msg"].removeprefix("Value error, ")
    tail = f" (and {'; '.join(more)})" if more else ""
    return f"{path}: {_field(err)}: {msg}{got}{tail}"


def _field(err: dict) -> str:
    return ".".join(str(p) for p in err["loc"] if not _is_union_branch(p)) or "<root>"


def _is_union_branch(part) -> bool:
    """Pydantic names the tried member of a plain union in the location: drop it."""
    return isinstance(part, str) and (part in ("float", "int", "str") or part[:1].isupper())
