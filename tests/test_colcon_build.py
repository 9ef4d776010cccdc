"""``colcon build --symlink-install`` of ``ros_ws/src``, as on a full ROS Jazzy install, and the
install space it gives: every console script starts from ``install/<pkg>/lib/<pkg>/<exe>``
with the environment of ``install/setup.bash``, and the commands the Docker image documents
(``ros2 run puma_tools puma …``) run through the image's own entry point.

The workspace is built once per module into ``tmp_path`` (build, install and log bases there;
the sources stay untouched). The venv is the underlay, as ``/opt/ros/jazzy`` is in the image:
``AMENT_PREFIX_PATH`` names it (tests/conftest.py) and the message packages' ``share/`` is
there. ``ros2 run PKG EXE ARGS`` is what ros2cli runs: ``install/PKG/lib/PKG/EXE ARGS``.

The console scripts are read from each package's ``setup.py``. rclpy nodes have no ``--help``
(``rclpy.init`` ignores what is not ``--ros-args``, and the node would spin); each node is
started with a parameter it refuses instead, the one-sentence refusal documented in
docs/open-arm.md ("The nodes by hand"): exit 2 and the sentence prove the executable found its
package, imported it and rclpy, and built the node up to its parameter check.
"""

from __future__ import annotations

import ast
import json
import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros_ws" / "src"
PACKAGES = sorted(p.name for p in SRC.iterdir() if (p / "package.xml").is_file())
DOCKERFILE = ROOT / "docker" / "Dockerfile"
DOCKER_DOC = ROOT / "docs" / "docker.md"
COLCON = Path(sys.executable).with_name("colcon")
BUILD_TIMEOUT_S = 300.0
RUN_TIMEOUT_S = 60.0

pytestmark = pytest.mark.timeout(BUILD_TIMEOUT_S + 60.0)  # the module's build is in the first


