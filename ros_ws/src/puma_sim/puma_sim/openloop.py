"""The thesis's open-loop tests (§2.5): constant voltages into the model from rest.

Test 1a/1b/1c: 10 V on one joint, 0 V on the others; test 2a: 0 V everywhere (the arm falls
under gravity); test 2b: the holding voltages of the start configuration (the arm stays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from puma_description.linear import holding_voltages
from puma_description.parameters import JOINTS, PlantParameters
from puma_msgs_py.limits import PAYLOAD_RANGE_KG, check_range, check_samples
from puma_sim.plant import Plant, PlantInputError


@dataclass(frozen=True)
class OpenLoopRun:
    """Sampled response: ``t`` (K,) s, ``q`` (K, 3) rad, ``qd`` (K, 3) rad/s, ``volts`` (3,) V."""

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    qd: NDArray[np.float64]
    volts: NDArray[np.float64]


def open_loop(
    params: PlantParameters,
    volts: ArrayLike | None,
    duration: float,
    h: float = 0.005,
    payload_kg: float = 0.0,
    start: ArrayLike = (0.0, 0.0, 0.0),
) -> OpenLoopRun:
    """Apply constant ``volts`` (V, 3 values) for ``duration`` s from rest at ``start`` (rad).

    ``volts=None`` applies the holding voltages of ``start`` (test 2b) and starts the armature
    currents at their steady holding value, so the arm is in equilibrium from t = 0; otherwise
    the currents start at zero, as for a drive switched on at t = 0. The run's ``volts`` are
    what the motors get: clipped to the amplifier's ±``voltage_limit``.
    ``duration`` and ``h`` within :func:`~puma_msgs_py.limits.check_samples`'s limits,
    ``payload_kg`` within :data:`~puma_msgs_py.limits.PAYLOAD_RANGE_KG`; else
    :class:`~puma_msgs_py.limits.LimitError`.
    """
    check_samples("the open-loop test", duration, h)
    check_range("the payload", payload_kg, *PAYLOAD_RANGE_KG, "kg")
    plant = Plant(params)
    if payload_kg:
        plant.set_payload(payload_kg)
    plant.set_positions(start)
    if volts is None:
        applied = holding_voltages(params, start, plant.payload)
    else:
        applied = np.asarray(volts, dtype=np.float64)
        if applied.shape != (JOINTS,):
            raise PlantInputError(f"volts must be 3 values, got shape {applied.shape}")
    applied = np.clip(applied, -params.voltage_limit, params.voltage_limit)
    if volts is None:
        state = plant.state
        state[0, 6:9] = applied / np.asarray(params.motors.resistance)
        plant.set_state(state)
    steps = round(duration / h)
    states = np.empty((steps + 1, 9))
    states[0] = plant.state[0]
    for k in range(steps):
        plant.step(applied, h)
        states[k + 1] = plant.state[0]
    t = np.asarray(np.arange(steps + 1) * h, dtype=np.float64)
    return OpenLoopRun(t=t, q=states[:, 0:3], qd=states[:, 3:6], volts=applied)
