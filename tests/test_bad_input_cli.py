"""Every ``puma`` subcommand refuses bad input with exit code 2 and one line naming the value.

docs/safety-and-faults.md ("Bad input") lists these; each row here is one of its CLI entries, run
in-process through ``puma_tools.cli.main``. Nothing runs: every refusal comes before a node
starts or a file is written.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from puma_tools.cli import main
from puma_upper.trajectory import builtin_scenario_text

#: every refusal well within 10 s (a hang or a long computation before it fails the row)
pytestmark = pytest.mark.timeout(10)

GARBAGE = b"not an mcap file at all"


@pytest.fixture
def files(tmp_path: Path) -> Path:
    (tmp_path / "garbage.mcap").write_bytes(GARBAGE)
    (tmp_path / "empty.mcap").write_bytes(b"")
    (tmp_path / "bad.yaml").write_text(
        builtin_scenario_text("standard").replace("duration: 4.0", "duration: -4.0"))
    return tmp_path


CASES = [
    # puma bringup
    ("bringup --clock moon", "argument --clock: invalid choice: 'moon'"),
    ("bringup --rate -1", "argument --rate: must be >= 0, got '-1'"),
    ("bringup --start-q 0 1 0", "start position of joint 2 is 1.0 rad, outside its range"),
    ("bringup --start-tolerance nan", "argument --start-tolerance: not a finite number: 'nan'"),
    ("bringup --record {d}/garbage.mcap", "--record {d}/garbage.mcap exists already, not"),
    ("bringup --record /proc/puma/arm.mcap", "--record /proc/puma/arm.mcap: cannot write in "
                                             "/proc/puma (No such file or directory)"),
    ("bringup --namespace 9arm", "namespace '9arm' is not a ROS namespace"),
    # puma run
    ("run --law nope", "invalid choice: 'nope'"),
    ("run --scenario moon", "--scenario 'moon' is neither a built-in scenario (standard, "),
    ("run --scenario {d}/missing.yaml", "missing.yaml cannot be read: No such file or directory"),
    ("run --scenario {d}/bad.yaml", "duration in {d}/bad.yaml is -4.0; it must be > 0 s"),
    # puma run --from/--to: a point-to-point move (joint ranges: thesis Fig. 3.1)
    ("run --from 0 0 0", "a point-to-point move needs --from, --to and --duration; missing: "
                         "--to, --duration"),
    ("run --to 1 -1 1 --duration 4", "missing: --from"),
    ("run --planner 434", "missing: --from, --to, --duration"),
    ("run --scenario standard --from 0 0 0 --to 1 -1 1 --duration 4",
     "--from describes a point-to-point move: give it or --scenario, not both"),
    ("run --scenario payload --duration 4",
     "--duration describes a point-to-point move: give it or --scenario, not both"),
    ("run --from 0 0 0 --to 3 0 0 --duration 4",
     "--to is [3.0, 0.0, 0.0]; it must put joint 1 inside its range -2.7925 … 2.7925 rad"),
    ("run --from 0 -4 0 --to 0 0 0 --duration 4",
     "--from is [0.0, -4.0, 0.0]; it must put joint 2 inside its range -3.9270 … 0.7854 rad"),
    ("run --from 0 0 nan --to 1 -1 1 --duration 4", "argument --from: not a finite number: 'nan'"),
    ("run --from 0 0 --to 1 -1 1 --duration 4", "argument --from: expected 3 arguments"),
    ("run --from 0 0 0 --to 1 -1 1 --duration 0", "argument --duration: must be > 0, got '0'"),
    ("run --from 0 0 0 --to 1 -1 1 --duration inf",
     "argument --duration: not a finite number: 'inf'"),
    ("run --from 0 0 0 --to 1 -1 1 --duration 0.01",
     "--duration is 0.01; it must be at least 10 sampling steps, 0.05 s"),
    ("run --from 0 0 0 --to 1 -1 1 --duration 4 --run-length 3",
     "--run-length is 3.0; it must be at least the duration, 4 s"),
    ("run --from 0 0 0 --to 1 -1 1 --duration 4 --planner quintic",
     "argument --planner: invalid choice: 'quintic'"),
    ("run --run-length nan", "not a finite number: 'nan'"),
    ("run --run-length -1", "must be > 0, got '-1'"),
    ("run --timeout 0", "must be > 0, got '0'"),
    # 1/(30 Hz · 5 ms) = 6.67 steps: /clock would fall off the step grid
    ("run --clock-hz 30", "/clock rate 30.0 Hz is not the step rate 200 Hz divided by a whole"),
    ("run --sensors ideal", "--sensors ideal is the thesis's simulation: offline only"),
    ("run --offline --homing --law computed_torque",
     "computed_torque is feedforward only and cannot follow the homing search"),
    ("run --record {d}/empty.mcap", "empty.mcap exists already, not overwriting"),
    ("run --record {d}/garbage.mcap/run.mcap",
     "cannot write in {d}/garbage.mcap (not a directory)"),
    ("run --inject gremlins", "--inject 'gremlins': not a fault this run can inject"),
    ("run --inject drop:dac2=1.5", "probability 1.5 is above 1"),
    ("run --inject drop:encoder1=0.1 --inject drop:encoder1=0.2",
     "--inject 'drop:encoder1=0.2': 'drop:encoder1=0.1' sets the same fault; give one"),
    ("run --inject noise:adc=2lsb --inject noise:adc=3lsb",
     "--inject 'noise:adc=3lsb': 'noise:adc=2lsb' sets the same fault"),
    ("run --inject nan:law2@1 --inject nan:law2@2", "'nan:law2@1' sets the same fault"),
    ("report {d}/garbage.mcap --plot {d}/bad.yaml", "--plot {d}/bad.yaml is a file; give a dir"),
    ("identify {d}/garbage.mcap --out {d}/bad.yaml", "--out {d}/bad.yaml is a file; give a dir"),
    ("evaluate --out {d}/bad.yaml", "--out {d}/bad.yaml is a file; give a directory"),
    ("run --offline --inject kill:dsp2@1", "--inject kill/stall acts on node processes"),
    ("run --composed --inject stall:board@1+0.1", "--inject kill/stall acts on node processes"),
    ("run --offline --inject delay:encoder1=2ms", "--inject delay acts on the node graph"),
    ("run --path-tolerance -1", "must be >= 0, got '-1'"),
    ("run --abort-action panic", "invalid choice: 'panic'"),
    ("run --nodes plant,arm", "names no node or unknown ones (arm)"),
    ("run --offline --nodes plant", "--nodes starts some node processes here"),
    ("run --discovery internet", "invalid choice: 'internet'"),
    ("run --lockstep-priority 100", "lockstep priority 100 is not a SCHED_FIFO priority 1..99"),
    ("run --clock wall --lockstep-priority 50", "lockstep priority 50 is for lockstep runs"),
    ("run --composed --lockstep-priority 50",
     "--lockstep-priority sets each loop process's scheduling: not with --offline or"),
    # puma replay / report / info
    ("replay {d}/missing.mcap", "missing.mcap does not exist"),
    ("replay {d}/garbage.mcap", "garbage.mcap is not an MCAP file"),
    ("replay {d}/empty.mcap --rate 0", "must be > 0, got '0'"),
    ("replay {d}/empty.mcap --remap nope", "remap 'nope' is not of the form /old:=/new"),
    ("report {d}/missing.mcap", "missing.mcap does not exist"),
    ("report {d}/garbage.mcap", "garbage.mcap is not an MCAP file"),
    ("info {d}/garbage.mcap", "garbage.mcap is not an MCAP file"),
    ("info {d}/empty.mcap", "empty.mcap is cut short before the end of its MCAP header"),
    # puma plan / fk / ik / model
    ("plan --duration -1", "must be > 0, got '-1'"),
    # what the code can honour (puma_msgs_py.limits): refused before any planning or sampling
    ("plan --duration 1e300", "the move's duration is 1e+300 s; it must lie in 0.05 … 3600 s"),
    ("plan --duration 1e6", "the move's duration is 1e+06 s; it must lie in 0.05 … 3600 s"),
    ("plan --duration 1e-9", "the move's duration is 1e-09 s; it must lie in 0.05 … 3600 s"),
    ("plan --v-max 1e-300 1 1 --a-max 1 1 1", "the move's duration is 1.76471e+300 s"),
    ("plan --h 1e-12", "the move's step h is 1e-12 s; it must lie in 0.0001 … 0.1 s"),
    ("plan --h 10", "the move's step h is 10 s; it must lie in 0.0001 … 0.1 s"),
    ("plan --h 0.0001 --duration 3600",
     "the move would take 36000001 samples (3600 s every 0.0001 s); at most 720001 fit"),
    ("plan --via 0.5 -0.5 0.5 --duration 1e5", "the move's duration is 100000 s"),
    ("openloop --volts 1 0 0 --duration 1e9",
     "the open-loop test's duration is 1e+09 s; it must lie in 0.005 … 3600 s"),
    ("openloop --volts 1 0 0 --h 5 --duration 1", "the open-loop test's step h is 5 s"),
    ("openloop --volts 0 0 0 --duration 1 --payload 1e300",
     "the payload is 1e+300 kg; it must lie in 0 … 100 kg"),
    ("openloop --volts 0 0 0 --duration 1 --payload -3", "the payload is -3 kg"),
    ("model linear --h 1e-300", "--h is 1e-300 s; it must lie in 0.0001 … 0.1 s"),
    ("model linear --h 1e300", "--h is 1e+300 s; it must lie in 0.0001 … 0.1 s"),
    ("fk --q 1e308 0 0 0 0 0", "--q: joint 1 at 1e+308 rad is outside its range -2.7925 … 2.7925"),
    ("model hold --q 0 1e300 0", "--q: joint 2 at 1e+300 rad is outside its range -3.9270 … "),
    ("run --offline --run-length 1e5",
     "the run's duration is 100000 s; it must lie in 0.005 … 3600"),
    ("run --clock-hz 1e-300", "the /clock rate is 1e-300 Hz; it must lie in 0.1 … 200 Hz"),
    ("plan --from nan 0 0", "not a finite number: 'nan'"),
    ("plan --h 0", "must be > 0, got '0'"),
    ("plan --to 9 9 9", "joint 2 at 0.900000 rad, outside its range"),
    ("fk --q 1 2 3", "expected 6 arguments"),
    ("fk --q 1 2 3 4 5 inf", "not a finite number: 'inf'"),
    ("ik --xyz 10 10 10", "beyond the reach 0.8653 m"),
    ("ik --xyz 0.5 0.1 0.2 --config xyz", "bad configuration 'xyz'"),
    ("model hold --q 0 0", "expected 3 arguments"),
]


@pytest.mark.parametrize(("argv", "named"), CASES)
def test_bad_input_exits_2_with_one_line_naming_it(
    argv: str, named: str, files: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(argv.format(d=files).split())
    err = capsys.readouterr().err
    assert code == 2
    assert named.format(d=files) in err
    assert err.count("\n") == 1  # one line, no usage dump, no traceback
