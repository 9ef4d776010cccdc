"""A namespaced arm's recording, read under the root's topic names.

``puma bringup --namespace arm2 --record`` records ``/arm2/joint_states``, ``/arm2/clock`` and
the rest; the report and the identification look for ``/joint_states``, ``/clock``.
:func:`arm_view` finds the arm's namespace in a recording (where its ``joint_states`` is) and
gives a view of the bag whose topics and messages carry the root's names.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from typing import Any, cast

from puma_bag import BagMessage, BagReader, TopicInfo
from puma_msgs_py import topics


class ArmNamespaceError(ValueError):
    """A recording holds more than one arm (the sentence names their namespaces)."""


def arm_namespace(names: Iterable[str]) -> str:
    """The namespace of the arm whose topics ``names`` hold (``""``: the root, ``"/arm2"``);
    :class:`ArmNamespaceError` when they hold several arms."""
    names = set(names)
    if topics.JOINT_STATES in names:
        return ""
    found = sorted(name.removesuffix(topics.JOINT_STATES) for name in names
                   if name.endswith(topics.JOINT_STATES))
    if len(found) > 1:
        raise ArmNamespaceError(
            f"the recording holds {len(found)} arms ({', '.join(found)}): give a recording of one"
        )
    return found[0] if found else ""


class _ArmView:
    """``bag`` with the arm's namespace taken off its topic names (only the arm's topics)."""

    def __init__(self, bag: BagReader, namespace: str) -> None:
        self._bag = bag
        self._prefix = namespace

    def __getattr__(self, name: str) -> Any:
        return getattr(self._bag, name)

    @property
    def topics(self) -> Mapping[str, TopicInfo]:
        prefix = self._prefix
        return {name.removeprefix(prefix): info for name, info in self._bag.topics.items()
                if name.startswith(prefix + "/")}

    def messages(
        self, names: str | Iterable[str] | None = None, **window: int | None
    ) -> Iterator[BagMessage]:
        wanted = None if names is None else [
            self._prefix + name for name in ([names] if isinstance(names, str) else names)]
        for message in self._bag.messages(wanted, **window):
            if message.topic.startswith(self._prefix + "/"):
                yield message._replace(topic=message.topic.removeprefix(self._prefix))


def arm_view(bag: BagReader) -> BagReader:
    """``bag`` itself for a recording of an arm at the root; a view under the root's names
    for a namespaced one (:func:`arm_namespace`)."""
    namespace = arm_namespace(bag.topics)
    # the view has every attribute of the reader (delegated) and the two it renames
    return bag if not namespace else cast(BagReader, _ArmView(bag, namespace))


__all__ = ["ArmNamespaceError", "arm_namespace", "arm_view"]
