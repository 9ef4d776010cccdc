"""A namespaced arm's recording is reported and identified as the same arm at the root."""

from __future__ import annotations

from pathlib import Path

import pytest

from puma_analysis.arm_view import ArmNamespaceError, arm_namespace, arm_view
from puma_analysis.baginfo import open_recording
from puma_analysis.report import build_report
from puma_bag import BagReader, BagWriter
from puma_msgs_py import topics
from puma_msgs_py.qos import offered_qos_profiles_yaml
from puma_tools.cli import main
from puma_tools.identify.from_recording import read_words
from run_recordings import OfflineRecording, record_offline


@pytest.mark.parametrize(("names", "namespace"), [
    (["/joint_states", "/arm2/joint_states"], ""),  # the root's arm first
    (["/arm2/joint_states", "/arm2/clock", "/rosout"], "/arm2"),
    (["/lab/arm2/joint_states"], "/lab/arm2"),
    (["/rosout"], ""),  # no arm: the readers then say what is missing
])
def test_the_arms_namespace_is_where_its_joint_states_are(
    names: list[str], namespace: str,
) -> None:
    assert arm_namespace(names) == namespace


def test_a_recording_of_two_arms_is_refused_naming_both() -> None:
    with pytest.raises(ArmNamespaceError, match=r"holds 2 arms \(/arm1, /arm2\)"):
        arm_namespace(["/arm1/joint_states", "/arm2/joint_states"])


@pytest.fixture(scope="module")
def recordings(tmp_path_factory: pytest.TempPathFactory) -> tuple[OfflineRecording, Path]:
    """A standard run recorded at the root, and the same messages under /arm2."""
    folder = tmp_path_factory.mktemp("arm_view")
    root = record_offline(folder / "root.mcap")
    moved = folder / "arm2.mcap"
    with BagReader(root.path) as source, BagWriter(moved) as target:
        for name in source.topics:
            spec = topics.topic_spec(name)
            target.add_topic("/arm2" + name, spec.type_name, offered_qos_profiles_yaml(spec.qos))
        for message in source.messages():
            target.write("/arm2" + message.topic, message.data, message.log_time,
                         message.publish_time)
    return root, moved


def test_a_namespaced_recording_reports_the_same_metrics_as_at_the_root(
    recordings: tuple[OfflineRecording, Path],
) -> None:
    root, moved = recordings
    with open_recording(root.path) as a, open_recording(moved) as b:
        assert main(["report", str(moved)]) == 0
        want, got = build_report(a), build_report(arm_view(b))
    assert got.metrics == want.metrics and got.loop == want.loop


def test_a_namespaced_recording_gives_the_same_identification_words(
    recordings: tuple[OfflineRecording, Path],
) -> None:
    root, moved = recordings
    want, got = read_words(root.path), read_words(moved)
    assert (got.encoder == want.encoder).all() and (got.dac == want.dac).all()
