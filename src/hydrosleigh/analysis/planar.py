"""Motion of the contact point on the plane: monodromy (h < h0) and limit circles (h >= h0).

Paper, section 3.1 (Theorem 3.1) and section 4. The subcritical quantities come from the exact
solution of :mod:`hydrosleigh.analysis.exact`: the period and ``Delta theta`` in closed form,
``Delta x, Delta y`` by quadrature over one period.
"""

from __future__ import annotations

import cmath
import enum
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.analysis.energies import Regime
from hydrosleigh.analysis.exact import exact_solution, reduced_state
from hydrosleigh.integrate.state import State
from hydrosleigh.model.sleigh import Sleigh, as_sleigh

__all__ = [
    "LimitCircles",
    "Monodromy",
    "PlanarMotion",
    "classify",
    "delta_theta",
    "limit_circles",
    "monodromy",
    "period",
    "zero_circulation_distance",
]

ROTATION_TOL = 1e-9
"""``Delta theta / 2 pi`` within this, relative, of ``p/q`` (``q <= MAX_DENOMINATOR``) counts
as ``p/q``. Relative: ``Delta theta`` is computed to a few ``eps`` relative at every energy, so
a small rotation (``h << h0``) is not an integer one unless it is exactly 0, or so small
(``~ 1e-300``) that the fixed point of the monodromy overflows."""
MAX_DENOMINATOR = 1000


class PlanarMotion(enum.Enum):
    """Type of subcritical motion on the plane (Theorem 3.1)."""

    PERIODIC = "periodic"
    UNBOUNDED = "unbounded"
    ANNULUS_PERIODIC = "annulus-periodic"
    ANNULUS_DENSE = "annulus-dense"


def period(sleigh: Sleigh, h):
    """Period ``T(h)`` of the reduced motion for ``0 <= h < h0`` (E:Period), any ``L2``.

    .. math:: T = \\frac{2\\pi\\sqrt D}{\\sqrt{a^2 - c^2}}
              = \\frac{\\sqrt2\\,\\pi D}{\\sqrt{E (h_0 - h)}}

    For ``Z = L1 = 0`` (no line of equilibria) ``T = 2 pi sqrt(D) / |rho alpha|``.
    """
    h = _subcritical(sleigh, h)
    if sleigh.E == 0.0:
        return 2.0 * np.pi * math.sqrt(sleigh.D) / abs(sleigh.rho_alpha) + 0.0 * h
    return math.sqrt(2.0) * np.pi * sleigh.D / np.sqrt(sleigh.E * (sleigh.h0 - h))


def delta_theta(sleigh: Sleigh, h):
    """Increment of the heading over one period (E:Deltaphi, corrected), any ``L2``.

    .. math:: \\Delta\\theta = 2\\pi\\,\\mathrm{sign}(\\rho\\alpha)\\,\\frac{\\sqrt D\\,P}{E}
              \\Big(1 - \\sqrt{\\frac{h_0}{h_0 - h}}\\Big), \\qquad P = M L_1 + L_2 Z

    It is zero when ``Z = L1 = 0`` and for every energy when ``P = 0``. Written as
    ``-K h / (sqrt(h0 - h) (sqrt(h0) + sqrt(h0 - h)))`` it keeps its relative precision at
    small ``h`` (and loses ``eps h0 / (h0 - h)`` near ``h0``, from ``h0 - h`` in floating
    point).
    """
    h = _subcritical(sleigh, h)
    if sleigh.E == 0.0:
        return 0.0 * h
    P = sleigh.M * sleigh.L1 + sleigh.L2 * sleigh.Z
    k = 2.0 * np.pi * math.copysign(1.0, sleigh.rho_alpha) * math.sqrt(sleigh.D) * P / sleigh.E
    gap = np.sqrt(sleigh.h0 - h)  # 1 - sqrt(h0/(h0-h)) = -h / (gap (sqrt(h0) + gap)), exactly
    return -k * h / (gap * (math.sqrt(sleigh.h0) + gap))


def _subcritical(sleigh: Sleigh, h) -> np.ndarray:
    """``h`` as a float array, refused unless every entry is a subcritical energy."""
    sleigh, h = as_sleigh(sleigh), check.reals("h", h)
    if sleigh.rho_alpha == 0.0 and sleigh.E == 0.0:
        raise ValueError("alpha = Z = L1 = 0: every state is an equilibrium; no period")
    if sleigh.rho_alpha == 0.0:
        raise ValueError("alpha = 0: there is no subcritical regime (h0 = 0)")
    if np.any(~np.isfinite(h)) or np.any(h < 0) or np.any(h >= sleigh.h0):
        raise ValueError(f"h must satisfy 0 <= h < h0 = {sleigh.h0} (subcritical), got {h}")
    return h


