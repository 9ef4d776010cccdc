"""Each node's shipped parameters file holds exactly its declared parameters, at their defaults.

The files (``config/*.yaml`` of each package, installed to ``share/<pkg>/config``) are what a
user starts a node with and edits; this pins them to the code, so a new parameter or a changed
default cannot leave them stale.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
import yaml
from rclpy.context import Context
from rclpy.node import Node

from puma_dsp.nodes.dsp import DspNode
from puma_runtime.node import prioritise_wall_time
from puma_sim.nodes.board import BoardNode
from puma_sim.nodes.plant import PlantNode

pytestmark = pytest.mark.ros

SRC = Path(__file__).parents[1] / "ros_ws/src"
#: parameters every rclpy node has, not the node's own
BUILT_IN = {"use_sim_time", "start_type_description_service"}
CASES = [
    (DspNode, SRC / "puma_dsp/config/dsp.yaml"),
    (PlantNode, SRC / "puma_sim/config/plant.yaml"),
    (BoardNode, SRC / "puma_sim/config/board.yaml"),
]


@pytest.fixture(autouse=True)
def _this_process_keeps_ordinary_scheduling(monkeypatch: pytest.MonkeyPatch) -> None:
    """The nodes' defaults are wall time with ``thread_priority`` 60/50: built here, they would
    put every thread of the test process under SCHED_FIFO. The parameter is still declared and
    compared; only its effect is left out."""
    def declared_only(node: Node, lockstep: bool, default: int) -> None:
        prioritise_wall_time(node, True, default)  # declared and checked, never applied

    for module in ("puma_dsp.nodes.dsp", "puma_sim.nodes.board", "puma_sim.nodes.plant"):
        monkeypatch.setattr(f"{module}.prioritise_wall_time", declared_only)


@pytest.fixture
def context() -> Iterator[Context]:
    ctx = Context()
    rclpy.init(context=ctx)
    yield ctx
    rclpy.shutdown(context=ctx)


def declared(node: Node) -> dict[str, Any]:
    names = sorted(set(node._parameters) - BUILT_IN)
    return {name: node.get_parameter(name).value for name in names}


@pytest.mark.parametrize(("factory", "path"), CASES, ids=lambda c: getattr(c, "name", ""))
def test_the_config_file_holds_every_parameter_at_its_default(
    context: Context, factory: type[Node], path: Path
) -> None:
    (node_name, section), = yaml.safe_load(path.read_text()).items()
    in_file = section["ros__parameters"]
    default = factory(context=context)  # type: ignore[call-arg]
    expected = declared(default)
    default.destroy_node()  # type: ignore[no-untyped-call]
    assert sorted(in_file) == sorted(expected)
    started = factory(  # type: ignore[call-arg]
        context=context, cli_args=["--ros-args", "--params-file", str(path),
                                   "-r", f"__node:={node_name}"],
    )
    assert declared(started) == expected
    started.destroy_node()  # type: ignore[no-untyped-call]
