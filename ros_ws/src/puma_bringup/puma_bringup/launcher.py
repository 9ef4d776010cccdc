"""Start the graph of a run, wait for it to finish, stop it cleanly (``puma run``); or keep
it up until Ctrl-C (``puma bringup``, :func:`bring_up`).

Two ways, from the same :func:`~puma_bringup.graph.describe_graph` list: **processes**
(default), one per node running its console script's ``main()`` with a ROS params file, forked
from one pre-imported interpreter (:mod:`puma_bringup.forkserver`), each dying with the
launcher (``PR_SET_PDEATHSIG``) and stopped on Ctrl-C, an early exit or the timeout (SIGINT,
then SIGTERM, then SIGKILL), the shared-memory segments of killed ones removed afterwards
and those of any earlier run that was killed before it (:mod:`puma_runtime.shm`); or
**composed**, every node in this process on one executor.

Nodes gate their own start on matched endpoints (no fixed sleeps). The launcher waits, with a
deadline, for the plant's ``finished`` status, then for the DSPs' last loop figures, stops the
nodes, and lets the recorder drain and close its file last.
"""

from __future__ import annotations

import contextlib
import enum
import signal
import subprocess
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
import yaml
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import try_shutdown

from puma_bringup.forkserver import ForkedProcess, ForkRequest, ForkServer
from puma_bringup.graph import NodeSpec, params_document
from puma_bringup.inject import ProcessFault
from puma_bringup.monitor import RunMonitor
from puma_bringup.nodes.recorder import RecorderNode, drain
from puma_msgs_py.codecs.diagnostics import process_id
from puma_msgs_py.faults import Fault, FaultKind
from puma_runtime.node import StopRequest, make_executor, spin_for
from puma_runtime.shm import remove_zombie_segments

_STOP_GRACE_S = 5.0
_FINAL_REPORTS_S = 3.0
_FAULT_GRACE_S = 3.0
"""Wall s the graph runs on after its latest serious fault, so that the safety chain's
reaction (a watchdog trip after a kill: 3 missed periods of 0.5 s each in lockstep) is
recorded and reported before the run ends; the rest is margin for a trip that comes in late
on a loaded host."""


class Outcome(enum.IntEnum):
    """How a graph run ended; the value is ``puma run``'s exit code."""

    OK = 0
    NODE_ERROR = 1  #: a node reported an ERROR status (a stall, a refused input)
    FAULT = 5  #: a fault event at ERROR level (tolerance, watchdog, sensor timeout, law …)
    NODE_EXITED = 3  #: a node process ended before the run finished
    TIMEOUT = 4  #: the run did not finish within the deadline
    CROSS_TALK = 6  #: a node of another graph is heard under one of this run's names
    INTERRUPTED = 130  #: Ctrl-C / SIGTERM


@dataclass
class GraphResult:
    """What the launcher saw: outcome, one-sentence reason, loop figures, node errors."""

    outcome: Outcome
    reason: str
    loop: dict[str, Any] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)
    faults: list[Fault] = field(default_factory=list)  #: every fault event, in order
    peak_rss_mb: dict[str, float] = field(default_factory=dict)  #: per node process (and children)
    #: ns on the run's clock at which the first move started (None: none was downloaded)
    move_start_ns: int | None = None


