"""Where a campaign's cases run: this process, a local dask cluster, or a running scheduler.

:class:`Engine` runs a list of cases and hands every result back as it arrives. With one job
and no scheduler the cases run here, one after the other. Otherwise they are dask.distributed
tasks: on an in-process ``LocalCluster`` of ``jobs`` worker processes (one thread each, started
on the first case to compute, closed with the engine), or on the scheduler at
``tcp://HOST:PORT`` and whatever workers have joined it. A worker that dies mid-campaign costs
only the cases it held: the scheduler gives them to another worker. Every worker checks that
it runs the client's code (:func:`~puma_tools.evaluation.cache.code_version`) before a case,
so a result never comes from other code than the one the cache files it under. A case the
cluster gives up on (its workers died three times running it) is reported as failed, like a
case that raises. Ctrl-C is the command's: the local cluster's workers ignore SIGINT (a
terminal sends it to the whole process group), and the engine closes them as it exits.
"""

from __future__ import annotations

import contextlib
import json
import logging
import pickle
import re
import signal
import subprocess
import sys
import tempfile
import threading
import uuid
from collections.abc import Callable, Iterator
from pathlib import Path
from types import TracebackType
from typing import Any

from puma_tools.evaluation.cache import code_version
from puma_tools.evaluation.cases import Case, run_case, worker_init

SCHEDULER_PATTERN = re.compile(r"^tcp://[A-Za-z0-9.\-\[\]:]+:\d{1,5}$")
"""What ``--scheduler`` accepts: ``tcp://HOST:PORT``."""

CONNECT_TIMEOUT_S = 10.0
"""How long to try to reach a scheduler before refusing it."""

GRAPH_CASE_TIMEOUT_S = 3600.0
"""The longest a graph case's own process may take (its runs time out well before)."""


class EngineError(ValueError):
    """A scheduler that cannot be used (malformed, unreachable); the message names it."""


def check_scheduler(address: object) -> str:
    """``address`` as ``tcp://HOST:PORT``, or EngineError naming it."""
    if not isinstance(address, str) or not SCHEDULER_PATTERN.match(address):
        raise EngineError(f"scheduler must be tcp://HOST:PORT, got {address!r}")
    port = int(address.rsplit(":", 1)[1])
    if not 0 < port < 65536:
        raise EngineError(f"scheduler port must be 1-65535, got {address!r}")
    return address


def run_checked(case: Case, version: str) -> dict[str, Any]:
    """A worker's task: :func:`run_case`, refused if this worker runs other code.

    A graph case needs a main thread (the launcher handles signals), which a dask worker's task
    thread is not: it runs in a process of its own (``python -m
    puma_tools.evaluation.engine CASE RESULT``)."""
    mine = code_version()
    if mine != version:
        return {"error": f"{case.name}: this worker runs other code ({mine[:12]}) than the "
                         f"campaign ({version[:12]}): install the same project on every worker",
                "case_s": 0.0}
    if case.settings.graph and threading.current_thread() is not threading.main_thread():
        return _run_in_process(case)
    return run_case(case)


def _run_in_process(case: Case) -> dict[str, Any]:
    with tempfile.TemporaryDirectory(prefix="puma-evaluate-case-") as tmp:
        given, taken = Path(tmp) / "case.pickle", Path(tmp) / "result.json"
        given.write_bytes(pickle.dumps(case))
        try:
            done = subprocess.run(
                [sys.executable, "-m", "puma_tools.evaluation.engine", str(given), str(taken)],
                stdin=subprocess.DEVNULL, capture_output=True, timeout=GRAPH_CASE_TIMEOUT_S,
                check=False,
            )
        except subprocess.TimeoutExpired:
            return {"error": f"{case.name}: its process took over {GRAPH_CASE_TIMEOUT_S:g} s",
                    "case_s": GRAPH_CASE_TIMEOUT_S}
        if done.returncode != 0 or not taken.exists():
            tail = done.stderr.decode(errors="replace").strip().splitlines()[-1:]
            return {"error": f"{case.name}: its process exited with {done.returncode}"
                             + (f": {tail[0]}" if tail else ""), "case_s": 0.0}
        result: dict[str, Any] = json.loads(taken.read_text("utf-8"))
        return result


