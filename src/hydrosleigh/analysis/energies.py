"""Critical energies, the regime of an energy level and the equilibria on it (section 3)."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.analysis.level import LevelFrame
from hydrosleigh.dynamics.reduced import energy, equilibrium_function
from hydrosleigh.integrate.state import State
from hydrosleigh.model.sleigh import Sleigh, as_sleigh

__all__ = [
    "CRITICAL_RTOL",
    "Equilibrium",
    "Regime",
    "equilibria",
    "linearization",
    "regime",
    "state_at_energy",
    "state_energy",
]

CRITICAL_RTOL = 16 * np.finfo(float).eps
"""An energy with ``|h - h0| <= CRITICAL_RTOL * h0`` is critical: the gap is rounding error.

Any larger gap, even ``1e-14 * h0``, is solved by the exact sub- or supercritical formulas,
which stay accurate there: :func:`~hydrosleigh.analysis.exact_solution` computes the gap of its
initial state in exact rational arithmetic.
"""


class Regime(enum.Enum):
    """Energy regime relative to the critical energy ``h0``."""

    SUBCRITICAL = "subcritical"
    CRITICAL = "critical"
    SUPERCRITICAL = "supercritical"


def state_energy(sleigh: Sleigh, omega: float, v1: float) -> float:
    """Reduced energy ``H(omega, v1)``; velocities whose energy overflows are refused."""
    sleigh = as_sleigh(sleigh)
    omega, v1 = check.real("omega", omega), check.real("v1", v1)
    h = float(energy(omega, v1, sleigh.J, sleigh.M, sleigh.L2))
    if not math.isfinite(h):
        raise ValueError(
            f"omega, v1 are too large: their energy H overflows (omega={omega!r}, v1={v1!r})"
        )
    return h


def state_at_energy(sleigh: Sleigh, h: float, angle: float):
    """The state with ``(omega, v1)`` along ``(cos angle, sin angle)`` and energy ``h``."""
    h, angle = check.real("h", h), check.real("angle", angle)
    if not h >= 0.0:
        raise ValueError(f"h must be a finite energy >= 0, got {h}")
    d = np.array([math.cos(angle), math.sin(angle)])
    scale = math.sqrt(h / state_energy(sleigh, d[0], d[1]))
    return State(float(scale * d[0]), float(scale * d[1]))


def regime(sleigh: Sleigh, h: float) -> Regime:
    """Regime of the energy level ``h >= 0``: below, at or above ``h0`` (E:h_1h_2 context).

    Without a line of equilibria (``Z = L1 = 0``, ``h0 = inf``) every level is subcritical.
    With ``alpha = 0`` too every state is an equilibrium; then ``h0 = 0`` and levels
    ``h > 0`` are reported supercritical.
    """
    sleigh, h = as_sleigh(sleigh), check.real("h", h)
    if not h >= 0.0:
        raise ValueError(f"h must be a finite energy >= 0, got {h}")
    h0 = sleigh.h0
    if math.isinf(h0):
        return Regime.SUBCRITICAL
    if abs(h - h0) <= CRITICAL_RTOL * h0:
        return Regime.CRITICAL
    return Regime.SUBCRITICAL if h < h0 else Regime.SUPERCRITICAL


@dataclass(frozen=True)
class Equilibrium:
    """A relative equilibrium on ``ell``: the contact point runs on a circle.

    Attributes
    ----------
    omega, v1
        The constant velocities.
    stable
        ``True`` for the attractor of the level (reached as ``t -> +inf``), ``False`` for the
        repeller, ``None`` for the double equilibrium of the critical level.
    radius
        Signed radius ``v1 / omega`` (``inf`` for straight motion, ``omega = 0``).
    """

    omega: float
    v1: float
    stable: bool | None

    def __post_init__(self) -> None:
        object.__setattr__(self, "omega", float(self.omega))
        object.__setattr__(self, "v1", float(self.v1))

    @property
    def radius(self) -> float:
        """Signed radius ``v1/omega`` of the circle; its magnitude is the circle's radius."""
        if self.omega == 0.0:
            return math.copysign(math.inf, self.v1) if self.v1 != 0.0 else 0.0
        return self.v1 / self.omega

    @property
    def direction(self) -> int:
        """``+1`` anticlockwise (``omega > 0``, since ``theta' = omega``), ``-1`` clockwise,
        ``0`` straight line."""
        return int(np.sign(self.omega))


