"""``puma run --inject``: the faults a run injects, parsed from their one-word specs.

======================  =====================================================================
spec                    effect
======================  =====================================================================
``kill:NODE@T``         SIGKILL node process NODE at T s of the run's clock (processes only)
``stall:NODE@T+D``      SIGSTOP NODE at T s, SIGCONT D wall s later (processes only)
``drop:dacJ=P``         each of DSP J's replies is lost on the way to the DAC with probability P
``drop:encoderJ=P``     each of joint J's samples is lost on the way to DSP J with probability P
``delay:encoderJ=Xms``  joint J's samples reach DSP J X ms late (the graph only)
``noise:adc=Nlsb``      the pot words get a uniform error of ±N LSB
``nan:lawJ@T``          DSP J's law gives NaN from T s on
======================  =====================================================================

T is seconds on the run's clock from its first step; J is a joint 1-3; NODE a node of the
graph (plant, board, dsp1-3, upper, recorder). A bad spec raises :class:`InjectionError`
naming it and the valid forms.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from puma_sim.board import LinkFaults

NODES = ("plant", "board", "dsp1", "dsp2", "dsp3", "upper", "recorder")
FORMS = (
    "kill:NODE@T", "stall:NODE@T+D", "drop:dacJ=P", "drop:encoderJ=P", "delay:encoderJ=Xms",
    "noise:adc=Nlsb", "nan:lawJ@T",
)


class InjectionError(ValueError):
    """A ``--inject`` spec that cannot be read; the message names it and the valid forms."""


@dataclass(frozen=True, slots=True)
class ProcessFault:
    """``kill`` or ``stall`` a node process at ``at_s`` (run clock); a stall lasts ``for_s``."""

    action: str
    node: str
    at_s: float
    for_s: float = 0.0


@dataclass(frozen=True, slots=True)
class Injections:
    """Every fault of a run, grouped by where it acts."""

    processes: tuple[ProcessFault, ...] = ()
    link: LinkFaults = field(default_factory=LinkFaults)
    encoder_delay_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    nan_at_s: tuple[float | None, float | None, float | None] = (None, None, None)

    @property
    def any(self) -> bool:
        """True if the run injects anything."""
        return bool(
            self.processes or self.link.active or any(self.encoder_delay_s)
            or any(t is not None for t in self.nan_at_s)
        )


_NUMBER = r"(\d+(?:\.\d*)?|\.\d+)"
_PATTERNS = {
    "kill": re.compile(rf"^kill:(\w+)@{_NUMBER}$"),
    "stall": re.compile(rf"^stall:(\w+)@{_NUMBER}\+{_NUMBER}$"),
    "drop": re.compile(rf"^drop:(dac|encoder)([123])={_NUMBER}$"),
    "delay": re.compile(rf"^delay:encoder([123])={_NUMBER}ms$"),
    "noise": re.compile(r"^noise:adc=(\d+)lsb$"),
    "nan": re.compile(rf"^nan:law([123])@{_NUMBER}$"),
}


def _refuse(spec: str, why: str) -> InjectionError:
    return InjectionError(f"--inject {spec!r}: {why}; the forms are {', '.join(FORMS)}")


def _seconds(spec: str, text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise _refuse(spec, f"{text} is not a finite time")
    return value


def parse_injections(specs: Iterable[str], seed: int = 0) -> Injections:
    """Read ``specs`` (each one ``--inject`` value) into :class:`Injections`."""
    processes: list[ProcessFault] = []
    drop = {"dac": [0.0, 0.0, 0.0], "encoder": [0.0, 0.0, 0.0]}
    delay = [0.0, 0.0, 0.0]
    nan: list[float | None] = [None, None, None]
    noise = 0
    given: dict[tuple[str, ...], str] = {}  # what a link fault sets -> the spec that set it
    for spec in specs:
        kind = spec.split(":", 1)[0]
        match = _PATTERNS[kind].match(spec) if kind in _PATTERNS else None
        if match is None:
            raise _refuse(spec, "not a fault this run can inject")
        groups = match.groups()
        if kind not in ("kill", "stall"):  # one value per link: a second would silently win
            target = (kind, *groups[:{"drop": 2, "noise": 0}.get(kind, 1)])
            if target in given:
                raise _refuse(spec, f"{given[target]!r} sets the same fault; give one")
            given[target] = spec
        if kind in ("kill", "stall"):
            node = groups[0]
            if node not in NODES:
                raise _refuse(spec, f"no node {node!r} (nodes: {', '.join(NODES)})")
            duration = _seconds(spec, groups[2]) if kind == "stall" else 0.0
            processes.append(ProcessFault(kind, node, _seconds(spec, groups[1]), duration))
        elif kind == "drop":
            p = float(groups[2])
            if p > 1.0:
                raise _refuse(spec, f"probability {p!r} is above 1")
            drop[groups[0]][int(groups[1]) - 1] = p
        elif kind == "delay":
            delay[int(groups[0]) - 1] = float(groups[1]) / 1000.0
        elif kind == "noise":
            noise = int(groups[0])
        else:
            nan[int(groups[0]) - 1] = _seconds(spec, groups[1])
    link = LinkFaults(_triple(drop["encoder"]), _triple(drop["dac"]), noise, seed)
    return Injections(tuple(processes), link, _triple(delay), (nan[0], nan[1], nan[2]))


def _triple(values: Sequence[float]) -> tuple[float, float, float]:
    return float(values[0]), float(values[1]), float(values[2])


__all__ = ["FORMS", "NODES", "InjectionError", "Injections", "ProcessFault", "parse_injections"]
