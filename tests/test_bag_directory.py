"""Bag directories (rosbag2's ``ros2 bag record -o NAME`` layout): written for any recording
path that does not end in ``.mcap``, read by rosbags' ``Reader(DIR)``, and accepted by
``puma info``, ``report``, ``replay`` and ``identify`` beside a single ``.mcap`` file; a
directory that is not a readable bag directory is refused in one sentence (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from puma_bag import BagReader, BagWriter, OutputExistsError, resolve_recording
from puma_bag.bagdir import METADATA_FILE, ROOT_KEY, bag_file_of, is_bag_directory
from puma_msgs_py import topics
from puma_msgs_py.yamlfmt import safe_load
from puma_tools.cli import main as puma
from run_recordings import OfflineRecording, record_offline

PUMA = str(Path(sys.executable).with_name("puma"))


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    """The standard offline run recorded to the bag directory ``…/standard``."""
    return record_offline(tmp_path_factory.mktemp("bagdir") / "standard")


def test_a_path_not_ending_in_mcap_is_a_bag_directory() -> None:
    assert not is_bag_directory("runs/lead.mcap")
    assert is_bag_directory("runs/lead") and is_bag_directory("runs/lead/")
    assert bag_file_of("runs/lead/") == Path("runs/lead/lead_0.mcap")


def test_the_directory_holds_the_mcap_and_metadata_yaml_of_the_same_metadata(
    bag: OfflineRecording,
) -> None:
    assert sorted(p.name for p in bag.path.iterdir()) == [METADATA_FILE, "standard_0.mcap"]
    document = safe_load((bag.path / METADATA_FILE).read_text())
    assert list(document) == [ROOT_KEY]
    info = document[ROOT_KEY]
    with BagReader(bag.path / "standard_0.mcap") as reader:
        record = reader.bag_metadata
    assert info == record  # one BagMetadata: the MCAP's "rosbag2" record and metadata.yaml
    total = sum(bag.counts.values())
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["standard_0.mcap"]
    # the standard run: 6 s at h = 5 ms, log time k·h from 0 (run_recordings)
    assert info["files"] == [{
        "path": "standard_0.mcap", "starting_time": {"nanoseconds_since_epoch": 0},
        "duration": {"nanoseconds": 6_000_000_000}, "message_count": total,
    }]


def test_rosbags_reads_the_directory_and_decodes_its_messages(bag: OfflineRecording) -> None:
    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag.path) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == bag.counts
        assert reader.message_count == sum(bag.counts.values())
        states = [c for c in reader.connections if c.topic == topics.JOINT_STATES]
        connection, _, raw = next(reader.messages(connections=states))
        msg: Any = typestore.deserialize_cdr(raw, connection.msgtype)
    assert list(msg.name) == list(topics.JOINT_NAMES)
    np.testing.assert_array_equal(msg.position, bag.q[0])


def test_puma_info_and_report_read_the_directory_as_its_mcap_file(
    bag: OfflineRecording, capsys: pytest.CaptureFixture[str],
) -> None:
    for command in (["info"], ["report"]):
        outputs = []
        for path in (bag.path, bag.path / "standard_0.mcap"):
            assert puma([*command, str(path), "--json"]) == 0
            outputs.append(json.loads(capsys.readouterr().out))
        assert outputs[0] == outputs[1], command
    assert outputs[0]["joints"]  # the report's per-joint metrics


@pytest.mark.ros
def test_puma_replay_plays_the_directory(
    bag: OfflineRecording, capfd: pytest.CaptureFixture[str],
) -> None:
    code = puma(["replay", str(bag.path), "--rate", "20", "--no-progress",
                 "--topics", topics.JOINT_STATES])
    out = capfd.readouterr().out
    assert code == 0, out
    assert out.startswith(f"{bag.path}: published {bag.counts[topics.JOINT_STATES]} messages "
                          "on 1 topics; ")


def test_the_writer_refuses_an_existing_directory(tmp_path: Path) -> None:
    with pytest.raises(OutputExistsError, match=f"^{tmp_path} exists already, not overwriting"):
        BagWriter(tmp_path)
    with BagWriter(tmp_path, overwrite=True) as again:
        assert again.directory == tmp_path
    assert (tmp_path / METADATA_FILE).is_file()


def _no_metadata(folder: Path, source: Path) -> None:
    folder.mkdir()
    (folder / f"{folder.name}_0.mcap").write_bytes((source / "standard_0.mcap").read_bytes())


def _no_mcap(folder: Path, source: Path) -> None:
    folder.mkdir()
    (folder / METADATA_FILE).write_text((source / METADATA_FILE).read_text())


def _not_yaml(folder: Path, source: Path) -> None:
    _no_metadata(folder, source)
    (folder / METADATA_FILE).write_text("rosbag2_bagfile_information: [unclosed\n")


def _not_rosbag2(folder: Path, source: Path) -> None:
    _no_metadata(folder, source)
    (folder / METADATA_FILE).write_text("version: 9\n")


def _empty(folder: Path, source: Path) -> None:
    folder.mkdir()


# (how the directory ``d`` is made from the good one, what the refusal says; {d}: its path)
BAD_DIRECTORIES = {
    "without metadata.yaml": (_no_metadata, "{d} is a directory without metadata.yaml, not a "
                              "bag directory (a recording that was not closed: read {d}/d_0.mcap "
                              "itself)"),
    "empty": (_empty, "{d} is a directory without metadata.yaml, not a bag directory"),
    "without its mcap": (_no_mcap, "{d}: standard_0.mcap, the file its metadata.yaml names, "
                         "does not exist"),
    "metadata.yaml not YAML": (_not_yaml, "{d}/metadata.yaml is not YAML ("),
    "metadata.yaml not rosbag2's": (_not_rosbag2, "{d}/metadata.yaml has no "
                                    "rosbag2_bagfile_information map"),
}
COMMANDS = ["info", "report", "replay", "identify"]


@pytest.mark.parametrize("case", BAD_DIRECTORIES)
def test_a_bad_directory_is_refused_by_the_reader(
    bag: OfflineRecording, tmp_path: Path, case: str,
) -> None:
    make, sentence = BAD_DIRECTORIES[case]
    folder = tmp_path / "d"
    make(folder, bag.path)
    expected = sentence.format(d=folder)
    with pytest.raises(ValueError, match="^" + expected.replace("(", r"\(").replace(")", r"\)")):
        resolve_recording(folder)
    with pytest.raises(ValueError, match=r"^" + str(folder)):
        BagReader(folder)


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("case", BAD_DIRECTORIES)
def test_every_reading_command_refuses_a_bad_directory_in_one_line_exit_2(
    bag: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    command: str, case: str,
) -> None:
    make, sentence = BAD_DIRECTORIES[case]
    folder = tmp_path / "d"
    make(folder, bag.path)
    assert puma([command, str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {sentence.format(d=folder)}") and err.count("\n") == 1, err


@pytest.mark.ros
def test_puma_run_records_to_a_bag_directory(tmp_path: Path) -> None:
    """The whole graph (composed), its recorder's background writer closing the directory."""
    record = tmp_path / "short"
    ran = subprocess.run(
        [PUMA, "run", "--composed", "--from", "0", "0", "0", "--to", "0.1", "0", "0",
         "--duration", "0.25", "--run-length", "0.5", "--record", f"{record}/", "--json"],
        cwd=tmp_path, capture_output=True, text=True, timeout=90, check=False,
    )
    assert ran.returncode == 0, ran.stderr
    summary = json.loads(ran.stdout)
    assert summary["recording"] == str(record) and summary["recording_missing_steps"] == 0
    assert sorted(p.name for p in record.iterdir()) == [METADATA_FILE, "short_0.mcap"]
    with Reader(record) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts[topics.JOINT_STATES] == counts[topics.MOTOR_VOLTS] == 101  # 0.5 s, h = 5 ms
    again = subprocess.run([PUMA, "run", "--composed", "--record", str(record)], cwd=tmp_path,
                           capture_output=True, text=True, timeout=60, check=False)
    assert again.returncode == 2 and f"{record} exists already" in again.stderr
