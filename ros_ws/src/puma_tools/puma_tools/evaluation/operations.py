"""The arithmetic each registered law does per sample: ``puma_tools/data/law_operations.yaml``.

The thesis graded computational complexity by the arithmetic a law needs each sample (§7.2:
"a fixed difference equation", grade 3; parameter estimation, a per-sample design or the inverse
dynamics, grade 2). The data file holds that count for every registered law, in floating-point
operations per sample of one joint's law, each with its derivation from the law's ``step``
(the file's header states what is counted) and its thesis section;
:func:`~puma_tools.evaluation.grading.computation_grade_from_ops` turns it into the grade.

The file is checked strictly when loaded: every registered law has an entry and no other law
does, every count is a positive integer, and every entry has a section, a derivation and
``matches_thesis`` (true, false, or null for a law with no row in Table 7.2);
:class:`OperationsError` names the first bad entry.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources

import yaml

from puma_dsp.laws import law_names
from puma_msgs_py.yamlfmt import safe_load

OPERATIONS_FILE = "data/law_operations.yaml"
"""The data file, inside the ``puma_tools`` package."""

SCOPES = ("joint", "arm")
"""What a count covers: one DSP's law for its joint, or the whole arm."""

_KEYS = ("operations", "per", "section", "derivation", "matches_thesis")


class OperationsError(ValueError):
    """An operations file that cannot be used; the message names the entry and the fault."""


@dataclass(frozen=True)
class LawOperations:
    """One law's arithmetic per sample.

    Attributes
    ----------
    law : str
        The registry name.
    operations : int
        Floating-point operations per sample (> 0), of one joint's law (``per`` = "joint")
        or of the whole arm ("arm").
    per : str
        "joint" or "arm".
    section : str
        The thesis section of the law (``"4.1.2"``).
    derivation : str
        The count's terms, one line.
    matches_thesis : bool or None
        Whether the count's grade equals Table 7.2's computation grade; None for a law with
        no row.
    """

    law: str
    operations: int
    per: str
    section: str
    derivation: str
    matches_thesis: bool | None


def _text(law: str, key: str, value: object) -> str:
    if not isinstance(value, str) or not value.strip():
        raise OperationsError(f"law_operations {law}: {key} must be a non-empty text, "
                              f"got {value!r}")
    return " ".join(value.split())


def _entry(law: str, entry: object) -> LawOperations:
    if not isinstance(entry, Mapping):
        raise OperationsError(f"law_operations {law}: the entry must be a mapping of "
                              f"{', '.join(_KEYS)}, got {entry!r}")
    keys = set(entry)
    if keys != set(_KEYS):
        raise OperationsError(
            f"law_operations {law}: the entry needs {', '.join(_KEYS)}; missing "
            f"{sorted(set(_KEYS) - keys)}, unknown {sorted(keys - set(_KEYS))}"
        )
    count = entry["operations"]
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise OperationsError(f"law_operations {law}: operations must be a positive integer, "
                              f"got {count!r}")
    per = entry["per"]
    if per not in SCOPES:
        raise OperationsError(f"law_operations {law}: per must be one of {', '.join(SCOPES)}, "
                              f"got {per!r}")
    matches = entry["matches_thesis"]
    if matches is not None and not isinstance(matches, bool):
        raise OperationsError(f"law_operations {law}: matches_thesis must be true, false or "
                              f"null, got {matches!r}")
    return LawOperations(law, count, str(per), _text(law, "section", entry["section"]),
                         _text(law, "derivation", entry["derivation"]), matches)


def parse_operations(
    text: str, laws: Sequence[str] | None = None
) -> dict[str, LawOperations]:
    """The entries of an operations document (YAML ``text``), by law, in ``laws``' order.

    Parameters
    ----------
    text : str
        The document: ``laws: {name: {operations, per, section, derivation,
        matches_thesis}}``.
    laws : sequence of str or None
        The laws it must cover, exactly (default: every registered law).

    Raises
    ------
    OperationsError
        Invalid YAML, a missing or unknown law, or a bad entry; the message names it.
    """
    expected = list(law_names() if laws is None else laws)
    try:
        document = safe_load(text)
    except yaml.YAMLError as error:
        raise OperationsError(f"law_operations is not valid YAML: {error}") from None
    entries = document.get("laws") if isinstance(document, Mapping) else None
    if not isinstance(entries, Mapping):
        raise OperationsError("law_operations must hold a mapping 'laws' of law names")
    unknown = [law for law in entries if law not in expected]
    if unknown:
        raise OperationsError(f"law_operations names unknown law {unknown[0]!r}; the laws are "
                              f"{', '.join(expected)}")
    missing = [law for law in expected if law not in entries]
    if missing:
        raise OperationsError(f"law_operations has no entry for law {missing[0]!r}")
    return {law: _entry(law, entries[law]) for law in expected}


@functools.cache
def _shipped() -> dict[str, LawOperations]:
    text = resources.files("puma_tools").joinpath(OPERATIONS_FILE).read_text("utf-8")
    return parse_operations(text)


def law_operations() -> dict[str, LawOperations]:
    """Every registered law's entry of the shipped file, in registration order."""
    return dict(_shipped())


def operations_of(law: str) -> int:
    """Floating-point operations per sample of ``law``'s step (the shipped file's count);
    :class:`OperationsError` for a law it does not hold."""
    entry = _shipped().get(law)
    if entry is None:
        raise OperationsError(f"law_operations has no entry for law {law!r}")
    return entry.operations


__all__ = ["OPERATIONS_FILE", "SCOPES", "LawOperations", "OperationsError", "law_operations",
           "operations_of", "parse_operations"]
