"""Setpoint downloads decoded beside the loop: in order, whole, never holding the caller."""

from __future__ import annotations

import os
import threading
import time
from array import array

import pytest

from puma_dsp.downloads import DECODING_PRIORITY, Download, Downloads, decoding_policy
from puma_dsp.setpoints import JointTable, SetpointError


def table(start_ns: int) -> JointTable:
    q = array("d", [0.0, 0.1])
    return JointTable(start_ns, 5_000_000, q, q, q, array("d"))


def decode(data: bytes) -> JointTable | None:
    """b"" → an empty trajectory, b"bad" → refused, b"boom" → a bug, else a table at int(data)."""
    if data == b"":
        return None
    if data == b"bad":
        raise SetpointError("Setpoint 3 of joint1 is off the grid")
    if data == b"boom":
        raise ZeroDivisionError("division by zero")
    return table(int(data))


def taken_within(downloads: Downloads, n: int, timeout_s: float = 5.0) -> list[Download]:
    taken: list[Download] = []
    deadline = time.monotonic() + timeout_s
    while len(taken) < n and time.monotonic() < deadline:
        taken += downloads.take()
        time.sleep(0.001)
    return taken


@pytest.mark.parametrize("background", [False, True])
def test_downloads_come_out_in_order_with_their_refusals(background: bool) -> None:
    downloads = Downloads(decode, (SetpointError,), background=background)
    for data in (b"7", b"bad", b"", b"boom", b"9"):
        downloads.submit(data)
    taken = taken_within(downloads, 5)
    downloads.close()
    assert [d.refusal for d in taken] == [
        "", "Setpoint 3 of joint1 is off the grid", "",
        "ZeroDivisionError: division by zero", "",
    ]
    starts = [None if d.table is None else d.table.start_ns for d in taken]
    assert starts == [7, None, None, None, 9]


def test_without_a_thread_a_download_is_decoded_before_submit_returns() -> None:
    downloads = Downloads(decode, (SetpointError,), background=False)
    downloads.submit(b"3")
    [download] = downloads.take()
    assert download == Download(table(3))
    assert downloads.take() == []


def test_a_download_being_decoded_holds_neither_submit_nor_take() -> None:
    release = threading.Event()

    def slow(data: bytes) -> JointTable | None:
        assert release.wait(5.0)
        return decode(data)

    downloads = Downloads(slow, (SetpointError,), background=True)
    downloads.submit(b"1")  # returns while the decode waits
    assert downloads.take() == []  # the loop keeps its old table meanwhile
    release.set()
    [download] = taken_within(downloads, 1)
    downloads.close()
    assert download.table is not None and download.table.start_ns == 1


def test_a_real_time_loops_decoding_thread_runs_just_below_it_and_an_ordinary_ones_stays(
) -> None:
    seen: list[tuple[int, int]] = []

    def decode_under(policy: int, priority: int) -> None:
        try:
            os.sched_setscheduler(0, policy, os.sched_param(priority))
        except OSError:
            seen.append((-1, -1))
            return
        decoding_policy()
        seen.append((os.sched_getscheduler(0), os.sched_getparam(0).sched_priority))

    for policy, priority in ((os.SCHED_FIFO, 50), (os.SCHED_OTHER, 0)):
        thread = threading.Thread(target=decode_under, args=(policy, priority))
        thread.start()
        thread.join()
    if seen[0] == (-1, -1):
        pytest.skip("this host refuses SCHED_FIFO, so there is nothing to place")
    assert seen == [(os.SCHED_FIFO, DECODING_PRIORITY), (os.SCHED_OTHER, 0)]