class _NoAliasDumper(yaml.SafeDumper):
    """rcl's params-file parser refuses YAML aliases: write every value out in full."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def _overrides(parameters: dict[str, Any]) -> list[Parameter]:
    return [Parameter(name, value=value) for name, value in parameters.items()]


def _with_likely_cause(
    outcome: Outcome, reason: str, monitor: RunMonitor, names: Sequence[str]
) -> str:
    """``reason``, for a run that did not finish completed by the likely cause if the domain
    has two nodes of one of ``names``: another graph on the same domain
    (:meth:`RunMonitor.twins`; not a reason to stop by itself: a node that ended moments ago
    can still be listed)."""
    if outcome in (Outcome.OK, Outcome.INTERRUPTED, Outcome.CROSS_TALK):  # or said already
        return reason
    twins = monitor.twins(names)
    return f"{reason}; {twins}" if twins else reason


def _wait_finished(
    executor: Any,
    monitor: RunMonitor,
    names: Sequence[str],
    deadline: float,
    interrupt: StopRequest,
    exited: Callable[[], str],
    tick: Callable[[], bool] = lambda: False,
) -> tuple[Outcome, str]:
    """Spin until the plant finished; the outcome and reason otherwise.

    After a serious fault the graph runs on until ``_FAULT_GRACE_S`` after the latest one (or to
    the finish) so the recording shows what the safety chain did (the hold, the brakes, the
    watchdog), then the run ends. A run that times out names the nodes of ``names`` still
    waiting to start, and why (:meth:`RunMonitor.waiting`).
    """
    fault_deadline: float | None = None
    seen = 0
    while not monitor.finished:
        pending = tick()  # injected faults still to come: look again after every callback
        if interrupt.requested:
            return Outcome.INTERRUPTED, "interrupted"
        if monitor.foreign:
            return Outcome.CROSS_TALK, monitor.cross_talk()
        serious = len(monitor.serious_faults())
        if serious > seen:
            seen = serious
            fault_deadline = time.monotonic() + _FAULT_GRACE_S
        if fault_deadline is not None and time.monotonic() > fault_deadline:
            return _fault_outcome(monitor)
        if fault_deadline is None and monitor.errors:  # a stall or a refused input: spoilt
            name, message = next(iter(monitor.errors.items()))
            return Outcome.NODE_ERROR, f"{name}: {message}"
        if time.monotonic() > deadline:
            waiting = monitor.waiting(names)
            return Outcome.TIMEOUT, "the run did not finish before the deadline" + (
                f"; {waiting}" if waiting else ""
            )
        gone = exited()
        if gone:
            return Outcome.NODE_EXITED, gone
        if fault_deadline is None and not pending:
            # Runs the callbacks in C++ until settled, back every 0.1 s.
            executor.spin_until_future_complete(monitor.settled, timeout_sec=0.1)
        else:  # settled already (spin_until_future_complete would return at once), or an
            executor.spin_once(timeout_sec=0.01)  # injected fault due at the next step
    wait_until = time.monotonic() + _FINAL_REPORTS_S
    while not monitor.dsp_reports_in() and time.monotonic() < wait_until:
        executor.spin_once(timeout_sec=0.05)
    if monitor.serious_faults():
        return _fault_outcome(monitor)
    if monitor.errors:
        name, message = next(iter(monitor.errors.items()))
        return Outcome.NODE_ERROR, f"{name}: {message}"
    return Outcome.OK, "finished"


def _fault_outcome(monitor: RunMonitor) -> tuple[Outcome, str]:
    first = monitor.serious_faults()[0]
    return Outcome.FAULT, first.summary


def compose(specs: Sequence[NodeSpec], context: Context, executor: Any) -> list[Any]:
    """Build every node of ``specs`` in ``context`` and add it to ``executor``.

    A ``lockstep_priority`` is refused (``ValueError``): it would put this whole process,
    whatever else it runs, under SCHED_FIFO; for the same reason the wall-time
    ``thread_priority`` of every node is 0 (composed nodes run unprioritised)."""
    for spec in specs:
        if spec.parameters.get("lockstep_priority"):
            raise ValueError(f"node {spec.name}: lockstep_priority is a node process's; "
                             "composed nodes share this one (give 0)")
    nodes = []
    for spec in specs:
        node = spec.node_class()(
            context=context,
            parameter_overrides=_overrides({**spec.parameters, "thread_priority": 0}),
            cli_args=["--ros-args", *spec.remaps()],
        )
        nodes.append(node)
        executor.add_node(node)
    return nodes


def run_composed(
    specs: Sequence[NodeSpec], timeout_s: float, sim: bool, view_port: int | None = None
) -> GraphResult:
    """Every node of ``specs`` in this process on one executor (``sim``: lockstep clock);
    ``view_port``: serve the live view there while the run goes on (:func:`_live_view`)."""
    remove_zombie_segments()  # of earlier runs that were killed
    names = [spec.name for spec in specs]
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    nodes: list[Any] = []
    try:
        nodes.extend(compose(specs, context, executor))
        monitor = RunMonitor(context=context)
        _expect(monitor, dict.fromkeys(names))
        nodes.append(monitor)
        executor.add_node(monitor)
        with StopRequest() as interrupt, _live_view(context, executor, view_port):
            outcome, reason = _wait_finished(
                executor, monitor, names, time.monotonic() + timeout_s, interrupt, lambda: "",
            )
        reason = _with_likely_cause(outcome, reason, monitor, names)
        result = GraphResult(
            outcome, reason, monitor.loop_figures(sim), dict(monitor.errors), list(monitor.faults),
            move_start_ns=monitor.move_start_ns,
        )
        _stop_composed(executor, nodes)
        return result
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        try_shutdown(context=context)


_COMPOSED_QUIET_S = 0.05
"""Wall s without a message after which a composed recorder has everything: its publishers
are gone, and they were in this process, whose messages it takes in the same spin."""


def _stop_composed(executor: Any, nodes: list[Any]) -> None:
    """Stop the composed ``nodes`` (emptying the list): take every one but the recorder off
    the executor, let the recorder take their last messages, then destroy them all.

    The nodes are destroyed only after the drain: the EventsExecutor may still hold an event
    of a node it no longer runs (a timer's expiry), which the drain's spin then runs; on a
    destroyed node it would publish through a dead handle."""
    recorders = [node for node in nodes if isinstance(node, RecorderNode)]
    for node in nodes:
        if node not in recorders:
            executor.remove_node(node)
    for recorder in recorders:
        drain(executor, recorder, quiet_s=_COMPOSED_QUIET_S, max_s=5.0)
        executor.remove_node(recorder)
    for node in [n for n in nodes if n not in recorders] + recorders:
        node.destroy_node()
    nodes.clear()


def _peak_rss_mb(pid: int) -> float | None:
    """A live process's peak resident set (VmHWM, MB), or None if it is gone."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return None
    for line in status.splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024.0
    return None


def _child_pids(pid: int) -> list[int]:
    """The live children of process ``pid`` (Linux ``/proc/PID/task/*/children``)."""
    children: list[int] = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        with contextlib.suppress(OSError):
            children += [int(c) for c in (task / "children").read_text().split()]
    return children


def _peak_rss_by_process(processes: Mapping[str, ForkedProcess]) -> dict[str, float | None]:
    """Each node process's peak RSS (MB), and as ``"NAME:children"`` the sum of its children's
    (the recorder's writer process), where it has any."""
    rss: dict[str, float | None] = {}
    for name, process in processes.items():
        rss[name] = _peak_rss_mb(process.pid)
        children = [_peak_rss_mb(child) for child in _child_pids(process.pid)]
        if any(c is not None for c in children):
            rss[f"{name}:children"] = sum(c for c in children if c is not None)
    return rss


def _start_processes(
    specs: Sequence[NodeSpec], workdir: Path, server: ForkServer
) -> dict[str, ForkedProcess]:
    """One process per node of ``specs`` running its console script, forked by ``server``,
    parameters from one params file in ``workdir``, output to ``workdir/<name>.log``; each
    dies with this process."""
    workdir.mkdir(parents=True, exist_ok=True)
    params_file = workdir / "params.yaml"
    params_file.write_text(
        yaml.dump(params_document(list(specs)), Dumper=_NoAliasDumper, sort_keys=False)
    )
    requests = [
        ForkRequest(spec.name, spec.executable, spec.arguments(params_file),
                    str(workdir / f"{spec.name}.log"))
        for spec in specs
    ]
    return server.fork(requests)


@contextlib.contextmanager
def _live_view(context: Context, executor: Any, port: int | None) -> Iterator[None]:
    """The live view (:class:`~puma_bringup.nodes.view.ViewNode`) on ``port`` in this process
    for the block's time (None: none); its server stops when the block ends."""
    if port is None:
        yield
        return
    from puma_bringup.nodes.view import ViewNode  # noqa: PLC0415 - foxglove only for a view

    view = ViewNode(port=port, context=context)
    executor.add_node(view)
    try:
        yield
    finally:
        executor.remove_node(view)
        view.destroy_node()


def _exit_reason(name: str, code: int, log: Path) -> str:
    """Why node ``name`` ended by itself: its code, the last line it wrote (a node that refuses
    its parameters says why in one line, ``error: parameter h: …``) and where its log is."""
    try:
        with log.open("rb") as file:
            file.seek(max(0, file.seek(0, 2) - 4096))
            lines = file.read().decode(errors="replace").splitlines()
    except OSError:
        lines = []
    last = next((line.strip() for line in reversed(lines) if line.strip()), "")
    said = f": {last}" if last and code > 0 else ""  # killed by a signal: it said nothing
    return f"node {name} exited with code {code}{said} (log: {log})"


def _expect(monitor: RunMonitor, pids: dict[str, int | None]) -> None:
    """Tell ``monitor`` the process of each node (by name) this run started (None: this one)."""
    for name, pid in pids.items():
        monitor.expect(name, process_id(pid))


def _stop_recorder_last(processes: dict[str, ForkedProcess]) -> None:
    """Stop every node, the recorder last (so that it records the others' last words and
    closes its file)."""
    _stop(processes, [name for name in processes if name != "recorder"])
    _stop(processes, [name for name in processes if name == "recorder"])


def _stop(processes: dict[str, ForkedProcess], names: Sequence[str]) -> None:
    """SIGINT, then SIGTERM, then SIGKILL, each after a grace period."""
    for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        alive = [n for n in names if processes[n].poll() is None]
        if not alive:
            return
        for name in alive:
            processes[name].send_signal(signum)
        deadline = time.monotonic() + _STOP_GRACE_S
        for name in alive:
            with contextlib.suppress(subprocess.TimeoutExpired):
                processes[name].wait(timeout=max(0.0, deadline - time.monotonic()))


class _ProcessFaults:
    """Injected process faults (``kill``, ``stall``), applied when the run's clock reaches their
    time after the first move's start (none before the move is downloaded).

    Each is one fault event, recorded under the node name ``launcher`` (the process that acts).
    A killed or stalled process is expected to stop answering: it does not end the run as a
    crash would; the graph's own safety chain (watchdogs, the upper level) reacts to it.
    """

    def __init__(
        self, faults: Sequence[ProcessFault], processes: dict[str, ForkedProcess],
        monitor: RunMonitor,
    ) -> None:
        self._pending = sorted(faults, key=lambda f: f.at_s)
        self._processes = processes
        self._monitor = monitor
        self._resume: list[tuple[float, str]] = []  # (monotonic time, node) to SIGCONT
        self.targets: set[str] = set()  #: nodes killed or stopped on purpose

    def __call__(self) -> bool:
        """Apply the faults that are due; True while some are still to come."""
        now = time.monotonic()
        for when, name in [r for r in self._resume if r[0] <= now]:
            self._resume.remove((when, name))
            self._signal(name, signal.SIGCONT)
        t = self._monitor.move_time_s  # None before the move is downloaded
        clock_ns = self._monitor.clock_ns
        while t is not None and clock_ns is not None and self._pending \
                and self._pending[0].at_s <= t:
            fault = self._pending.pop(0)
            if fault.node not in self._processes:
                continue
            self.targets.add(fault.node)
            after = f"{t:.3f} s after the move's start"
            if fault.action == "kill":
                self._signal(fault.node, signal.SIGKILL)
                detail = f"{fault.node} killed (SIGKILL) by --inject {after}"
                kind = FaultKind.KILLED
            else:
                self._signal(fault.node, signal.SIGSTOP)
                self._resume.append((now + fault.for_s, fault.node))
                detail = (f"{fault.node} stopped (SIGSTOP) for {fault.for_s:g} s by --inject "
                          f"{after}")
                kind = FaultKind.STALLED
            self._monitor.faults.append(Fault(clock_ns, kind, detail, "launcher"))
        return bool(self._pending)

    def _signal(self, name: str, signum: int) -> None:
        process = self._processes[name]
        if process.poll() is None:
            process.send_signal(signum)

    def release(self) -> None:
        """SIGCONT every node still stopped (so that it can be stopped cleanly)."""
        for _, name in self._resume:
            self._signal(name, signal.SIGCONT)
        self._resume.clear()


def run_processes(
    specs: Sequence[NodeSpec], timeout_s: float, sim: bool, workdir: Path,
    process_faults: Sequence[ProcessFault] = (), server: ForkServer | None = None,
    view_port: int | None = None,
) -> GraphResult:
    """One process per node of ``specs`` (``sim``: lockstep); logs and params in ``workdir``.

    ``process_faults``: injected kills and stalls (:class:`~puma_bringup.inject.ProcessFault`);
    ``server``: the fork server of the nodes, if the caller started one early (else one is
    started here); it is closed at the end.
    """
    server = server or ForkServer()
    remove_zombie_segments()  # of earlier runs that were killed
    names = [spec.name for spec in specs]
    processes: dict[str, ForkedProcess] = {}
    started_s = time.time()  # the shared-memory segments created since are the run's
    rss: dict[str, float | None] = {}
    faults: list[Fault] = []
    move_start_ns: int | None = None
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    monitor = RunMonitor(context=context, follow_clock=bool(process_faults))
    executor.add_node(monitor)
    injected = _ProcessFaults(process_faults, processes, monitor)

    def exited() -> str:
        for name, process in processes.items():
            if name in injected.targets:
                continue  # killed on purpose: the safety chain's to handle, not a crash
            code = process.poll()
            if code is not None:
                return _exit_reason(name, code, workdir / f"{name}.log")
        return ""

    try:
        with StopRequest() as interrupt, _live_view(context, executor, view_port):
            processes.update(_start_processes(specs, workdir, server))
            _expect(monitor, {name: p.pid for name, p in processes.items()})
            outcome, reason = _wait_finished(
                executor, monitor, names, time.monotonic() + timeout_s, interrupt, exited, injected,
            )
            reason = _with_likely_cause(outcome, reason, monitor, names)
            injected.release()
            loop, errors = monitor.loop_figures(sim), dict(monitor.errors)
            faults, move_start_ns = list(monitor.faults), monitor.move_start_ns
            rss = _peak_rss_by_process(processes)
            _stop_recorder_last(processes)
    finally:
        _stop(processes, list(processes))
        server.close()
        executor.remove_node(monitor)
        monitor.destroy_node()
        executor.shutdown()
        try_shutdown(context=context)
        remove_zombie_segments(since_s=started_s)  # of the processes killed (SIGKILL)
    peaks = {name: mb for name, mb in rss.items() if mb is not None}
    return GraphResult(outcome, reason, loop, errors, faults, peaks, move_start_ns)


def bring_up(
    specs: Sequence[NodeSpec], *, composed: bool, workdir: Path,
    announce: Callable[[str], None], server: ForkServer | None = None,
    view_port: int | None = None,
) -> GraphResult:
    """Start the graph of ``specs`` and keep it up until Ctrl-C or SIGTERM (``puma bringup``).

    ``announce`` gets one sentence when the arm is ready (its ``ready`` status after the
    brakes' release) and one for each ERROR a node reports. The run ends ``INTERRUPTED`` on a
    signal (its normal end: every node is stopped cleanly, the recorder last, which finishes
    its file), ``NODE_EXITED`` when a node process ends by itself, or ``CROSS_TALK`` when a
    node of another graph is heard under one of its names. ``server``: as
    :func:`run_processes`'s (not composed).
    """
    if not composed:
        server = server or ForkServer()
    remove_zombie_segments()  # of earlier runs that were killed
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = make_executor(context)
    monitor = RunMonitor(context=context)
    executor.add_node(monitor)
    processes: dict[str, ForkedProcess] = {}
    nodes: list[Any] = []
    started_s = time.time()
    started = time.monotonic()
    outcome, reason = Outcome.INTERRUPTED, "interrupted"
    try:
        with StopRequest() as interrupt, _live_view(context, executor, view_port):
            if composed:
                nodes = compose(specs, context, executor)
                _expect(monitor, {spec.name: None for spec in specs})
            else:
                assert server is not None
                processes.update(_start_processes(specs, workdir, server))
                _expect(monitor, {name: p.pid for name, p in processes.items()})
            ready = False
            told: set[str] = set()
            while not interrupt.requested:
                spin_for(executor, 0.05)
                if not ready and monitor.upper_state in ("ready", "holding"):
                    ready = True
                    announce(f"the arm is ready after {time.monotonic() - started:.1f} s")
                for name, message in monitor.errors.items():
                    if name not in told:
                        told.add(name)
                        announce(f"{name} reports an error: {message}")
                if monitor.foreign:
                    outcome, reason = Outcome.CROSS_TALK, monitor.cross_talk()
                    break
                gone = [(n, code) for n, p in processes.items() if (code := p.poll()) is not None]
                if gone:
                    name, code = gone[0]
                    outcome = Outcome.NODE_EXITED
                    reason = _exit_reason(name, code, workdir / f"{name}.log")
                    break
        _stop_composed(executor, nodes)
        _stop_recorder_last(processes)
    finally:
        _stop(processes, list(processes))
        if server is not None:
            server.close()
        for node in [*nodes, monitor]:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        try_shutdown(context=context)
        remove_zombie_segments(since_s=started_s)
    return GraphResult(outcome, reason, {}, dict(monitor.errors), list(monitor.faults))


__all__ = ["GraphResult", "Outcome", "bring_up", "compose", "run_composed", "run_processes"]
