"""YAML in and out: :func:`safe_load`, and a small block-style emitter that lays text out the way
yaml-cpp's ``YAML::Dump`` does.

:func:`safe_load` is ``yaml.safe_load`` through libyaml's C parser when PyYAML has it (the PyPI
wheels do): the same documents, types and ``yaml.YAMLError``, about ten times faster, which
every node pays at start-up for its data files (a DSP's gain presets alone took 0.09 s).

rosbag2 writes its metadata and ``offered_qos_profiles`` with yaml-cpp. Readers only parse the
YAML, so the layout is cosmetic, but emitting the same layout keeps our files diff-able against
files written by ``ros2 bag record``: two-space indents, sequences indented under their key
(``key:\\n  - item``), ``""`` for the empty string, ``~`` for null, ``[]`` / ``{}`` for empty
collections, ``true`` / ``false``.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

import yaml

_SPECIAL_FIRST = set("-?:,[]{}#&*!|>'\"%@` \t")
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def safe_load(text: str) -> Any:
    """The document of ``text``, as ``yaml.safe_load`` reads it (see the module docstring)."""
    return yaml.load(text, Loader=_LOADER)


def _scalar(value: object) -> str:
    """Render a scalar; quote a string only where a plain scalar would not read back equal."""
    if value is None:
        return "~"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if not isinstance(value, str):
        raise TypeError(f"cannot emit {type(value).__name__} value {value!r} as YAML")
    plain = (
        value != ""
        and value[0] not in _SPECIAL_FIRST
        and value[-1] not in " \t"
        and ": " not in value
        and " #" not in value
        and not any(c in value for c in '\n\r\t"\\')
        and value.isprintable()
    )
    if plain:
        try:
            plain = safe_load(value) == value
        except yaml.YAMLError:
            plain = False
    return value if plain else json.dumps(value)


def _is_collection(value: object) -> bool:
    return isinstance(value, Mapping) or (
        isinstance(value, Sequence) and not isinstance(value, str | bytes)
    )


def _emit(value: object, indent: int, lines: list[str], first_prefix: str | None) -> None:
    """Append the lines of a collection at ``indent``; the first line may get a ``- `` prefix."""
    pad = " " * indent

    def start(text: str) -> str:
        nonlocal first_prefix
        if first_prefix is not None:
            line, first_prefix = first_prefix + text, None
            return line
        return pad + text

    if isinstance(value, Mapping):
        for key, item in value.items():
            key_text = _scalar(str(key))
            if _is_collection(item) and len(item) > 0:
                lines.append(start(f"{key_text}:"))
                _emit(item, indent + 2, lines, None)
            elif _is_collection(item):
                lines.append(start(f"{key_text}:"))
                lines.append(" " * (indent + 2) + ("{}" if isinstance(item, Mapping) else "[]"))
            else:
                lines.append(start(f"{key_text}: {_scalar(item)}"))
        return
    assert isinstance(value, Sequence)
    for item in value:
        if _is_collection(item) and len(item) > 0:
            _emit(item, indent + 2, lines, start("- "))
        elif _is_collection(item):
            lines.append(start("- " + ("{}" if isinstance(item, Mapping) else "[]")))
        else:
            lines.append(start(f"- {_scalar(item)}"))


def dump(value: Mapping[str, object] | Sequence[object]) -> str:
    """Return the block-style YAML text of a map or sequence, without a trailing newline."""
    if not _is_collection(value):
        return _scalar(value)
    if len(value) == 0:
        return "{}" if isinstance(value, Mapping) else "[]"
    lines: list[str] = []
    _emit(value, 0, lines, None)
    return "\n".join(lines)


__all__ = ["dump", "safe_load"]
