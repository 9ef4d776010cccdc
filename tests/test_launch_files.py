"""The launch files, as far as they can be run here: launch and launch_ros are not on PyPI, so
they are stood in for by recording fakes, and each file's description is built and read back.

What this shows: every argument has a description (and its choices where it has a fixed set),
every node of the graph is launched with its installed config first and the graph's values
after, and ``puma_run.launch.py`` ends the launch when the plant exits (the plant's
``exit_when_finished``). What it cannot show: that Jazzy's launch runs them; that is for a full
ROS install (``ros2 launch puma_bringup puma_run.launch.py``).
"""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path
from typing import Any

import pytest

LAUNCH = Path(__file__).resolve().parents[1] / "ros_ws" / "src" / "puma_bringup" / "launch"


class _Recorded:
    """A stand-in for a launch action or event: keeps what it was built with."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self.args, self.kwargs = args, kwargs


class _Configuration:
    def __init__(self, name: str) -> None:
        self.name = name

    def perform(self, context: dict[str, str]) -> str:
        return context[self.name]


@pytest.fixture
def launch_stand_ins(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fake ``launch``, ``launch.actions`` … and ``launch_ros.actions`` modules."""
    names = {
        "launch": ["LaunchContext", "LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument", "EmitEvent", "OpaqueFunction",
                           "RegisterEventHandler"],
        "launch.event_handlers": ["OnProcessExit"],
        "launch.events": ["Shutdown"],
        "launch.substitutions": [],
        "launch_ros": [],
        "launch_ros.actions": ["Node"],
    }
    for module, classes in names.items():
        fake = types.ModuleType(module)
        for cls in classes:
            setattr(fake, cls, type(cls, (_Recorded,), {}))
        monkeypatch.setitem(sys.modules, module, fake)
    sys.modules["launch.substitutions"].LaunchConfiguration = _Configuration  # type: ignore[attr-defined]


def _load(name: str) -> Any:
    spec = importlib.util.spec_from_file_location(name.replace(".", "_"), LAUNCH / name)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _described(module: Any) -> tuple[dict[str, Any], Any]:
    """The declared arguments by name, and the OpaqueFunction's function."""
    actions = module.generate_launch_description().args[0]
    declared = {a.args[0]: a.kwargs for a in actions if type(a).__name__ == "DeclareLaunchArgument"}
    (opaque,) = [a for a in actions if type(a).__name__ == "OpaqueFunction"]
    return declared, opaque.kwargs["function"]


@pytest.mark.usefixtures("launch_stand_ins")
@pytest.mark.parametrize("name", ["puma_run.launch.py", "puma_bringup.launch.py"])
def test_every_launch_argument_is_described_and_the_fixed_ones_have_choices(name: str) -> None:
    declared, _ = _described(_load(name))
    assert all(kwargs["description"] for kwargs in declared.values())
    assert "pid" in declared["law"]["choices"]
    assert declared["clock"]["choices"] == ["sim", "wall"]
    assert declared["homing"]["choices"] == ["true", "false"]


@pytest.mark.usefixtures("launch_stand_ins")
def test_the_run_launch_gives_installed_configs_first_and_ends_when_the_plant_exits(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    module = _load("puma_run.launch.py")
    monkeypatch.setattr(module, "installed_parameter_files",
                        lambda spec: [f"/share/{spec.package}/config/{spec.name}.yaml"])
    declared, nodes_of = _described(module)
    actions = nodes_of({name: kwargs["default_value"] for name, kwargs in declared.items()})
    nodes = {a.kwargs["name"]: a for a in actions if type(a).__name__ == "Node"}
    assert set(nodes) == {"plant", "board", "dsp1", "dsp2", "dsp3", "upper"}
    for name, node in nodes.items():
        first, values, *extra = node.kwargs["parameters"]
        assert first.endswith(f"/config/{name}.yaml") and isinstance(values, dict)
        assert extra == ([{"exit_when_finished": True}] if name == "plant" else [])
    (handler,) = [a for a in actions if type(a).__name__ == "RegisterEventHandler"]
    on_exit = handler.args[0]
    assert on_exit.kwargs["target_action"] is nodes["plant"]
    (emit,) = on_exit.kwargs["on_exit"]
    assert type(emit.kwargs["event"]).__name__ == "Shutdown"
