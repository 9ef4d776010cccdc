"""A dask scheduler and workers started as processes on localhost, for tests and benchmarks.

:func:`dask_cluster` starts ``dask scheduler --port 0`` (its address read from the
``--scheduler-file`` it writes) and single-thread workers without nannies (a killed worker stays
dead), waits for them with a timeout, and kills every process on exit.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

from distributed import Client

DASK = str(Path(sys.executable).with_name("dask"))
WAIT_S = 60.0


def _start(argv: list[str], log: Path) -> subprocess.Popen[bytes]:
    with log.open("wb") as out:
        return subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)


def stop(process: subprocess.Popen[bytes]) -> None:
    """Kill ``process`` and its session (SIGKILL) if it still runs, and reap it."""
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=WAIT_S)


Cluster = tuple[str, Client, list[subprocess.Popen[bytes]]]


@contextlib.contextmanager
def dask_cluster(tmp: Path, workers: int) -> Iterator[Cluster]:
    """A scheduler on a free port and ``workers`` single-thread workers without nannies (a
    killed worker stays dead); its address, a client on it, the worker processes."""
    file = tmp / "scheduler.json"
    processes = [_start([DASK, "scheduler", "--port", "0", "--no-dashboard",
                         "--scheduler-file", str(file)], tmp / "scheduler.log")]
    try:
        for i in range(workers):
            processes.append(_start([DASK, "worker", "--scheduler-file", str(file), "--nthreads",
                                     "1", "--no-nanny", "--no-dashboard", "--name", f"w{i}"],
                                    tmp / f"worker{i}.log"))
        # The client waits (up to its timeout) for the scheduler to write its file.
        with Client(scheduler_file=str(file), timeout=WAIT_S) as client:
            client.wait_for_workers(workers, timeout=WAIT_S)
            yield client.scheduler.address, client, processes[1:]
    finally:
        for process in reversed(processes):
            stop(process)


__all__ = ["DASK", "WAIT_S", "Cluster", "dask_cluster", "stop"]
