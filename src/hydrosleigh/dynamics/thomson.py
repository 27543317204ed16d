"""Thomson's vortex ``n``-gon around a free circular cylinder: the relative equilibrium and
its linear stability, from the body-vortex vector field of :mod:`hydrosleigh.dynamics.vortices`.

``n`` vortices of strength ``Gamma`` at the vertices of a regular polygon of radius ``R0``
centred on a cylinder of radius ``R`` (no fin, no circulation around the cylinder), the
problem of Kurakin and Ostrovskaya (Rus. J. Nonlin. Dyn. 18, 2022). Its parameters: ``n``,
``q = R^2 / R0^2`` and ``a``, the cylinder's mass with its added mass in units of the added
mass ``pi rho R^2`` (``a = 1``: a massless shell; ``a = inf``: the cylinder held fixed). The
polygon turns rigidly at a rate ``Omega`` with the cylinder at rest; in the frame turning with
it the state is at rest, and the spectrum of the field there (central differences of the
compiled right-hand side) decides linear stability. Results: ``docs/vortices.md``.
"""

from __future__ import annotations

import math

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.vortices import PointVortices
from hydrosleigh.flow.conformal import ConformalMap

__all__ = ["thomson_polygon", "thomson_spectrum", "thomson_stable"]

_CIRCLE = ConformalMap(np.array([1.0 + 0j, 0j]))  # R = 1


def _arguments(n: int, q: float, a: float) -> tuple[np.ndarray, tuple]:
    """The solver's state at the polygon (``R = 1``, ``Gamma = 1``, ``rho = 1``, the body at
    rest) and the compiled terms' parameters."""
    n = check.count("n", n, minimum=2)
    q = check.real("q", q)
    if not 0.0 < q < 1.0:
        raise ValueError(f"q = R^2/R0^2 must lie in (0, 1), got {q}")
    a = check.positive_or_inf("a", a)
    r0 = 1.0 / math.sqrt(q)
    turn = np.exp(2j * math.pi * np.arange(n) / n)
    vortices = PointVortices(_CIRCLE, np.column_stack([r0 * turn.real, r0 * turn.imag]),
                             np.ones(n))  # fmt: skip
    mass = a * math.pi
    Iinv = np.diag([1.0, 1.0 / mass, 1.0 / mass])  # the spin decouples from a circle
    args = (Iinv, 1.0, 0.0, 0.0, 0.0, np.ones(n), np.array(vortices.boundary.coefficients),
            np.array(vortices._h), False)  # fmt: skip
    y = np.concatenate([np.zeros(6), np.column_stack([r0 * turn.real, r0 * turn.imag]).ravel()])
    return y, args


def thomson_polygon(n: int, q: float, a: float) -> tuple[float, np.ndarray, tuple]:
    """The relative equilibrium: ``(Omega, u, g)`` with ``Omega`` the polygon's rate (read off
    the field), ``u = (p1, p2, zeta_1, ..., zeta_n)`` (real pairs) the state in the turning
    frame and ``g(u)`` the field there, which vanishes at ``u`` (to rounding)."""
    from hydrosleigh.dynamics._vortex_kernels import rhs

    y0, args = _arguments(n, q, a)
    d = rhs(0.0, y0, *args)
    omega = (d[7] * y0[6] - d[6] * y0[7]) / (y0[6] ** 2 + y0[7] ** 2)
    keep = np.r_[1, 2, 6 : y0.size]

    def g(u: np.ndarray) -> np.ndarray:
        y = y0.copy()
        y[keep] = u
        out = rhs(0.0, y, *args)[keep]
        out[0::2] += omega * u[1::2]  # d/dt (e^(-i Omega t) w) = ... - i Omega w
        out[1::2] -= omega * u[0::2]
        return out

    return float(omega), y0[keep], g


def thomson_spectrum(n: int, q: float, a: float, h: float = 1e-6) -> np.ndarray:
    """The eigenvalues of the linearisation at the polygon (central differences of step
    ``h``) in units of ``Gamma / (2 pi R0^2)``, the pair's rate in the plane."""
    _, u, g = thomson_polygon(n, q, a)
    J = np.column_stack([(g(u + e) - g(u - e)) / (2.0 * h) for e in h * np.eye(u.size)])
    return np.linalg.eigvals(J) * (2.0 * math.pi / q)


def thomson_stable(n: int, q: float, a: float, tol: float = 1e-6) -> bool:
    """Linear stability: every eigenvalue off the symmetry's zero cluster (``|lambda| > 1e-3``,
    which the differences split by about ``1e-5``) has ``|Re lambda| <= tol``."""
    ev = thomson_spectrum(n, q, a)
    off = ev[np.abs(ev) > 1e-3]
    return bool(off.size == 0 or np.abs(off.real).max() <= tol)
