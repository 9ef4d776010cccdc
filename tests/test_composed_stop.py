"""A composed graph stops its nodes first and its recorder last, once it has their last words,
and destroys them only after that drain (a queued timer event may still run); a run that did
not finish names another graph on its domain as the likely cause."""

from __future__ import annotations

from typing import Any

import pytest

from puma_bringup import launcher
from puma_bringup.monitor import RunMonitor


class _Node:
    def __init__(self, name: str, destroyed: list[str]) -> None:
        self.name = name
        self._destroyed = destroyed

    def destroy_node(self) -> None:
        self._destroyed.append(self.name)


class _Recorder(_Node):
    pass


class _Executor:
    def __init__(self) -> None:
        self.removed: list[str] = []

    def remove_node(self, node: _Node) -> None:
        self.removed.append(node.name)


def test_the_recorder_drains_once_the_others_are_off_the_executor_and_all_are_destroyed_after(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    destroyed: list[str] = []
    drained: list[tuple[list[str], list[str]]] = []  # (off the executor, destroyed) by then

    def drain(executor: Any, recorder: Any, quiet_s: float, max_s: float) -> None:
        drained.append((list(executor.removed), list(destroyed)))

    monkeypatch.setattr(launcher, "RecorderNode", _Recorder)
    monkeypatch.setattr(launcher, "drain", drain)
    nodes: list[Any] = [_Node("plant", destroyed), _Recorder("recorder", destroyed),
                        _Node("dsp1", destroyed)]
    executor = _Executor()
    launcher._stop_composed(executor, nodes)
    # off the executor (while they ran it would never be quiet), not yet destroyed
    assert drained == [(["plant", "dsp1"], [])]
    assert destroyed == executor.removed == ["plant", "dsp1", "recorder"]
    assert nodes == []


class _Monitor:
    def __init__(self, nodes: list[tuple[str, str]]) -> None:
        self.nodes = nodes

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return self.nodes


@pytest.mark.parametrize(("nodes", "sentence"), [
    ([("plant", "/"), ("board", "/")], ""),
    ([("plant", "/"), ("plant", "/arm2")], ""),  # two arms, each in its namespace
    ([("operator", "/"), ("operator", "/")], ""),  # not a node of the run
    ([("board", "/"), ("board", "/")], "2 nodes named /board on ROS_DOMAIN_ID 7: another graph "
                                       "may run on this domain"),
])
def test_twins_name_a_node_of_the_run_that_two_nodes_on_the_domain_share(
    monkeypatch: pytest.MonkeyPatch, nodes: list[tuple[str, str]], sentence: str,
) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "7")
    found = RunMonitor.twins(_Monitor(nodes), ["plant", "board"])  # type: ignore[arg-type]
    assert found.startswith(sentence) and bool(found) is bool(sentence)


@pytest.mark.parametrize(("outcome", "reason"), [
    (launcher.Outcome.FAULT, "board: watchdog; 2 nodes named /board"),
    (launcher.Outcome.OK, "board: watchdog"),  # a run that finished needs no cause
])
def test_a_run_that_did_not_finish_names_twins_as_its_likely_cause(
    outcome: launcher.Outcome, reason: str,
) -> None:
    monitor: Any = _Monitor([("board", "/"), ("board", "/")])
    monitor.twins = lambda names: RunMonitor.twins(monitor, names)
    said = launcher._with_likely_cause(outcome, "board: watchdog", monitor, ["board"])
    assert said.startswith(reason)
