"""``puma info``: ``ros2 bag info``'s summary of a recording, its JSON, and files it cannot read:
cut at any byte it still answers (exit 0, saying it is truncated) unless not even the header is
there (exit 2, one sentence), as for a file that is not MCAP."""

from __future__ import annotations

import json
import random
import subprocess
import sys
from pathlib import Path

import pytest

from puma_bag import BagReader
from puma_bag.mcapfile import MAGIC, RECORD_HEADER
from puma_tools.cli import main
from run_recordings import OfflineRecording, record_offline

PUMA = str(Path(sys.executable).with_name("puma"))


@pytest.fixture(scope="module")
def standard(tmp_path_factory: pytest.TempPathFactory) -> OfflineRecording:
    return record_offline(tmp_path_factory.mktemp("info") / "standard.mcap")


def _header_end(data: bytes) -> int:
    """Offset just past the MCAP header record (magic, opcode, length, body)."""
    _, length = RECORD_HEADER.unpack_from(data, len(MAGIC))
    return len(MAGIC) + RECORD_HEADER.size + int(length)


def _json_info(path: Path, capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(["info", str(path), "--json"])
    out, err = capsys.readouterr()
    return code, out, err


def test_puma_info_prints_the_summary_of_a_recording(standard: OfflineRecording) -> None:
    out = subprocess.run([PUMA, "info", str(standard.path)], capture_output=True, text=True,
                         timeout=60, check=False)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "Files:             standard.mcap"
    assert "Duration:          6.000000000s" in lines
    assert "Messages:          10812" in lines
    assert ("                   Topic: /board/joint2/command | Type: sensor_msgs/msg/JointState "
            "| Count: 1201 | Rate: 200.0 Hz | Serialization Format: cdr") in lines
    assert lines[-1] == f"Status:            {standard.path}: 10812 messages on 18 topics over " \
                        "6.000 s."


def test_the_json_counts_are_the_readers(
    standard: OfflineRecording, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, _ = _json_info(standard.path, capsys)
    assert code == 0
    document = json.loads(out)
    with BagReader(standard.path) as bag:
        expected = {name: (t.type, t.message_count) for name, t in bag.topics.items()}
        assert document["message_count"] == bag.message_count
    assert {t["topic"]: (t["type"], t["count"]) for t in document["topics"]} == expected
    # What the recorder would have written: one message of each loop topic per step.
    assert {t["topic"]: t["count"] for t in document["topics"]} == standard.counts
    assert (document["duration_s"], document["start_ns"], document["end_ns"]) == (
        6.0, 0, 6_000_000_000,
    )
    assert document["truncated"] is False and document["compression"] == {"zstd": 7}
    rates = {t["topic"]: t["rate_hz"] for t in document["topics"]}
    assert rates["/joint_states"] == 200.0 and rates["/upper/setpoints"] is None


def test_info_never_crashes_on_a_file_cut_at_any_byte(
    standard: OfflineRecording, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = standard.path.read_bytes()
    header_end = _header_end(data)
    rng = random.Random(560)
    cuts = sorted({0, 1, 8, header_end - 1, header_end, *rng.sample(range(len(data)), 45)})
    cut = tmp_path / "cut.mcap"
    for size in cuts:
        cut.write_bytes(data[:size])
        code, out, err = _json_info(cut, capsys)
        if size < header_end:
            assert code == 2, size
            assert err == (f"error: {cut} is cut short before the end of its MCAP header ({size} "
                           "bytes): there is nothing to read in it\n")
            continue
        assert code == 0, (size, err)
        document = json.loads(out)
        assert document["truncated"] is True and "is truncated" in document["status"], size
        with BagReader(cut) as bag:
            assert document["message_count"] == bag.message_count, size


def test_a_file_that_is_not_mcap_exits_2_with_one_sentence(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    path.write_text("scenario: standard\n")
    out = subprocess.run([PUMA, "info", str(path)], capture_output=True, text=True, timeout=60,
                         check=False)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr == (f"error: {path} is not an MCAP file: it starts with b'scenario' instead "
                          "of the MCAP magic b'\\x89MCAP0\\r\\n'.\n")


def test_a_missing_file_exits_2_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, out, err = _json_info(tmp_path / "gone.mcap", capsys)
    assert (code, out) == (2, "")
    assert err == f"error: {tmp_path / 'gone.mcap'} does not exist\n"
