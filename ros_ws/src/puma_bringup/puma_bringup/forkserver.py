"""Start the graph's node processes from one pre-imported interpreter (a fork server).

Each node process of ``puma run`` and ``puma bringup`` runs its console script's ``main()``
with the script's own arguments, as if started from its shell command, but forked from a
server process that imported every node's modules once. Started one interpreter each, six
node processes spend most of their start-up importing the same modules (numpy, rclpy, the
project's packages: ≈ 0.4 s of CPU each, contending for the host's cores); forked, they share
that work and each only builds its node.

The server (``python -m puma_bringup.forkserver EXECUTABLE…``) imports each executable's
console-script entry point at once, so that it does while its launcher prepares the run; then
it reads one JSON request on stdin, a list of ``{"name", "executable", "argv", "log"}``, forks
one child per entry and reports on stdout ``started NAME PID`` for each, then
``exited NAME CODE`` as each ends (the code as :attr:`subprocess.Popen.returncode` gives it:
negative for a signal), and exits when the last one has. A child takes its log as stdout and
stderr, its node's name as its process name (``ps -e``, ``top``, ``pgrep -x dsp2``), and dies
with the server
(``PR_SET_PDEATHSIG``), as the server dies with its launcher. Ctrl-C in the terminal reaches
every child, which stops cleanly; the server ignores it and reports their exits.

No rclpy context exists in the server: importing rclpy starts no thread, so forking is safe.
:class:`ForkedProcess` is the launcher's handle of one child, with the part of
:class:`subprocess.Popen`'s interface the launcher uses.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib.metadata
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import traceback
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import IO, Any

_PR_SET_PDEATHSIG = 1
_PR_SET_NAME = 15
_START_TIMEOUT_S = 60.0


@dataclass(frozen=True, slots=True)
class ForkRequest:
    """One node process: ``name`` (its node), ``executable`` (its console script),
    ``argv`` (the script's arguments, ``--ros-args …``), ``log`` (its stdout and stderr)."""

    name: str
    executable: str
    argv: list[str]
    log: str


class ForkServerError(RuntimeError):
    """The fork server could not start the node processes (the sentence says why)."""


def _prctl(option: int, value: Any) -> None:
    ctypes.CDLL(None, use_errno=True).prctl(option, value, 0, 0, 0)


def die_with_parent() -> None:
    """This process receives SIGTERM when its parent dies (``PR_SET_PDEATHSIG``)."""
    _prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def _entry_point(executable: str) -> Callable[[], Any]:
    """The ``main()`` of console script ``executable`` (its module imported)."""
    found = importlib.metadata.entry_points(group="console_scripts", name=executable)
    if not found:
        raise ForkServerError(f"no console script named {executable!r} is installed")
    main: Callable[[], Any] = next(iter(found)).load()
    return main


def _exit_code(value: object) -> int:
    """A ``SystemExit`` value as the process's exit code (``sys.exit``'s rules)."""
    if value is None:
        return 0
    if isinstance(value, int):
        return value
    print(value, file=sys.stderr)
    return 1


def _run_child(request: ForkRequest, main: Callable[[], Any], server: int) -> None:
    """In the forked child: become the node process of ``request`` and never return."""
    code = 1
    try:
        die_with_parent()
        if os.getppid() != server:  # the server died before the line above
            os._exit(1)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        log = os.open(request.log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(log, 1)
        os.dup2(log, 2)
        os.close(log)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.close(null)
        _prctl(_PR_SET_NAME, request.name.encode()[:15])
        sys.argv = [request.executable, *request.argv]
        try:
            code = _exit_code(main())
        except SystemExit as stop:
            code = _exit_code(stop.code)
    except BaseException:  # a child reports its crash in its log, as a script would
        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def serve(requests: Sequence[ForkRequest], events: IO[str]) -> int:
    """Fork one child per request and report ``started``/``exited`` lines on ``events``
    until every child has ended; the server's exit code (0, or 2 for a request it refused)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the children's to act on
    try:
        mains = {name: _entry_point(name) for name in {r.executable for r in requests}}
    except ForkServerError as error:
        print(f"refused {error}", file=events, flush=True)
        return 2
    names: dict[int, str] = {}
    server = os.getpid()
    for request in requests:
        events.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:
            _run_child(request, mains[request.executable], server)
        names[pid] = request.name
        print(f"started {request.name} {pid}", file=events, flush=True)
    while names:
        try:
            pid, status = os.waitpid(-1, 0)
        except ChildProcessError:
            break
        name = names.pop(pid, None)
        if name is not None:
            print(f"exited {name} {os.waitstatus_to_exitcode(status)}", file=events, flush=True)
    return 0


class ForkedProcess:
    """The launcher's handle of one node process forked by the server: ``pid``, ``poll()``,
    ``wait(timeout)``, ``send_signal()`` and ``returncode``, as :class:`subprocess.Popen`'s."""

    def __init__(self, name: str, pid: int) -> None:
        self.name = name
        self.pid = pid
        self.returncode: int | None = None
        self._ended = threading.Event()

    def _exited(self, code: int) -> None:
        self.returncode = code
        self._ended.set()

    def poll(self) -> int | None:
        """The exit code, or None while the process runs."""
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        """Wait for the exit code; ``subprocess.TimeoutExpired`` after ``timeout`` s."""
        if not self._ended.wait(timeout):
            raise subprocess.TimeoutExpired(self.name, timeout or 0.0)
        assert self.returncode is not None
        return self.returncode

    def send_signal(self, signum: int) -> None:
        """Send ``signum`` unless the process has ended (its pid may be another's by now)."""
        if self.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self.pid, signum)


NODE_EXECUTABLES = ("puma_plant", "puma_board", "puma_dsp", "puma_upper", "puma_recorder")
"""The console scripts of the graph's nodes: what a server imports before it is asked."""


class ForkServer:
    """A fork server, started at construction: it imports the modules of ``executables``
    while its caller prepares the run, and forks the node processes when :meth:`fork` sends
    their requests. ``env``: the server's environment, which the nodes inherit (default: this
    process's now). Closing a server never asked to fork (a run refused) ends it."""

    def __init__(self, executables: Sequence[str] = NODE_EXECUTABLES,
                 env: dict[str, str] | None = None) -> None:
        # the server's own stderr, read on a failure; closed by close()
        self._errors = tempfile.TemporaryFile()  # noqa: SIM115
        self._server = subprocess.Popen(
            [sys.executable, "-m", "puma_bringup.forkserver", *executables],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._errors,
            env=os.environ.copy() if env is None else env, text=True,
            preexec_fn=die_with_parent,  # noqa: PLW1509 - the server starts no thread first
        )
        self._asked = False

    def fork(self, requests: Sequence[ForkRequest]) -> dict[str, ForkedProcess]:
        """One process per request; their handles by name once every one has started.

        :class:`ForkServerError` if the server refuses the request (an executable that is
        not installed) or ends before all have started, or after 60 s."""
        server = self._server
        assert server.stdin is not None and server.stdout is not None and not self._asked
        self._asked = True
        server.stdin.write(json.dumps([asdict(r) for r in requests]) + "\n")
        server.stdin.close()
        handles: dict[str, ForkedProcess] = {}
        started = threading.Event()
        refusal: list[str] = []

        def read(lines: IO[str]) -> None:
            for line in lines:
                kind, _, rest = line.strip().partition(" ")
                if kind == "refused":
                    refusal.append(rest)
                    break
                name, _, value = rest.rpartition(" ")
                if kind == "started":
                    handles[name] = ForkedProcess(name, int(value))
                    if len(handles) == len(requests):
                        started.set()
                elif kind == "exited" and name in handles:
                    handles[name]._exited(int(value))
            started.set()  # the server ended: every child has, too
            server.wait()

        threading.Thread(target=read, args=(server.stdout,), name="forkserver",
                         daemon=True).start()
        if not started.wait(_START_TIMEOUT_S) or len(handles) < len(requests):
            server.kill()
            server.wait()
            reason = refusal[0] if refusal else self._failure(len(handles), len(requests))
            raise ForkServerError(f"the node processes did not start: {reason}")
        return handles

    def _failure(self, started: int, asked: int) -> str:
        self._errors.seek(0)
        lines = self._errors.read().decode(errors="replace").strip().splitlines()
        return (f"the fork server ended after starting {started} of {asked}"
                + (f": {lines[-1]}" if lines else ""))

    def close(self) -> None:
        """End a server that was never asked to fork (it has no child yet: killed at once);
        one that was ends with its nodes."""
        if not self._asked:
            self._asked = True
            self._server.kill()
            self._server.wait()
            assert self._server.stdin is not None and self._server.stdout is not None
            self._server.stdin.close()
            self._server.stdout.close()
        self._errors.close()

    def __enter__(self) -> ForkServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def main(executables: Sequence[str]) -> int:
    """The server: imports the modules of ``executables``, then forks for the JSON list of
    requests on stdin (none, at end of file: it exits), reporting on stdout."""
    try:
        for name in executables:
            _entry_point(name)
    except ForkServerError as error:
        print(f"refused {error}", file=sys.stdout, flush=True)
        return 2
    line = sys.stdin.readline()
    if not line:
        return 0
    return serve([ForkRequest(**r) for r in json.loads(line)], sys.stdout)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))


__all__ = ["NODE_EXECUTABLES", "ForkRequest", "ForkServer", "ForkServerError", "ForkedProcess",
           "die_with_parent", "serve"]