def equilibria(sleigh: Sleigh, h: float) -> tuple[Equilibrium, ...]:
    """Equilibria on the level ``H = h``: none below ``h0``, one at ``h0``, two above.

    They are ``xi = sqrt(2h) (cos psi u + sin psi w)`` with ``cos psi = -rho alpha / c``
    (see :class:`~hydrosleigh.analysis.level.LevelFrame`); the stable one has ``sin psi > 0``.
    ``sin psi = sqrt(c^2 - a^2) / c`` takes ``c^2 - a^2 = 2 E (h - h0) / D`` in exact rational
    arithmetic, so that the two stay accurate however close ``h`` is to ``h0``.
    """
    kind, h = regime(sleigh, h), check.real("h", h)
    if kind is Regime.SUBCRITICAL or sleigh.E == 0.0:
        return ()
    if kind is Regime.CRITICAL:
        return level_equilibria(sleigh, h, 0.0)
    J, M, L1, L2, Z, a = (Fraction(x) for x in sleigh.reduced_args)
    E = J * Z * Z + 2 * Z * L1 * L2 + M * L1 * L1
    excess = 2 * Fraction(h) * E / (J * M - L2 * L2) - a * a
    return level_equilibria(sleigh, h, math.sqrt(max(float(excess), 0.0)))


def level_equilibria(sleigh: Sleigh, h: float, root: float) -> tuple[Equilibrium, ...]:
    """:func:`equilibria` for ``h >= h0`` given ``root = sqrt(c^2 - a^2)`` (0 at ``h0``)."""
    frame = LevelFrame(sleigh, h)
    if root == 0.0:  # the double equilibrium of the critical level
        cos_psi = -math.copysign(1.0, sleigh.rho_alpha) if sleigh.rho_alpha != 0 else 0.0
        om, v = frame.point(cos_psi, 0.0)
        return (Equilibrium(om, v, None),)
    cos_psi = -sleigh.rho_alpha / frame.c
    sin_psi = min(root / frame.c, 1.0)
    pair = [frame.point(cos_psi, sin_psi), frame.point(cos_psi, -sin_psi)]
    # on the levels h1, h2 one equilibrium lies on an axis: put it there exactly
    for level, axis, other in ((sleigh.h1, 0, (sleigh.Z, 1)), (sleigh.h2, 1, (sleigh.L1, 0))):
        if math.isfinite(level) and abs(h - level) <= CRITICAL_RTOL * level:
            i = int(abs(pair[1][axis]) < abs(pair[0][axis]))
            point = [0.0, 0.0]
            point[other[1]] = -sleigh.rho_alpha / other[0]
            pair[i] = tuple(point)
    return (Equilibrium(*pair[0], True), Equilibrium(*pair[1], False))


def linearization(sleigh: Sleigh, omega: float, v1: float) -> tuple[np.ndarray, np.ndarray]:
    """Jacobian of the reduced field at ``(omega, v1)`` and its eigenvalues.

    On ``ell`` the Jacobian is ``f n^T / D`` with ``n = (L1, Z)`` and
    ``f = (L2 omega - M v1, J omega - L2 v1)``: one eigenvalue is 0 (along the line), the
    other ``n . f / D`` is negative at the stable equilibrium.
    """
    state_energy(sleigh, omega, v1)  # checks the arguments
    omega, v1 = float(omega), float(v1)
    J, M, L1, L2, Z, ra = sleigh.reduced_args
    D = sleigh.D
    s = float(equilibrium_function(omega, v1, L1, Z, ra))
    f = np.array([L2 * omega - M * v1, J * omega - L2 * v1])
    jac = (np.outer(f, [L1, Z]) + s * np.array([[L2, -M], [J, -L2]])) / D
    return jac, np.linalg.eigvals(jac)
