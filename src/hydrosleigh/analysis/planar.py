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
from scipy.integrate import quad

from hydrosleigh.analysis.energies import Regime, equilibria
from hydrosleigh.analysis.exact import ExactSolution, exact_solution, integrate_along
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.model.sleigh import Sleigh

__all__ = [
    "LimitCircles",
    "Monodromy",
    "PlanarMotion",
    "delta_theta",
    "limit_circles",
    "monodromy",
    "period",
    "zero_circulation_distance",
]

ROTATION_TOL = 1e-9
"""``Delta theta / 2 pi`` within this of ``p/q`` (``q <= MAX_DENOMINATOR``) counts as ``p/q``."""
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
    h = np.asarray(h, dtype=float)
    _check_subcritical(sleigh, h)
    if sleigh.E == 0.0:
        return 2.0 * np.pi * math.sqrt(sleigh.D) / abs(sleigh.rho_alpha) + 0.0 * h
    return math.sqrt(2.0) * np.pi * sleigh.D / np.sqrt(sleigh.E * (sleigh.h0 - h))


def delta_theta(sleigh: Sleigh, h):
    """Increment of the heading over one period (E:Deltaphi, corrected), any ``L2``.

    .. math:: \\Delta\\theta = 2\\pi\\,\\mathrm{sign}(\\rho\\alpha)\\,\\frac{\\sqrt D\\,P}{E}
              \\Big(1 - \\sqrt{\\frac{h_0}{h_0 - h}}\\Big), \\qquad P = M L_1 + L_2 Z

    It is zero when ``Z = L1 = 0`` and for every energy when ``P = 0``.
    """
    h = np.asarray(h, dtype=float)
    _check_subcritical(sleigh, h)
    if sleigh.E == 0.0:
        return 0.0 * h
    P = sleigh.M * sleigh.L1 + sleigh.L2 * sleigh.Z
    k = 2.0 * np.pi * math.copysign(1.0, sleigh.rho_alpha) * math.sqrt(sleigh.D) * P / sleigh.E
    return k * (1.0 - np.sqrt(sleigh.h0 / (sleigh.h0 - h)))


