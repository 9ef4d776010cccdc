"""The package layout: each package imports only those below it, and no modules import in a loop.

Imports are read from the source with :mod:`ast` (nothing is imported), including imports made
inside functions and under ``TYPE_CHECKING``: a deferred import that hides a loop is still a loop.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path
from xml.etree import ElementTree

import pytest

SRC = Path(__file__).resolve().parents[1] / "ros_ws" / "src"

# package -> the project's packages it may import (besides itself): the DAG of docs/architecture.md.
ALLOWED: Mapping[str, frozenset[str]] = {
    "puma_msgs_py": frozenset(),
    "puma_description": frozenset({"puma_msgs_py"}),
    "puma_runtime": frozenset({"puma_msgs_py"}),
    "puma_bag": frozenset({"puma_msgs_py"}),
    "puma_sim": frozenset({"puma_msgs_py", "puma_description", "puma_runtime"}),
    "puma_dsp": frozenset({"puma_msgs_py", "puma_description", "puma_runtime"}),
    "puma_upper": frozenset({"puma_msgs_py", "puma_description", "puma_runtime"}),
    "puma_analysis": frozenset({"puma_msgs_py", "puma_description", "puma_bag"}),
    "puma_bringup": frozenset(
        {"puma_msgs_py", "puma_description", "puma_runtime", "puma_bag", "puma_sim", "puma_dsp",
         "puma_upper", "puma_analysis"}
    ),
    "puma_tools": frozenset(
        {"puma_msgs_py", "puma_description", "puma_runtime", "puma_bag", "puma_sim", "puma_dsp",
         "puma_upper", "puma_analysis", "puma_bringup"}
    ),
}


def module_files(src: Path) -> dict[str, Path]:
    """Every module of the workspace's packages: dotted name -> file."""
    modules: dict[str, Path] = {}
    for package in sorted(p for p in src.iterdir() if (p / "package.xml").is_file()):
        root = package / package.name
        for path in sorted(root.rglob("*.py")):
            parts = list(path.relative_to(package).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    return modules


def _absolute(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    """The absolute module an ``ImportFrom`` names (relative imports resolved)."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base.pop()
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, *([node.module] if node.module else [])])


def imports_of(module: str, path: Path, known: Iterable[str]) -> set[str]:
    """The project modules ``module`` imports: the deepest known module of each import."""
    known_set = set(known)
    found: set[str] = set()
    tree = ast.parse(path.read_text("utf-8"), str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            target = _absolute(module, node, path.name == "__init__.py")
            names = [f"{target}.{alias.name}" for alias in node.names] + [target]
        else:
            continue
        for name in names:
            parts = name.split(".")
            while parts and ".".join(parts) not in known_set:
                parts.pop()
            if parts:
                found.add(".".join(parts))
    found.discard(module)
    return found


def import_graph(src: Path) -> dict[str, set[str]]:
    """Module -> the project modules it imports."""
    modules = module_files(src)
    return {name: imports_of(name, path, modules) for name, path in modules.items()}


def forbidden_imports(graph: Mapping[str, set[str]]) -> list[str]:
    """One line per import that crosses the DAG the wrong way (or reaches an unknown package)."""
    lines = []
    for module, targets in sorted(graph.items()):
        package = module.split(".")[0]
        allowed = ALLOWED.get(package)
        for target in sorted(targets):
            other = target.split(".")[0]
            if other == package:
                continue
            if allowed is None or other not in allowed:
                lines.append(f"{module} imports {target}: {package} may not import {other}")
    return lines


def import_loops(graph: Mapping[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    loops: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph.get(node, ())):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                loops.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(loops)


def folder_graph(graph: Mapping[str, set[str]]) -> dict[str, set[str]]:
    """The same imports between folders: each module stands for its package's first-level
    subpackage (``puma_dsp.laws.pid`` → ``puma_dsp.laws``) or, at the top, for itself."""
    def folder(module: str) -> str:
        return ".".join(module.split(".")[:2])

    folders: dict[str, set[str]] = {}
    for module, targets in graph.items():
        folders.setdefault(folder(module), set()).update(folder(t) for t in targets)
    for name, targets in folders.items():
        targets.discard(name)
    return folders


def test_every_workspace_package_has_a_place_in_the_dag() -> None:
    packages = {p.name for p in SRC.iterdir() if (p / "package.xml").is_file()}
    assert packages == set(ALLOWED)


def manifest_dependencies(package: Path) -> set[str]:
    """The workspace packages a ``package.xml`` names as ``<depend>`` or ``<exec_depend>``."""
    root = ElementTree.parse(package / "package.xml").getroot()
    names = {e.text or "" for tag in ("depend", "exec_depend") for e in root.iter(tag)}
    return {name for name in names if name in ALLOWED}


def test_every_manifest_names_exactly_the_workspace_packages_its_code_imports() -> None:
    graph = import_graph(SRC)
    for package in sorted(ALLOWED):
        imported = {
            target.split(".")[0]
            for module, targets in graph.items()
            if module.split(".")[0] == package
            for target in targets
        } - {package}
        assert manifest_dependencies(SRC / package) == imported, package


def test_no_package_imports_one_above_it() -> None:
    assert forbidden_imports(import_graph(SRC)) == []


def test_no_modules_import_each_other_in_a_loop() -> None:
    assert import_loops(import_graph(SRC)) == []


def test_no_folders_import_each_other_in_a_loop() -> None:
    assert import_loops(folder_graph(import_graph(SRC))) == []


def shadowed_names(src: Path) -> list[str]:
    """Names a package's ``__init__`` binds (imports from other modules, definitions) that are
    also the names of submodules it does not load itself: the first import of such a submodule,
    anywhere, replaces the package's name with the module."""
    found = []
    for module, path in module_files(src).items():
        if path.name != "__init__.py":
            continue
        children = {p.stem for p in path.parent.glob("*.py")} | {
            p.parent.name for p in path.parent.glob("*/__init__.py")
        }
        bound: set[str] = set()
        loaded: set[str] = set()
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            if isinstance(node, ast.ImportFrom) and node.module not in (None, module):
                bound.update(a.asname or a.name for a in node.names)
                loaded.add(node.module.removeprefix(f"{module}."))
            elif isinstance(node, ast.FunctionDef | ast.ClassDef):
                bound.add(node.name)
        found += [f"{module}.{name} is both a name of {module} and a submodule it does not load"
                  for name in sorted((bound & children) - loaded)]
    return found


def test_no_package_name_is_shadowed_by_a_submodule() -> None:
    assert shadowed_names(SRC) == []


def _write(root: Path, files: Mapping[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_a_dsp_module_importing_the_simulator_is_named(tmp_path: Path) -> None:
    _write(tmp_path, {
        "puma_sim/package.xml": "", "puma_sim/puma_sim/__init__.py": "",
        "puma_sim/puma_sim/plant.py": "",
        "puma_dsp/package.xml": "", "puma_dsp/puma_dsp/__init__.py": "",
        "puma_dsp/puma_dsp/law.py": "def f():\n    from puma_sim.plant import Plant\n",
    })
    assert forbidden_imports(import_graph(tmp_path)) == [
        "puma_dsp.law imports puma_sim.plant: puma_dsp may not import puma_sim"
    ]


def test_a_function_named_like_its_sibling_module_is_found(tmp_path: Path) -> None:
    _write(tmp_path, {
        "puma_dsp/package.xml": "",
        "puma_dsp/puma_dsp/__init__.py": "",
        "puma_dsp/puma_dsp/ident/__init__.py": "from puma_dsp.ident.models import fit\n",
        "puma_dsp/puma_dsp/ident/models.py": "def fit():\n    pass\n",
        "puma_dsp/puma_dsp/ident/fit.py": "",
    })
    assert shadowed_names(tmp_path) == [
        "puma_dsp.ident.fit is both a name of puma_dsp.ident and a submodule it does not load"
    ]


@pytest.mark.parametrize(
    ("files", "loop"),
    [
        (  # a deferred import closes the loop
            {"a.py": "from puma_dsp import b\n", "b.py": "def f():\n    import puma_dsp.a\n"},
            ["puma_dsp.a", "puma_dsp.b"],
        ),
        (  # relative imports, through a package's __init__
            {
                "laws/__init__.py": "from .pid import Pid\n",
                "laws/pid.py": "from ..design import x\n",
                "design/__init__.py": "from puma_dsp.laws import Pid\n",
            },
            ["puma_dsp.design", "puma_dsp.laws", "puma_dsp.laws.pid"],
        ),
    ],
)
def test_a_planted_loop_is_found(tmp_path: Path, files: dict[str, str], loop: list[str]) -> None:
    _write(tmp_path, {"puma_dsp/package.xml": "", "puma_dsp/puma_dsp/__init__.py": ""})
    _write(tmp_path / "puma_dsp" / "puma_dsp", files)
    assert import_loops(import_graph(tmp_path)) == [loop]
