"""Build a joint's :class:`~puma_dsp.controller.JointController` from names and the data files.

The DSP node and the offline loop both call :func:`joint_controller`, so the graph and the
offline run hold identical laws, calibrations and codecs.
"""

from __future__ import annotations

from collections.abc import Mapping

from puma_description.board import BoardSpec, load_board_spec
from puma_description.dynamics import NOMINAL, ModelVariant
from puma_description.parameters import PlantParameters, load_parameters
from puma_dsp.controller import JointController
from puma_dsp.homing import HomingSettings
from puma_dsp.laws import LawError, law_info, make_law
from puma_dsp.safety import SafetySettings


def check_homing(law: str) -> None:
    """Raise :class:`LawError` if ``law`` cannot run the startup homing (a feedforward-only
    law has no trajectory for the search, so it would never reach the index)."""
    if law_info(law).feedforward_only:
        raise LawError(
            f"{law} is feedforward only and cannot follow the homing search; run it with "
            "counters preset (--no-homing) or use a law with feedback (computed_torque_apd)"
        )


def joint_range(params: PlantParameters, joint: int) -> tuple[float, float]:
    """(lower, upper) range of ``joint`` (1..3), rad, from the plant's parameter file."""
    lower, upper = params.joint_limits[joint - 1]
    return float(lower), float(upper)


def joint_controller(
    joint: int,
    law: str,
    h: float = 0.005,
    homing: HomingSettings | None = None,
    gains: Mapping[str, float] | None = None,
    board: BoardSpec | None = None,
    params: PlantParameters | None = None,
    model: ModelVariant = NOMINAL,
    safety: SafetySettings | None = None,
) -> JointController:
    """The controller of ``joint`` (1..3) running ``law`` every ``h`` s.

    ``homing`` None: counters preset; ``gains`` override the law's presets; ``board`` and
    ``params`` default to the shipped data files; ``model`` scales the internal model of a law
    that has one (the ``mismatch`` scenario); ``safety`` the path tolerance and saturation time
    (None: defaults, no tolerance). Raises the laws' errors for a bad name or gain.
    """
    if homing is not None:
        check_homing(law)
    spec = board if board is not None else load_board_spec()
    plant = params if params is not None else load_parameters()
    return JointController(
        make_law(law, joint, h, gains, model=model),
        spec.joints[joint - 1],
        spec.dac,
        spec.adc,
        joint_range(plant, joint),
        homing,
        safety,
    )


__all__ = ["check_homing", "joint_controller", "joint_range"]