def _check_subcritical(sleigh: Sleigh, h) -> None:
    if sleigh.rho_alpha == 0.0 and sleigh.E == 0.0:
        raise ValueError("alpha = Z = L1 = 0: every state is an equilibrium; no period")
    if sleigh.rho_alpha == 0.0:
        raise ValueError("alpha = 0: there is no subcritical regime (h0 = 0)")
    if np.any(~np.isfinite(h)) or np.any(h < 0) or np.any(h >= sleigh.h0):
        raise ValueError(f"h must satisfy 0 <= h < h0 = {sleigh.h0} (subcritical), got {h}")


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
        ``ROTATION_TOL`` with ``q <= MAX_DENOMINATOR``, else ``None``.
    fixed_point
        Centre ``Q`` of the rotation ``S`` (``None`` for an integer rotation number), in the
        frame where the initial pose is ``theta = x = y = 0``.
    annulus
        ``(r_in, r_out)``: the path stays in this annulus about ``Q``.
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
    """Period, ``Delta theta``, ``Delta x, Delta y`` and the type of motion for ``h < h0``.

    The pose of ``initial`` is ignored: the shift is measured from ``theta = x = y = 0``.
    """
    st = as_state(initial)
    sol = exact_solution(sleigh, State(st.omega, st.v1))
    if sol.regime is not Regime.SUBCRITICAL:
        raise ValueError(f"the monodromy needs h < h0; this state is {sol.regime.value}")
    if sol.kind == "uniform":
        raise ValueError("alpha = Z = L1 = 0: every state is an equilibrium; no period")
    if sol.kind == "rest":  # the limit h -> 0 of the periodic orbits
        T, dth = float(period(sleigh, 0.0)), 0.0
    else:
        T, dth = sol.period, sol.delta_theta
    dz = complex(integrate_along(sol, 0.0, np.array([T]))[0])
    nu = dth / (2.0 * math.pi)
    frac = Fraction(nu).limit_denominator(MAX_DENOMINATOR)
    rotation = frac if abs(nu - float(frac)) <= ROTATION_TOL * max(1.0, abs(nu)) else None
    scale = T * max(abs(sol.omega0), abs(sol.v10), sol.frame.radius / math.sqrt(sleigh.M))
    if rotation is not None and rotation.denominator == 1:
        moving = abs(dz) > 1e-9 * max(scale, 1e-300)
        motion = PlanarMotion.UNBOUNDED if moving else PlanarMotion.PERIODIC
        return Monodromy(T, dth, dz.real, dz.imag, motion, rotation, None, None)
    q = dz / (1.0 - cmath.exp(1j * dth))
    ts = np.linspace(0.0, T, 2049)
    path = integrate_along(sol, 0.0, ts)
    dist = np.abs(path - q)
    motion = PlanarMotion.ANNULUS_DENSE if rotation is None else PlanarMotion.ANNULUS_PERIODIC
    return Monodromy(
        T, dth, dz.real, dz.imag, motion, rotation, (q.real, q.imag),
        (float(dist.min()), float(dist.max())),
    )  # fmt: skip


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

    The centres are the limits of the body point ``(0, rho(t))`` with a floating radius
    ``rho`` that tends to ``r_pm``; its space velocity is
    ``(v1 - rho omega + i rho') exp(i theta)``, integrated exactly by quadrature of the closed
    form (the paper's construction omits ``i rho'``: errata). At ``h = h0`` ``rho = R`` is
    constant and the oscillatory tails are done by QAWF (:func:`scipy.integrate.quad`).
    """
    st = as_state(initial)
    sol = exact_solution(sleigh, st)
    if sol.kind in ("equilibrium", "uniform") or (sol.kind == "rest" and sleigh.rho_alpha == 0):
        eq_r = _radius(st.omega, st.v1)
        centre = _centre(complex(st.x, st.y), st.theta, eq_r)
        return LimitCircles(eq_r, eq_r, st.omega, st.omega, centre, centre, 0.0)
    if sol.regime is Regime.SUBCRITICAL:
        raise ValueError("limit circles need h >= h0; this state is subcritical (periodic)")
    eqs = equilibria(sleigh, sol.h)
    plus, minus = eqs[0], eqs[-1]
    if sol.regime is Regime.SUPERCRITICAL:
        dplus, dminus, rho0 = _super_displacements(sol, plus, minus)
    else:
        dplus, dminus, rho0 = _critical_displacements(sol, plus)
    z0 = complex(st.x, st.y) + (1j * rho0 * cmath.exp(1j * st.theta) if dplus is not None else 0)
    cp = None if dplus is None else z0 + dplus
    cm = None if dminus is None else z0 + dminus
    dist = None if cp is None or cm is None else abs(cp - cm)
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


def _super_displacements(sol: ExactSolution, plus, minus):
    """``C(+-inf) - P(0)`` for the floating point ``P = z + i rho exp(i theta)``."""
    rp, rm = plus.radius, minus.radius
    if not (math.isfinite(rp) and math.isfinite(rm)):
        return None, None, 0.0
    mu = sol.consts["mu"]

    def rho(t):
        return rm + (rp - rm) * 0.5 * (1.0 + np.tanh(sol.transition(t)))

    def velocity(t):
        om, v = sol.velocities(t)
        y = sol.transition(t)
        e = np.exp(-2.0 * np.abs(y))
        drho = (rp - rm) * 2.0 * mu * e / (1.0 + e) ** 2  # (rp - rm) mu sech(y)^2 / 2
        return (v - rho(t) * om + 1j * drho) * np.exp(1j * sol.heading(t))

    y0 = sol.consts["Y0"]
    t_hi, t_lo = (40.0 - y0) / mu, (-40.0 - y0) / mu  # the integrand is below e^-80 beyond
    ends = integrate_along(sol, 0.0, np.array([max(t_hi, 0.0), min(t_lo, 0.0)]), velocity)
    return complex(ends[0]), complex(ends[1]), float(rho(0.0))


def _critical_displacements(sol: ExactSolution, eq):
    """``C(+-inf) - C(0)`` for the point ``(0, R)``: ``int (v1 - R omega) exp(i theta)``."""
    R, om_star = eq.radius, eq.omega
    if not math.isfinite(R) or om_star == 0.0:
        return None, None, 0.0

    def velocity(t):
        om, v = sol.velocities(t)
        return (v - R * om) * np.exp(1j * sol.heading(t))

    # beyond a few transit times the amplitude (v1 - R omega) e^{i(theta - om* t)} is smooth
    # and slowly decaying: Fourier integral by QAWF
    t_cut = 64.0 * sol.frame.sqrt_d / abs(sol.frame.a) * (1.0 + abs(sol.consts["w0"]))
    near = integrate_along(sol, 0.0, np.array([t_cut, -t_cut]), velocity)
    out = []
    for sign, inner in ((1.0, near[0]), (-1.0, near[1])):

        def amp(t, part, sign=sign):
            tt = sign * t
            val = velocity(np.array([tt]))[0] * cmath.exp(-1j * om_star * tt)
            return val.real if part == 0 else val.imag

        w = sign * om_star
        ar_c = quad(amp, t_cut, np.inf, args=(0,), weight="cos", wvar=w, limlst=200)[0]
        ar_s = quad(amp, t_cut, np.inf, args=(0,), weight="sin", wvar=w, limlst=200)[0]
        ai_c = quad(amp, t_cut, np.inf, args=(1,), weight="cos", wvar=w, limlst=200)[0]
        ai_s = quad(amp, t_cut, np.inf, args=(1,), weight="sin", wvar=w, limlst=200)[0]
        tail = complex(ar_c - ai_s, ar_s + ai_c)
        out.append(complex(inner) + sign * tail)
    return out[0], out[1], R


def zero_circulation_distance(sleigh: Sleigh) -> float | None:
    r"""Distance between the limit circles' centres for ``alpha = 0`` (E:distance_sqd), any L2.

    .. math:: |\Delta C|^2 = \frac{2\pi D}{Z^2}\,\frac{\zeta}{c_1^2+\zeta^2}\,
              \frac{\cosh\pi\zeta - \cos\pi c_1}{\sinh\pi\zeta}, \quad
              \zeta = \frac{DZ}{E},\ c_1 = \frac{\sqrt D\,(M L_1 + L_2 Z)}{E}

    It does not depend on the energy. ``None`` when ``Z = 0`` (the limit motions are
    straight lines).
    """
    if sleigh.Z == 0.0:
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