@dataclass(frozen=True)
class Monodromy:
    """Shift of the sleigh over one period of the reduced motion (proof of Theorem 3.1).

    Attributes
    ----------
    period, delta_theta, delta_x, delta_y
        ``T`` and (E:Def_Phase_Shift) from the initial point with ``theta = x = y = 0``.
    matrix
        The monodromy ``S`` in SE(2).
    motion
        :class:`PlanarMotion` by Theorem 3.1.
    rotation
        ``Delta theta / 2 pi`` as a :class:`~fractions.Fraction` when it is ``p/q`` within
        ``ROTATION_TOL`` (relative) with ``q <= MAX_DENOMINATOR``, else ``None``.
    fixed_point
        Centre ``Q`` of the rotation ``S`` (``None`` for an integer rotation number), in the
        frame where the initial pose is ``theta = x = y = 0``.
    annulus
        ``(r_in, r_out)``: the smallest and largest ``|z(t) - Q|``, located and refined, so
        that the path stays in this annulus about ``Q`` and touches both circles. They depend
        only on the energy (errata E22).
    """

    period: float
    delta_theta: float
    delta_x: float
    delta_y: float
    motion: PlanarMotion
    rotation: Fraction | None
    fixed_point: tuple[float, float] | None
    annulus: tuple[float, float] | None

    @property
    def matrix(self) -> np.ndarray:
        """``S = [[cos dth, -sin dth, dx], [sin dth, cos dth, dy], [0, 0, 1]]``."""
        c, s = math.cos(self.delta_theta), math.sin(self.delta_theta)
        return np.array([[c, -s, self.delta_x], [s, c, self.delta_y], [0.0, 0.0, 1.0]])


def monodromy(sleigh: Sleigh, initial: State | tuple) -> Monodromy:
    """Period, ``Delta theta``, ``Delta x, Delta y``, the type of motion and the annulus.

    The pose of ``initial`` is ignored: the shift is measured from ``theta = x = y = 0``.
    ``Delta x + i Delta y`` and the annulus come from the contact point's path
    (:class:`~hydrosleigh.analysis.path.ContactPath`), whose work does not grow with the
    number of turns per period; the annulus radii are the extrema of ``|z(t) - Q|``, located
    and refined, not sampled.
    """
    st = reduced_state(initial)
    sol = exact_solution(sleigh, State(st.omega, st.v1))
    if sol.regime is not Regime.SUBCRITICAL:
        raise ValueError(f"the monodromy needs h < h0; this state is {sol.regime.value}")
    if sol.kind == "uniform":
        raise ValueError("alpha = Z = L1 = 0: every state is an equilibrium; no period")
    if sol.kind == "rest":  # the limit h -> 0 of the periodic orbits
        T, dth, residue, dz = float(period(sleigh, 0.0)), 0.0, 0.0, 0j
    else:
        T, dth, residue, dz = sol.period, sol.delta_theta, sol.delta_theta_residue, sol.period_shift
    scale = T * max(abs(sol.omega0), abs(sol.v10), sol.frame.radius / math.sqrt(sleigh.M))
    motion, rotation, q = classify(dth, residue, dz, scale)
    if q is None:
        return Monodromy(T, dth, dz.real, dz.imag, motion, rotation, None, None)
    annulus = sol.path.distance_extrema(q)
    return Monodromy(T, dth, dz.real, dz.imag, motion, rotation, (q.real, q.imag), annulus)


def classify(
    delta_theta: float, residue: float, dz: complex, scale: float
) -> tuple[PlanarMotion, Fraction | None, complex | None]:
    """The motion of Theorem 3.1, the rotation number and the fixed point ``Q`` of one period.

    ``residue`` is ``Delta theta`` reduced modulo ``2 pi``, ``dz = Delta x + i Delta y`` and
    ``scale`` the size of one period's path (``|dz|`` below ``1e-9`` of it counts as 0). ``Q``
    is ``None`` for an integer rotation number.
    """
    nu = delta_theta / (2.0 * math.pi)
    frac = Fraction(nu).limit_denominator(MAX_DENOMINATOR)
    rotation = frac if abs(nu - float(frac)) <= ROTATION_TOL * abs(nu) else None
    if rotation is None or rotation.denominator != 1:
        turn = -2j * math.sin(0.5 * residue) * cmath.exp(0.5j * residue)  # exp(i res) - 1
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            q = complex(np.complex128(dz) / turn)
        if not (math.isfinite(q.real) and math.isfinite(q.imag)):  # a rotation ~ 1e-300
            rotation = Fraction(round(nu))
    if rotation is not None and rotation.denominator == 1:
        moving = abs(dz) > 1e-9 * max(scale, 1e-300)
        return (PlanarMotion.UNBOUNDED if moving else PlanarMotion.PERIODIC), rotation, None
    motion = PlanarMotion.ANNULUS_DENSE if rotation is None else PlanarMotion.ANNULUS_PERIODIC
    return motion, rotation, q


