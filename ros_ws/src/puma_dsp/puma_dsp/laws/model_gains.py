"""What every law designed on its joint's linear model shares: the joint, beside the gains.

A model-based law (lead/lag, optimal, predictive) needs to know its joint, and the registry's
factory receives only (gains, h, u_limit): :class:`ModelGains` therefore carries the joint beside
the gains. It is not a gain (not in ``SPECS``, not in :meth:`~puma_dsp.gains.Gains.as_dict`,
not a preset key); :meth:`ModelGains.from_mapping` sets it from the ``joint`` that
:func:`~puma_dsp.laws.registry.make_law` passes, and :meth:`ModelGains.model` raises
:class:`~puma_dsp.gains.GainError` for gains with no joint.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import field
from typing import Self

from puma_description.dynamics import NOMINAL, ModelVariant
from puma_description.linear import DiscreteModel
from puma_dsp.design import pid_design
from puma_dsp.gains import GainError, Gains

MODEL_JOINTS = (1, 2, 3)
"""The joints with a linear model (eq. 2.33)."""


@functools.cache
def joint_model(joint: int, h: float) -> DiscreteModel:
    """The ZOH model of ``joint`` (1-3) at interval ``h`` (s), from the shipped parameters
    (:func:`puma_dsp.design.pid_design.joint_model`, cached)."""
    return pid_design.joint_model(joint, h)


class ModelGains(Gains):
    """Gains of a law designed on its joint's linear model: the gains, plus the joint.

    Attributes
    ----------
    joint : int or None
        The joint (1-3) whose ZOH model the law is designed on; keyword-only, not a gain.
        None (the default) only for gains that are validated but never built into a law.
    variant : ModelVariant
        Scale factors of the law's internal nonlinear model (the ``mismatch`` scenario:
        gravity × 0.5, §6.2.4); keyword-only, not a gain. Laws without a nonlinear internal
        model ignore it.
    """

    joint: int | None = field(default=None, kw_only=True)
    variant: ModelVariant = field(default=NOMINAL, kw_only=True)

    def __post_init__(self) -> None:
        super().__post_init__()
        joint = self.joint
        if joint is not None and (
            isinstance(joint, bool) or not isinstance(joint, int) or joint not in MODEL_JOINTS
        ):
            raise GainError(f"{self.LAW} joint {joint!r} is not a primary joint; it must be 1-3")

    @classmethod
    def from_mapping(cls, values: Mapping[str, object], joint: int | None = None) -> Self:
        """Build from a key → value mapping; ``joint`` (1-3) selects the model the law is
        designed on (and names itself in the messages of the base checks)."""
        return dataclasses.replace(super().from_mapping(values, joint), joint=joint)

    def checked_joint(self) -> int:
        """The joint (1-3) the law is designed on; GainError if no joint is set."""
        if self.joint is None:
            raise GainError(
                f"{self.LAW} is designed on its joint's model, but its gains name no joint; "
                f"build them with joint=1, 2 or 3"
            )
        return self.joint

    def model(self, h: float) -> DiscreteModel:
        """The ZOH model (at ``h`` s) the law is designed on; GainError if no joint is set."""
        return joint_model(self.checked_joint(), h)


__all__ = ["MODEL_JOINTS", "ModelGains", "joint_model"]
