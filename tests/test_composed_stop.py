"""A composed graph stops its nodes first and its recorder last, once it has their last words."""

from __future__ import annotations

from typing import Any

import pytest

from puma_bringup import launcher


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


def test_the_recorder_drains_after_every_other_node_is_destroyed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    destroyed: list[str] = []
    drained_after: list[list[str]] = []

    def drain(executor: Any, recorder: Any, quiet_s: float, max_s: float) -> None:
        drained_after.append(list(destroyed))

    monkeypatch.setattr(launcher, "RecorderNode", _Recorder)
    monkeypatch.setattr(launcher, "drain", drain)
    nodes: list[Any] = [_Node("plant", destroyed), _Recorder("recorder", destroyed),
                        _Node("dsp1", destroyed)]
    executor = _Executor()
    launcher._stop_composed(executor, nodes)
    assert drained_after == [["plant", "dsp1"]]  # while they ran it would never be quiet
    assert destroyed == executor.removed == ["plant", "dsp1", "recorder"]
    assert nodes == []
