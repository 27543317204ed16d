"""Kirchhoff, Chaplygin-Lamb and constrained equations on se(2)* with reconstruction.

State ``y = (k, p1, p2, theta, x, y)``: the impulses (E:Explicit_Legendre) and the pose.
Parameters are plain: the inverse tensor ``Iinv`` and the floats ``rho, kappa, alpha, beta``
(``Sleigh.full_args``).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "chaplygin_lamb_force",
    "chaplygin_lamb_rhs",
    "constrained_rhs",
    "fin_force",
    "kirchhoff_rhs",
]


def chaplygin_lamb_force(mu, xi, rho, kappa, alpha, beta):
    """Right-hand side of (E:Kirchhoff_1_2D_circulation) for impulses ``mu``, velocities ``xi``.

    .. math:: \\dot k = v_2p_1 - v_1p_2 - \\rho(\\alpha v_1 + \\beta v_2),\\;
              \\dot p_1 = \\omega p_2 - \\kappa\\rho v_2 + \\rho\\alpha\\omega,\\;
              \\dot p_2 = -\\omega p_1 + \\kappa\\rho v_1 + \\rho\\beta\\omega
    """
    _, p1, p2 = mu
    omega, v1, v2 = xi
    return np.array(
        [
            v2 * p1 - v1 * p2 - rho * (alpha * v1 + beta * v2),
            omega * p2 - kappa * rho * v2 + rho * alpha * omega,
            -omega * p1 + kappa * rho * v1 + rho * beta * omega,
        ]
    )


def _pose_rate(xi, theta):
    """Reconstruction (E:Reconstruction_Equations_2D) solved for the pose rates."""
    omega, v1, v2 = xi
    c, s = np.cos(theta), np.sin(theta)
    return np.array([omega, v1 * c - v2 * s, v1 * s + v2 * c])


def chaplygin_lamb_rhs(t, y, Iinv, rho, kappa, alpha, beta):
    """Chaplygin-Lamb equations with circulation (E:Kirchhoff_1_2D_circulation)."""
    mu = y[:3]
    xi = Iinv @ mu
    return np.concatenate(
        [chaplygin_lamb_force(mu, xi, rho, kappa, alpha, beta), _pose_rate(xi, y[3])]
    )


def kirchhoff_rhs(t, y, Iinv):
    """Kirchhoff equations (E:Kirchhoff_2D): the Chaplygin-Lamb equations without circulation."""
    return chaplygin_lamb_rhs(t, y, Iinv, 1.0, 0.0, 0.0, 0.0)


def fin_force(mu, Iinv, rho, kappa, alpha, beta):
    """Multiplier ``lambda`` of (E:Constrained_2D_circulation): the side force of the fin.

    It is the value that keeps ``v2 = (Iinv mu)_3`` constant:
    ``lambda = -(Iinv F)_3 / (Iinv)_33`` with ``F`` the Chaplygin-Lamb force.
    """
    xi = Iinv @ mu
    force = chaplygin_lamb_force(mu, xi, rho, kappa, alpha, beta)
    return -(Iinv[2] @ force) / Iinv[2, 2]


def constrained_rhs(t, y, Iinv, rho, kappa, alpha, beta):
    """Constrained equations (E:Constrained_2D_circulation), the multiplier from ``v2 = 0``."""
    mu = y[:3]
    xi = Iinv @ mu
    force = chaplygin_lamb_force(mu, xi, rho, kappa, alpha, beta)
    force[2] -= (Iinv[2] @ force) / Iinv[2, 2]
    return np.concatenate([force, _pose_rate(xi, y[3])])