def console_scripts(package: str) -> list[str]:
    """The console script names of ``package``'s ``setup.py`` (its ``entry_points`` literal)."""
    tree = ast.parse((SRC / package / "setup.py").read_text("utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "entry_points":
            points = ast.literal_eval(node.value)
            return [spec.split("=")[0].strip() for spec in points.get("console_scripts", [])]
    return []


SCRIPTS = [(package, name) for package in PACKAGES for name in console_scripts(package)]
CLI = ("puma_tools", "puma")

# Each node's refusal: (its --ros-args, the sentence it prints on stderr, after "error: ").
NODE_REFUSALS = {
    "puma_plant": (["-p", "h:=0.5"], "parameter h: 0.5 is outside its range 0.0001..0.1"),
    "puma_board": (["-p", "reply_timeout_s:=0.0"],
                   "parameter reply_timeout_s: 0.0 is outside its range 0.001..3600"),
    "puma_dsp": (["-p", "joint:=7"], "parameter joint: 7 is outside its range 1..3"),
    "puma_upper": (["-p", "method:=434"], "parameter method: 434 is not of type str"),
    "puma_recorder": ([], "recorder parameter path is empty; give the output .mcap file or "
                          "bag directory"),
    "puma_player": (["-p", "rate:=0.0"], "parameter rate: 0.0 is outside its range"),
}


@dataclass(frozen=True)
class Workspace:
    """A built workspace: ``root`` holds build/, install/, log/ (the image's /ws)."""

    root: Path
    env: dict[str, str]  #: the environment after ``source install/setup.bash``

    @property
    def install(self) -> Path:
        return self.root / "install"

    def executable(self, package: str, name: str) -> Path:
        """What ``ros2 run package name`` starts."""
        return self.install / package / "lib" / package / name


def image_build_options() -> list[str]:
    """The options of the image's ``colcon build`` (``RUN … && colcon build OPTIONS``)."""
    match = re.search(r"colcon build([^\n&]*)", DOCKERFILE.read_text())
    assert match, "docker/Dockerfile runs no colcon build"
    return shlex.split(match.group(1))


def entry_point() -> list[str]:
    """The image's ENTRYPOINT (a JSON list: ``bash -c 'source … && exec "$@"' --``)."""
    match = re.search(r"^ENTRYPOINT\s+(\[.*\])\s*$", DOCKERFILE.read_text(), re.MULTILINE)
    assert match, "docker/Dockerfile has no JSON ENTRYPOINT"
    return list(json.loads(match.group(1)))


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Workspace:
    root = tmp_path_factory.mktemp("ws")
    build = subprocess.run(
        [str(COLCON), "--log-base", str(root / "log"), "build", *image_build_options(),
         "--base-paths", str(SRC), "--build-base", str(root / "build"),
         "--install-base", str(root / "install")],
        cwd=root, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S, check=False,
    )
    assert build.returncode == 0, build.stdout + build.stderr
    source = entry_point()[2].split("&&")[0].strip().replace("/ws/", f"{root}/")
    dumped = subprocess.run(["bash", "-c", f"{source} && env -0"], capture_output=True,
                            timeout=RUN_TIMEOUT_S, check=True)
    env = dict(line.split("=", 1) for line in dumped.stdout.decode().split("\0") if "=" in line)
    return Workspace(root, env)


def test_colcon_builds_every_package(workspace: Workspace) -> None:
    assert image_build_options() == ["--symlink-install"]
    built = sorted(p.name for p in workspace.install.iterdir() if p.is_dir())
    assert built == PACKAGES
    # symlink install: the package sources are the repository's, by link
    assert (workspace.root / "build" / "puma_bag" / "puma_bag").resolve() == (
        SRC / "puma_bag" / "puma_bag")


def test_the_install_space_resolves_every_package_to_itself(workspace: Workspace) -> None:
    """Ahead of the venv's editable installs: modules from build/, share/ from install/."""
    probe = (
        "import importlib, json, sys\n"
        "from ament_index_python.packages import get_package_share_directory as share\n"
        "names = sys.argv[1:]\n"
        "print(json.dumps({n: [importlib.import_module(n).__file__, share(n)] for n in names}))"
    )
    found = subprocess.run([sys.executable, "-c", probe, *PACKAGES], env=workspace.env,
                           capture_output=True, text=True, timeout=RUN_TIMEOUT_S, check=False)
    assert found.returncode == 0, found.stderr
    for package, (module, share) in json.loads(found.stdout).items():
        assert Path(module).is_relative_to(workspace.root / "build" / package), module
        assert Path(share) == workspace.install / package / "share" / package


def test_the_node_table_is_every_node_console_script() -> None:
    assert {name for package, name in SCRIPTS if (package, name) != CLI} == set(NODE_REFUSALS)
    assert CLI in SCRIPTS


@pytest.mark.parametrize(("package", "name"), SCRIPTS, ids=[name for _, name in SCRIPTS])
def test_every_console_script_starts_from_the_install_space(
    workspace: Workspace, package: str, name: str, tmp_path: Path,
) -> None:
    executable = workspace.executable(package, name)
    assert os.access(executable, os.X_OK), executable
    if (package, name) == CLI:
        args, code, expected = ["--help"], 0, "usage: puma"
    else:
        ros_args, sentence = NODE_REFUSALS[name]
        args, code, expected = ["--ros-args", *ros_args], 2, f"error: {sentence}"
    ran = subprocess.run([str(executable), *args], env=workspace.env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=RUN_TIMEOUT_S, check=False)
    assert ran.returncode == code, ran.stdout + ran.stderr
    assert expected in ran.stdout + ran.stderr
    assert "Traceback" not in ran.stderr


def documented_ros2_runs() -> list[list[str]]:
    """Every ``ros2 run …`` of the Dockerfile (comments and CMD) and docs/docker.md."""
    runs = [shlex.split(match) for text in (DOCKERFILE.read_text(), DOCKER_DOC.read_text())
            for match in re.findall(r"(ros2 run [a-z_]+ [a-z_]+[^\n`\"]*)", text)]
    cmd = re.search(r"^CMD\s+(\[.*\])\s*$", DOCKERFILE.read_text(), re.MULTILINE)
    assert cmd, "docker/Dockerfile has no JSON CMD"
    runs.append(json.loads(cmd.group(1)))
    return [run for i, run in enumerate(runs) if run not in runs[:i]]


RUNS = documented_ros2_runs()


def test_the_documented_commands_are_found() -> None:
    assert ["ros2", "run", "puma_tools", "puma", "--help"] in RUNS
    assert len(RUNS) >= 4


@pytest.mark.parametrize("command", RUNS, ids=[" ".join(run[4:]) or "cmd" for run in RUNS])
def test_the_images_commands_run_through_its_entry_point(
    workspace: Workspace, command: list[str], tmp_path: Path,
) -> None:
    """``docker run IMAGE ros2 run PKG EXE ARGS``: the entry point sources setup.bash, execs."""
    _ros2, _run, package, name, *args = command
    entry = [part.replace("/ws/", f"{workspace.root}/") for part in entry_point()]
    env = {k: v for k, v in os.environ.items() if not k.startswith(("COLCON_", "PYTHONPATH"))}
    ran = subprocess.run([*entry, str(workspace.executable(package, name)), *args], env=env,
                         cwd=tmp_path, capture_output=True, text=True, timeout=RUN_TIMEOUT_S,
                         check=False)
    assert ran.returncode == 0, ran.stdout + ran.stderr
    assert "Traceback" not in ran.stderr
    if args == ["--help"]:
        assert ran.stdout.startswith(f"usage: {name}")
