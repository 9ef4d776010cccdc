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
