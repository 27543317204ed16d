"""The reduced system on v2 = 0 (E:Working_Hydro_Sleigh_Equations), its energy and bracket.

Every function takes plain floats ``J, M, L1, L2, Z, rho_alpha`` (``Sleigh.reduced_args``)
so that a scipy solver, a vectorised sweep or a compiled kernel can call it as it is.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "energy",
    "equilibrium_function",
    "poisson_bracket",
    "reduced_rhs",
]


def equilibrium_function(omega, v1, L1: float, Z: float, rho_alpha: float):
    """``s = L1 omega + Z v1 + rho alpha``; its zero set is the line of equilibria ``ell``."""
    return L1 * omega + Z * v1 + rho_alpha


def energy(omega, v1, J: float, M: float, L2: float):
    """Reduced energy ``H = (J omega^2 + M v1^2 - 2 L2 omega v1) / 2``."""
    return 0.5 * (J * omega * omega + M * v1 * v1 - 2.0 * L2 * omega * v1)


def reduced_rhs(t, y, J, M, L1, L2, Z, rho_alpha):
    """Right-hand side of the reduced system, with the reconstruction if ``y`` has 5 entries.

    .. math:: \\dot\\omega = s (L_2\\omega - M v_1)/D, \\quad
              \\dot v_1 = s (J\\omega - L_2 v_1)/D, \\quad
              \\dot\\theta = \\omega,\\ \\dot x = v_1\\cos\\theta,\\ \\dot y = v_1\\sin\\theta

    Parameters
    ----------
    t
        Time (unused: the system is autonomous).
    y
        ``(omega, v1)`` or ``(omega, v1, theta, x, y)``; extra trailing axes are broadcast.
    """
    omega, v1 = y[0], y[1]
    s = (L1 * omega + Z * v1 + rho_alpha) / (J * M - L2 * L2)
    d_omega = s * (L2 * omega - M * v1)
    d_v1 = s * (J * omega - L2 * v1)
    if len(y) == 2:
        return np.array([d_omega, d_v1])
    theta = y[2]
    return np.array([d_omega, d_v1, omega, v1 * np.cos(theta), v1 * np.sin(theta)])


def poisson_bracket(dF, dG, omega, v1, L1: float, Z: float, rho_alpha: float, D: float):
    """Bracket of Remark 1 from the gradients ``dF = (F_omega, F_v1)``, ``dG``.

    .. math:: \\{F, G\\} = -\\frac{s}{D}\\,(F_\\omega G_{v_1} - F_{v_1} G_\\omega)

    With ``G = H`` it generates the reduced vector field.
    """
    s = equilibrium_function(omega, v1, L1, Z, rho_alpha)
    return -(s / D) * (dF[0] * dG[1] - dF[1] * dG[0])
