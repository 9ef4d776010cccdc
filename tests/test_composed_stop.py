"""A composed graph stops its nodes first and its recorder last, once it has their last words;
it destroys them only after that drain (a queued timer event may still run)."""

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