@dataclass(frozen=True)
class LimitCircles:
    """Limit circles of the contact point for ``h >= h0`` (sections 3.1 and 4).

    Attributes
    ----------
    r_plus, r_minus
        Signed radii ``v1 / omega`` at the limits ``t -> +inf`` and ``t -> -inf`` (``inf``
        when the limit motion is straight, ``omega = 0``).
    omega_plus, omega_minus
        Angular velocities at the limits: ``> 0`` anticlockwise.
    centre_plus, centre_minus
        Centres in the space frame for the initial pose given (``None`` for a straight
        limit).
    distance
        Distance between the centres.
    """

    r_plus: float
    r_minus: float
    omega_plus: float
    omega_minus: float
    centre_plus: tuple[float, float] | None
    centre_minus: tuple[float, float] | None
    distance: float | None

    @property
    def same_direction(self) -> bool | None:
        """Whether both circles are traversed the same way (``None`` if one is straight)."""
        if self.omega_plus == 0.0 or self.omega_minus == 0.0:
            return None
        return (self.omega_plus > 0) == (self.omega_minus > 0)


def limit_circles(sleigh: Sleigh, initial: State | tuple) -> LimitCircles:
    """Radii, centres and centre distance of the limit circles for ``h >= h0``.

    The centre of a limit circle is the limit of the osculating centre
    ``z + i (v1/omega) exp(i theta)``; it is the constant guiding centre of the tail's window
    (:mod:`hydrosleigh.analysis.guiding`), reached from the initial point by quadrature over
    the passage (:class:`~hydrosleigh.analysis.path.ContactPath`). The work does not grow as
    ``h -> h0``, where the tails last ``~ (h - h0)^(-1/2)`` (or decay like ``1/t`` at
    ``h = h0``). Near ``Z = L1 = 0``, where the heading's closed form is ill-conditioned
    (:attr:`~hydrosleigh.analysis.ExactSolution.primitive_is_accurate`), the heading is a
    quadrature from ``t = 0`` and the work grows with the tails (up to ``Y = +-80``, checked
    against :data:`~hydrosleigh.analysis.path.MAX_PANELS` first).
    """
    st = reduced_state(initial)
    sol = exact_solution(sleigh, st)
    if sol.kind in ("equilibrium", "uniform") or (sol.kind == "rest" and sleigh.rho_alpha == 0):
        eq_r = _radius(st.omega, st.v1)
        centre = _centre(complex(st.x, st.y), st.theta, eq_r)
        distance = None if centre is None else 0.0  # one circle; a straight line, no centre
        return LimitCircles(eq_r, eq_r, st.omega, st.omega, centre, centre, distance)
    if sol.regime is Regime.SUBCRITICAL:
        raise ValueError("limit circles need h >= h0; this state is subcritical (periodic)")
    eqs = sol.limits
    plus, minus = eqs[0], eqs[-1]
    path = sol.path
    cp, cm = path.limit_centres()[1], path.limit_centres()[-1]
    dist = None
    if cp is not None and cm is not None:
        dist = abs(path.windows[1].centre - path.windows[-1].centre)
    return LimitCircles(
        plus.radius, minus.radius, plus.omega, minus.omega,
        None if cp is None else (cp.real, cp.imag), None if cm is None else (cm.real, cm.imag),
        dist,
    )  # fmt: skip


def _radius(omega: float, v1: float) -> float:
    if omega == 0.0:
        return math.copysign(math.inf, v1) if v1 != 0.0 else 0.0
    return v1 / omega


def _centre(z: complex, theta: float, r: float) -> tuple[float, float] | None:
    if not math.isfinite(r):
        return None
    c = z + 1j * r * cmath.exp(1j * theta)
    return (c.real, c.imag)


def zero_circulation_distance(sleigh: Sleigh) -> float | None:
    r"""Distance between the limit circles' centres for ``alpha = 0`` (E:distance_sqd), any L2.

    .. math:: |\Delta C|^2 = \frac{2\pi D}{Z^2}\,\frac{\zeta}{c_1^2+\zeta^2}\,
              \frac{\cosh\pi\zeta - \cos\pi c_1}{\sinh\pi\zeta}, \quad
              \zeta = \frac{DZ}{E},\ c_1 = \frac{\sqrt D\,(M L_1 + L_2 Z)}{E}

    It does not depend on the energy. ``None`` when ``Z = 0`` (the limit motions are
    straight lines).
    """
    if as_sleigh(sleigh).Z == 0.0:
        return None
    D, E, Z = sleigh.D, sleigh.E, sleigh.Z
    zeta = D * Z / E
    c1 = math.sqrt(D) * (sleigh.M * sleigh.L1 + sleigh.L2 * Z) / E
    az = abs(zeta) * math.pi
    # (cosh x - cos y)/sinh x for x = pi |zeta|, written to avoid overflow for large x
    ratio = (1.0 + math.exp(-2 * az) - 2 * math.cos(math.pi * c1) * math.exp(-az)) / (
        -math.expm1(-2 * az)
    )
    return math.sqrt(2.0 * math.pi * D / Z**2 * abs(zeta) / (c1 * c1 + zeta * zeta) * ratio)
