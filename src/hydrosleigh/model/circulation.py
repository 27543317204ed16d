"""The circulation constants alpha, beta and their rule under a change of body frame.

The rule is the one under which the Chaplygin-Lamb equations (E:Kirchhoff_1_2D_circulation),
as printed, keep their form when the body frame is moved: ``(alpha, beta)`` shifts by
``+kappa * origin`` and then rotates with the axes. The paper prints the shift with the
opposite sign; see ``docs/errata.md`` (E2).
"""

from __future__ import annotations

import numpy as np

from hydrosleigh.model.inertia import rotation

__all__ = ["change_of_frame_circulation"]


def change_of_frame_circulation(
    alpha: float, beta: float, kappa: float, origin, angle: float
) -> tuple[float, float]:
    """Circulation constants in a displaced and rotated body frame.

    .. math:: (\\tilde\\alpha, \\tilde\\beta)^T = R(-\\upsilon)\\big((\\alpha,\\beta)^T
              + \\kappa\\,(r, s)^T\\big)

    Parameters
    ----------
    alpha, beta
        Constants in the old frame.
    kappa
        Circulation around the body.
    origin
        New origin ``(r, s)`` in old-frame coordinates.
    angle
        Angle ``upsilon`` from the old first axis to the new one.
    """
    shifted = np.array([alpha, beta], dtype=float) + kappa * np.asarray(origin, dtype=float)
    a, b = rotation(angle).T @ shifted
    return float(a), float(b)
