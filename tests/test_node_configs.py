"""Each node's shipped parameters file holds exactly its declared parameters, at their defaults.

The files (``config/*.yaml`` of each package, installed to ``share/<pkg>/config``) are what a
user starts a node with and edits; this pins them to the code, so a new parameter or a changed
default cannot leave them stale.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import rclpy
import yaml
from rcl_interfaces.srv import SetParameters
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from puma_dsp.nodes.dsp import DspNode
from puma_runtime.node import make_executor, prioritise_wall_time
from puma_sim.nodes.board import BoardNode
from puma_sim.nodes.plant import PlantNode
from puma_upper.nodes.upper import UpperNode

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


def _numbers(node: Node) -> dict[str, Any]:
    """The node's own parameters that are a single number (not bool), with their descriptors."""
    values = {name: node.get_parameter_or(name).value
              for name in sorted(set(node._parameters) - BUILT_IN)}
    return {
        name: node.describe_parameter(name) for name, value in values.items()
        if isinstance(value, int | float) and not isinstance(value, bool)
        and not name.startswith("gains.")  # each law checks its own, with the unit
    }


@pytest.mark.parametrize("factory", [PlantNode, BoardNode, DspNode, UpperNode],
                         ids=lambda f: f.__name__)
def test_every_number_parameter_has_a_range_in_its_descriptor(
    context: Context, factory: type[Node]
) -> None:
    node = factory(context=context)  # type: ignore[call-arg]
    try:
        missing = [name for name, d in _numbers(node).items()
                   if not (d.floating_point_range or d.integer_range)]
    finally:
        node.destroy_node()  # type: ignore[no-untyped-call]
    assert missing == []


@pytest.mark.parametrize(("factory", "name", "value", "sentence"), [
    (PlantNode, "h", 0.5, "parameter h: 0.5 is outside its range 0.0001..0.1"),
    (PlantNode, "payload_mass", -1.0, "parameter payload_mass: -1.0 is outside its range 0..100"),
    (BoardNode, "watchdog_periods", 0,
     "parameter watchdog_periods: 0 is outside its range 1..1000"),
    (DspNode, "joint", 4, "parameter joint: 4 is outside its range 1..3"),
    (DspNode, "path_tolerance", -0.1, "parameter path_tolerance: -0.1 is outside its range 0..6.3"),
])
def test_a_number_outside_its_range_refuses_to_start_naming_it(
    context: Context, factory: type[Node], name: str, value: Any, sentence: str
) -> None:
    with pytest.raises(ValueError) as refused:
        factory(context=context, parameter_overrides=[  # type: ignore[call-arg]
            Parameter(name, value=value)])  # type: ignore[no-untyped-call]
    assert str(refused.value) == sentence


@pytest.mark.parametrize(("factory", "name", "value", "sentence"), [
    (DspNode, "gains.kp", math.nan,
     "parameter gains.kp is not declared by /dsp (it declares gains.kg, gains.td, gains.ti)"),
    (DspNode, "gains.kg", math.nan,
     "pid gain kg of joint 1 is nan V/rad; it must be a finite non-negative number"),
    (DspNode, "gains.kg", "fast", "Wrong parameter type, expected 'Type.DOUBLE' got 'Type.STRING'"),
    (PlantNode, "payload", 1.0, "parameter payload is not declared by /plant"),
    (UpperNode, "method", "quintic", "quintic"),
    (UpperNode, "speed", 2.0, "parameter speed is not declared by /upper"),
])
def test_the_parameter_service_refuses_a_bad_or_undeclared_parameter_naming_it(
    context: Context, factory: type[Node], name: str, value: Any, sentence: str
) -> None:
    """What ``ros2 param set`` shows: the reason from the node's set_parameters service."""
    node = factory(context=context)  # type: ignore[call-arg]
    client_node = Node("param_client", context=context)
    executor = make_executor(context)
    executor.add_node(node)
    executor.add_node(client_node)
    try:
        client = client_node.create_client(
            SetParameters, f"{node.get_fully_qualified_name()}/set_parameters")
        assert client.wait_for_service(timeout_sec=10.0)
        request = SetParameters.Request(parameters=[
            Parameter(name, value=value).to_parameter_msg()])  # type: ignore[no-untyped-call]
        future = client.call_async(request)
        executor.spin_until_future_complete(future, timeout_sec=10.0)
        assert future.done()  # type: ignore[no-untyped-call]
        (result,) = future.result().results  # type: ignore[no-untyped-call]
    finally:
        executor.shutdown()
        client_node.destroy_node()  # type: ignore[no-untyped-call]
        node.destroy_node()  # type: ignore[no-untyped-call]
    assert not result.successful
    assert sentence in result.reason
