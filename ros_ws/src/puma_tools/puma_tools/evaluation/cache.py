"""Resumable campaigns: a case already computed for the same inputs and code is read back.

Each result is one JSON file in the cache directory, named by a hash of the case's inputs
(:meth:`~puma_tools.evaluation.cases.Case.inputs`) and of the *code version*: a hash of every
source and data file a case's result depends on (:func:`code_files`: the packages the run loop
is made of, the metrics, the evaluation's case and sweep modules). Editing the grading, the
report or the CLI recomputes nothing; editing a law or the plant recomputes everything. An
error result is never stored, so it is computed again next time. Files are written whole (a
temporary file renamed into place), so a campaign killed mid-way leaves only complete entries.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import tempfile
from importlib import util
from pathlib import Path
from typing import Any

from puma_tools.evaluation.cases import Case

_PACKAGES = (
    "puma_msgs_py", "puma_description", "puma_sim", "puma_dsp", "puma_upper", "puma_bringup",
)
_MODULES = (
    ("puma_analysis", "metrics.py"),
    ("puma_tools", "evaluation/cases.py"),
    ("puma_tools", "evaluation/arms.py"),
    ("puma_tools", "evaluation/robustness.py"),
)
_SUFFIXES = (".py", ".yaml")


def _package_dir(name: str) -> Path:
    spec = util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError(f"package {name!r} is not installed")
    return Path(next(iter(spec.submodule_search_locations)))


def code_files() -> list[Path]:
    """Every file the code version hashes, sorted."""
    roots = [_package_dir(name) for name in _PACKAGES]
    roots += [_package_dir(package) / part for package, part in _MODULES]
    files: set[Path] = set()
    for root in roots:
        if root.is_file():
            files.add(root)
        else:
            files.update(p for p in root.rglob("*") if p.suffix in _SUFFIXES and p.is_file())
    return sorted(files)


@functools.cache
def code_version() -> str:
    """A hash (hex) of :func:`code_files`' names and contents; fixed for this process."""
    digest = hashlib.sha256()
    for path in code_files():
        digest.update(f"{path.parent.name}/{path.name}\0".encode())
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def case_key(case: Case, version: str) -> str:
    """The cache key of ``case`` under code ``version``."""
    text = json.dumps({"inputs": case.inputs(), "code": version}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:40]


class CaseCache:
    """The results of computed cases in ``directory`` (None: a cache that keeps nothing)."""

    def __init__(self, directory: str | Path | None, version: str | None = None) -> None:
        self.directory = None if directory is None else Path(directory)
        self.version = version if version is not None else code_version()
        if self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)

    def _path(self, case: Case) -> Path | None:
        if self.directory is None:
            return None
        return self.directory / f"{case_key(case, self.version)}.json"

    def get(self, case: Case) -> dict[str, Any] | None:
        """The stored result of ``case``, or None (not computed, or unreadable)."""
        path = self._path(case)
        if path is None or not path.exists():
            return None
        try:
            entry = json.loads(path.read_text("utf-8"))
        except (OSError, ValueError):
            return None
        result = entry.get("result") if isinstance(entry, dict) else None
        return result if isinstance(result, dict) else None

    def put(self, case: Case, result: dict[str, Any]) -> None:
        """Store ``result`` of ``case`` (not if it is an error, or the cache keeps nothing)."""
        path = self._path(case)
        if path is None or "error" in result:
            return
        entry = {"inputs": case.inputs(), "code": self.version, "result": result}
        handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=".case-", suffix=".json")
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as out:
                json.dump(entry, out)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


__all__ = ["CaseCache", "case_key", "code_files", "code_version"]