def _worker_plugin() -> Any:
    from distributed.diagnostics.plugin import WorkerPlugin  # noqa: PLC0415 - dask on demand

    class _Init(WorkerPlugin):
        """Runs :func:`worker_init` in every worker (graph runs: a DDS domain of its own)."""

        name = "puma-evaluate-worker-init"

        def setup(self, worker: Any) -> None:
            worker_init()

    return _Init()


@contextlib.contextmanager
def _children_ignore_sigint() -> Iterator[None]:
    """SIGINT ignored while the block starts processes, which inherit that (through exec
    too: Python then installs no handler of its own), so a Ctrl-C meant for the command
    prints no worker's traceback. In the main thread only (where Python handles signals)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


Done = Callable[[Case, dict[str, Any]], None]


class Engine:
    """Runs cases here (``jobs`` 1, no scheduler), on a local cluster, or on ``scheduler``.

    A context manager; the scheduler is reached on entry (EngineError if it cannot be, before
    any case runs), the local cluster is started on the first case to compute.
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None) -> None:
        self.jobs = jobs
        self.scheduler = None if scheduler is None else check_scheduler(scheduler)
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> Engine:
        if self.scheduler is not None:
            self._connect()
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None,
                 trace: TracebackType | None) -> None:
        self.close()

    @property
    def local(self) -> bool:
        """True when cases run in this process, one at a time."""
        return self.scheduler is None and self.jobs == 1

    def _connect(self) -> Any:
        if self._client is not None:
            return self._client
        from distributed import Client, LocalCluster  # noqa: PLC0415 - dask on demand

        if self.scheduler is None:
            # Logs below CRITICAL silenced: a worker's failure reaches the campaign through its
            # cases' futures (a failed case), and a Ctrl-C's close can leave a worker's last
            # heartbeat to find the scheduler gone, which distributed logs as an ERROR.
            with _children_ignore_sigint():
                self._cluster = LocalCluster(
                    n_workers=self.jobs, threads_per_worker=1, processes=True,
                    dashboard_address=None, silence_logs=logging.CRITICAL,
                )
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S)
            except (OSError, TimeoutError) as error:
                raise EngineError(
                    f"cannot reach the scheduler at {self.scheduler} within "
                    f"{CONNECT_TIMEOUT_S:g} s: {error}"
                ) from None
        self._client.register_plugin(_worker_plugin())
        return self._client

    def close(self) -> None:
        """Disconnect from the scheduler; stop the local cluster if this engine started it."""
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def run(self, todo: list[Case], on_done: Done) -> None:
        """Run ``todo`` (in that order of submission); ``on_done(case, result)`` as each ends."""
        if self.local or (self.scheduler is None and len(todo) <= 1):
            for case in todo:
                on_done(case, run_case(case))
            return
        from distributed import as_completed  # noqa: PLC0415 - dask on demand

        client = self._connect()
        version = code_version()
        token = uuid.uuid4().hex[:12]  # this run's keys, apart from other clients' on the cluster
        futures = {
            client.submit(run_checked, case, version, pure=False,
                          key=f"{case.name}-{token}-{i}"): case
            for i, case in enumerate(todo)
        }
        try:
            for future in as_completed(futures, loop=client.loop):
                case = futures[future]
                try:
                    result = future.result()
                except Exception as error:  # the cluster lost it (KilledWorker …): reported
                    result = {"error": f"{case.name}: {type(error).__name__}: {error}",
                              "case_s": 0.0}
                on_done(case, result)
        finally:
            client.cancel(list(futures))


def main(argv: list[str] | None = None) -> int:
    """``python -m puma_tools.evaluation.engine CASE RESULT``: run the pickled case in this
    process's main thread (a DDS domain of its own), its result to RESULT as JSON."""
    given, taken = argv if argv is not None else sys.argv[1:]
    case = pickle.loads(Path(given).read_bytes())  # written by this module's own worker
    worker_init()
    Path(taken).write_text(json.dumps(run_case(case)), "utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["CONNECT_TIMEOUT_S", "GRAPH_CASE_TIMEOUT_S", "Engine", "EngineError", "check_scheduler",
           "main", "run_checked"]
