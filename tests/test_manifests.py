"""Every package's ``package.xml`` names a rosdep key for each module outside the workspace that
its code (and its launch files) imports, so ``rosdep install`` on a clean machine installs it.

Imports are read with :mod:`ast`; the standard library needs no key. The contract loads its
message and service classes by type name (no import statement), so the packages of those
types are checked against ``puma_msgs_py``'s manifest on their own. Keys ending in ``-pip`` are
not in rosdistro: the repository ships their rules (``packaging/rosdep.yaml``).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest
import yaml

from puma_msgs_py import topics

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros_ws" / "src"
PACKAGES = sorted(p for p in SRC.iterdir() if (p / "package.xml").is_file())

# Python module -> its rosdep key (rosdistro's own, or ours with -pip).
MODULE_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "lz4": "python3-lz4",
    "zstandard": "python3-zstandard",
    "mcap": "python3-mcap-pip",
    "rosbags": "python3-rosbags-pip",
    "foxglove": "python3-foxglove-sdk-pip",
    "dask": "python3-dask-pip",
    "distributed": "python3-distributed-pip",
    "rclpy": "rclpy",
    "rcl_interfaces": "rcl_interfaces",
    "builtin_interfaces": "builtin_interfaces",
    "rosgraph_msgs": "rosgraph_msgs",
    "std_msgs": "std_msgs",
    "std_srvs": "std_srvs",
    "sensor_msgs": "sensor_msgs",
    "trajectory_msgs": "trajectory_msgs",
    "diagnostic_msgs": "diagnostic_msgs",
    "ament_index_python": "ament_index_python",
    "launch": "launch",
    "launch_ros": "launch_ros",
}


def _imports(path: Path) -> set[str]:
    """The top-level modules ``path`` imports (absolute imports only)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


def _outside(package: Path) -> set[str]:
    """The modules outside the workspace and the standard library that ``package`` imports."""
    files = [*(package / package.name).rglob("*.py"), *(package / "launch").glob("*.py")]
    workspace = {p.name for p in PACKAGES}
    return {
        module for path in files for module in _imports(path)
        if module not in sys.stdlib_module_names and module not in workspace
        and module != "__future__"
    }


def _declared(package: Path) -> set[str]:
    root = ElementTree.parse(package / "package.xml").getroot()
    return {e.text or "" for tag in ("depend", "exec_depend") for e in root.iter(tag)}


@pytest.mark.parametrize("package", PACKAGES, ids=lambda p: p.name)
def test_every_imported_module_has_its_rosdep_key_in_the_manifest(package: Path) -> None:
    modules = _outside(package)
    unknown = sorted(modules - set(MODULE_KEYS))
    assert unknown == [], f"{package.name} imports {unknown}: give each a rosdep key here"
    missing = sorted({MODULE_KEYS[m] for m in modules} - _declared(package))
    assert missing == [], f"{package.name}/package.xml lacks {missing}"


def test_the_contracts_message_packages_are_in_its_manifest() -> None:
    types = [*(spec.type_name for spec in topics.TOPICS.values()),
             *(spec.type_name for spec in topics.DERIVED_TOPICS.values()),
             *(spec.type_name for spec in topics.SERVICES.values())]
    needed = {name.split("/")[0] for name in types}
    assert needed - _declared(SRC / "puma_msgs_py") == set()


def test_every_pip_key_the_manifests_use_has_a_rule_in_the_shipped_rosdep_file() -> None:
    used = {key for package in PACKAGES for key in _declared(package) if key.endswith("-pip")}
    rules = yaml.safe_load((ROOT / "packaging" / "rosdep.yaml").read_text("utf-8"))
    assert used <= set(rules)
    for key in used:
        assert rules[key]["ubuntu"]["pip"]["packages"], key


def test_the_image_pip_installs_every_pip_key_at_its_requirements_pin() -> None:
    rules = yaml.safe_load((ROOT / "packaging" / "rosdep.yaml").read_text("utf-8"))
    dockerfile = (ROOT / "docker" / "Dockerfile").read_text("utf-8")
    pins = dict(line.split("==") for line in (ROOT / "requirements.txt").read_text().splitlines()
                if "==" in line and not line.startswith("#"))
    for key, rule in rules.items():
        assert key in dockerfile.split("--skip-keys", 1)[1].split("\n", 1)[0], key
        for package in rule["ubuntu"]["pip"]["packages"]:
            assert f"{package}=={pins[package]}" in dockerfile, package
