"""Swimming: the energy balance of an actuated run, the limit cycle of a periodic gait by
shooting, its Floquet multipliers and its means (speed, turning, power, cost of transport)."""

from __future__ import annotations

import numpy as np

from hydrosleigh.integrate.trajectory import Trajectory

__all__ = ["energy_balance"]


def energy_balance(trajectory: Trajectory) -> dict:
    """The balance ``T(t) - T(0) = W(t) - Q(t)`` of an actuated run, checked.

    Returns
    -------
    dict
        ``max_residual`` (``max |T - T(0) - W + Q|``), ``scale`` (the largest of ``|T|``,
        ``|W|``, ``Q`` along the run) and ``max_relative_residual`` (their ratio; 0 at rest),
        and the final ``actuator_work`` and ``dissipated_energy``.
    """
    extra = trajectory.extra
    if "energy_residual" not in extra:
        raise ValueError("trajectory has no energy balance: simulate(actuation=..., drag=...)")
    residual = float(np.max(np.abs(extra["energy_residual"])))
    scale = max(float(np.max(np.abs(extra[k]))) for k in
                ("energy", "actuator_work", "dissipated_energy"))  # fmt: skip
    return {
        "max_residual": residual,
        "scale": scale,
        "max_relative_residual": residual / scale if scale > 0.0 else 0.0,
        "actuator_work": float(extra["actuator_work"][-1]),
        "dissipated_energy": float(extra["dissipated_energy"][-1]),
    }
