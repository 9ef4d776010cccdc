"""Zombie Fast DDS shared-memory segments: found by their unlocked lock files, and removed."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

from puma_runtime.shm import MIN_AGE_S, remove_zombie_segments, zombie_segments

NOW = 1_000_000.0  # s since the epoch, the "now" of these tests


def _segment(directory: Path, name: str, created_s: float) -> Path:
    """A segment and its lock file, as Fast DDS leaves them, created at ``created_s``."""
    segment, lock = directory / name, directory / f"{name}_el"
    segment.write_bytes(b"\0" * 64)
    lock.touch()
    os.utime(lock, (created_s, created_s))
    return segment


def test_only_unlocked_segments_old_enough_and_created_since_are_zombies(tmp_path: Path) -> None:
    # dead: unlocked, 10 s old -> a zombie. live: its lock held (as a running participant
    # holds it). fresh: unlocked but younger than MIN_AGE_S (its creator may be about to lock
    # it). before: unlocked but created before `since`. A port and a stranger are not segments.
    dead = _segment(tmp_path, "fastrtps_0123456789abcdef", NOW - 10.0)
    live = _segment(tmp_path, "fastrtps_fedcba9876543210", NOW - 10.0)
    _segment(tmp_path, "fastrtps_00000000000000aa", NOW - MIN_AGE_S / 2)
    _segment(tmp_path, "fastrtps_00000000000000bb", NOW - 100.0)
    _segment(tmp_path, "fastrtps_port7411", NOW - 10.0)
    _segment(tmp_path, "notes", NOW - 10.0)
    with (tmp_path / f"{live.name}_el").open("rb") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        assert zombie_segments(tmp_path, since_s=NOW - 50.0, now_s=NOW) == [dead]
        assert zombie_segments(tmp_path, since_s=NOW - 200.0, now_s=NOW) == [
            tmp_path / "fastrtps_00000000000000bb", dead
        ]


def test_removing_zombies_deletes_the_segment_and_its_lock_file_and_nothing_else(
    tmp_path: Path,
) -> None:
    dead = _segment(tmp_path, "fastrtps_0123456789abcdef", 1.0)  # created long ago
    port = _segment(tmp_path, "fastrtps_port7411", 1.0)
    assert remove_zombie_segments(tmp_path) == [dead]
    assert sorted(p.name for p in tmp_path.iterdir()) == [port.name, f"{port.name}_el"]
    assert remove_zombie_segments(tmp_path) == []  # nothing left to do


def test_a_missing_directory_has_no_zombies(tmp_path: Path) -> None:
    assert zombie_segments(tmp_path / "absent") == []
