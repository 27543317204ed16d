"""Closed-form solution of the reduced system in all three regimes, for any ``L2``.

Derivation (documented in ``docs/theory.md``): on the level ``H = h`` write

.. math:: \\xi = (\\omega, v_1) = \\sqrt{2h}\\,(\\cos\\psi\\, u + \\sin\\psi\\, w), \\quad
          u = \\frac{\\mathbb I_c^{-1} n}{|m|}, \\quad w = \\frac{J_2 n}{\\sqrt D\\,|m|},

with ``n = (L1, Z)``, ``|m|^2 = n^T I_c^{-1} n = E/D`` and ``J_2`` the rotation by 90
degrees. ``u, w`` are orthonormal for the energy, so (E:Working_Hydro_Sleigh_Equations)
becomes ``sqrt(D) psi' = s = a + c cos(psi)`` with ``a = rho alpha`` and
``c = sqrt(2 h E / D)``. The half-angle tangent of ``psi`` then obeys a Riccati equation with
constant coefficients: ``tan`` (``h < h0``), linear (``h = h0``) or ``tanh`` (``h > h0``).
The heading has the exact primitive

.. math:: \\theta - \\theta_0 = \\frac{P}{E}\\big(\\sqrt D\\,(\\psi - \\psi_0) - a t\\big)
          + \\frac{Z D}{E}\\ln\\frac{s}{s_0}, \\qquad P = M L_1 + L_2 Z,

valid in every regime, and ``x + i y`` is a quadrature of ``v1 exp(i theta)``.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from decimal import ROUND_FLOOR, Decimal, localcontext
from fractions import Fraction
from functools import cached_property
from typing import NamedTuple

import numpy as np
from scipy import special

from hydrosleigh.analysis.energies import (
    CRITICAL_RTOL,
    Equilibrium,
    Regime,
    level_equilibria,
    regime,
    state_energy,
)
from hydrosleigh.analysis.level import LevelFrame
from hydrosleigh.analysis.path import ContactPath, integrate_uniform
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["ExactSolution", "exact_solution", "exact_trajectory"]

ON_LINE_RTOL = 16 * np.finfo(float).eps
"""A state with ``|s| <= ON_LINE_RTOL * (|L1 omega| + |Z v1| + |rho alpha|)`` is on ``ell``."""


class Motion(NamedTuple):
    """The reduced state and the primitives at some times (:meth:`ExactSolution.motion`)."""

    omega: np.ndarray
    v1: np.ndarray
    turn: np.ndarray
    """``theta - theta0``."""
    s: np.ndarray
    """``L1 omega + Z v1 + rho alpha``."""
    drift: np.ndarray | None
    """``int_0^t v1 dt``."""


class _Phase(NamedTuple):
    """The angle on the level and the two parts of the primitives of ``omega`` and ``v1``."""

    cos: np.ndarray
    sin: np.ndarray
    dpsi: np.ndarray
    """``psi - psi0``."""
    excess: np.ndarray
    """``sqrt(D) (psi - psi0) - a t = int (s - a) dt``."""
    log_ratio: np.ndarray
    """``ln(s / s0)``."""


@dataclass(frozen=True)
class ExactSolution:
    """The closed-form solution of the reduced system through one initial state.

    Use :func:`exact_solution` to build it. All methods take an array of times ``t``
    (measured from the initial instant) and are vectorised.

    Attributes
    ----------
    h
        Energy of the level.
    regime
        :class:`~hydrosleigh.analysis.energies.Regime` of the level.
    kind
        ``"rest"`` (``h = 0``), ``"equilibrium"`` (initial point on ``ell``), ``"uniform"``
        (``alpha = Z = L1 = 0``: every point is an equilibrium), ``"harmonic"``
        (``Z = L1 = 0``), ``"periodic"``, ``"homoclinic"`` or ``"heteroclinic"``.
    branch
        Sign of ``s`` along the orbit (+1 or -1; 0 on ``ell``).
    """

    sleigh: Sleigh
    omega0: float
    v10: float
    theta0: float
    x0: float
    y0: float
    h: float
    regime: Regime
    kind: str
    branch: int
    frame: LevelFrame
    psi0: float
    s0: float
    consts: dict

    # ---- the angle on the level ----------------------------------------------------------
    def _phase(self, t) -> _Phase:
        """The angle ``psi`` on the level at times ``t``, and the parts of the primitives."""
        t = np.asarray(t, dtype=float)
        k = self.consts
        a, sd = self.frame.a, self.frame.sqrt_d
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(t)
            return _Phase(math.cos(self.psi0) + z, math.sin(self.psi0) + z, z, z, z)
        if self.regime is Regime.SUBCRITICAL:  # tan(psi/2) = sig k tan X, X = X0 + nu t
            sig, kk, km, X = k["sig"], k["k"], k["km"], k["X0"] + k["nu"] * t
            cx, sx = (-np.sin(X), np.cos(X)) if k["shift"] else (np.cos(X), np.sin(X))
            den = cx * cx + kk * kk * sx * sx  # = 1 + (k^2 - 1) sx^2
            cos_psi = (cx * cx - kk * kk * sx * sx) / den
            sin_psi = 2.0 * sig * kk * sx * cx / den
            g = np.arctan(km / (kk + 1.0) * sx * cx / (cx * cx + kk * sx * sx))
            log_den = np.log1p(km * sx * sx) if abs(km) < 0.5 else np.log(den)
            # sqrt(D) (psi - psi0) - a t, with sqrt(D) 2 nu - |a| = -c^2 / (sqrt(a^2-c^2) + |a|)
            excess = k["drift"] * t + 2.0 * sig * sd * (g - k["g0"])
            dpsi = 2.0 * sig * (k["nu"] * t + g - k["g0"])
            return _Phase(cos_psi, sin_psi, dpsi, excess, k["log_den0"] - log_den)
        if self.regime is Regime.CRITICAL:  # chi = psi - psi*, cot(chi/2) = w0 - a t / sqrt(D)
            sig = k["sig"]
            w = k["w0"] - a * t / sd
            cos_chi = (w * w - 1.0) / (w * w + 1.0)
            sin_chi = 2.0 * w / (w * w + 1.0)
            dpsi = 2.0 * (np.arctan(k["w0"]) - np.arctan(w))
            log_ratio = math.log1p(k["w0"] ** 2) - np.log1p(w * w)
            return _Phase(-sig * cos_chi, -sig * sin_chi, dpsi, sd * dpsi - a * t, log_ratio)
        # supercritical: q = tan(psi/2) = kp tanh(Y) on the branch s > 0,
        # q = cot(psi/2) = tanh(Y) / kp on the branch s < 0, with Y = Y0 + mu t
        Y = self.transition(t)
        if self.branch > 0:
            q = k["kp"] * np.tanh(Y)
            cos_psi, sin_psi = (1.0 - q * q) / (1.0 + q * q), 2.0 * q / (1.0 + q * q)
            dpsi = 2.0 * (np.arctan(q) - k["atan_q0"])
        else:
            q = np.tanh(Y) / k["kp"]
            cos_psi, sin_psi = (q * q - 1.0) / (q * q + 1.0), 2.0 * q / (q * q + 1.0)
            dpsi = 2.0 * (k["atan_q0"] - np.arctan(q))
        log_ratio = k["log_cosh0"] - 2.0 * _log_cosh(Y) - np.log1p(q * q)
        return _Phase(cos_psi, sin_psi, dpsi, sd * dpsi - a * t, log_ratio)

    @property
    def period(self) -> float | None:
        """Period ``pi / nu`` of the reduced motion (``h < h0``, E:Period); else ``None``."""
        return math.pi / self.consts["nu"] if "nu" in self.consts else None

    @property
    def delta_theta(self) -> float | None:
        """Heading increment over one period (E:Deltaphi, corrected); else ``None``.

        .. math:: \\Delta\\theta = -\\frac{4\\pi\\,\\mathrm{sign}(a)\\,P\\,h}
                  {\\sqrt D\\,r\\,(r + |a|)}, \\qquad r = \\sqrt{a^2 - c^2}

        (the same as ``K (1 - sqrt(h0/(h0 - h)))``, without its cancellation at small ``h``),
        evaluated in 60-digit arithmetic from the exact values of the inputs and rounded.
        """
        return None if self.period is None else self._turns[0]

    @property
    def delta_theta_residue(self) -> float | None:
        """``Delta theta`` reduced to ``[-pi, pi)``, to rounding however large it is."""
        return None if self.period is None else self._turns[1]

    @property
    def period_drift(self) -> float | None:
        """``int v1 dt`` over one period, in closed form (``None`` unless periodic).

        .. math:: \\int_0^T v_1\\,dt = -\\frac{4\\pi\\,\\mathrm{sign}(a)\\,(L_1 L_2 + Z J)\\,h}
                  {\\sqrt D\\,r\\,(r + |a|)}

        (like :attr:`delta_theta`: the primitive of ``v1`` over one turn of ``psi``).
        """
        if self.period is None:
            return None
        s = self.sleigh
        coefficient = s.L1 * s.L2 + s.Z * s.J
        if self.kind == "rest" or coefficient == 0.0:
            return 0.0
        root, sig = self.consts["root"], self.consts["sig"]
        den = self.frame.sqrt_d * root * (root + abs(self.frame.a))
        return -4.0 * math.pi * sig * coefficient * self.h / den

    @property
    def period_shift(self) -> complex | None:
        """``z(T) - z(0)`` for the initial pose ``theta = x = y = 0`` (``None`` unless periodic).

        For ``Z = L1 = 0`` it has a closed form (Jacobi-Anger: ``theta = A sin(psi - phi) -
        theta_c`` and ``psi`` is uniform in time), so that its cost does not grow with the
        energy:

        .. math:: \\Delta z = 2\\pi i\\,\\frac{\\sqrt D}{|a|}\\,r\\,B_2\\,J_1(A)\\,e^{-i\\theta_c}

        with ``v1 = r (B1 cos(psi - phi) + B2 sin(psi - phi))``; otherwise it comes from the
        contact point's path (:attr:`path`).
        """
        if self.period is None:
            return None
        if self.kind == "rest":
            return 0j
        if self.sleigh.E != 0.0:
            return self.path.period_shift
        f = self.frame
        scale = f.radius * f.sqrt_d / f.a
        phi = math.atan2(f.w[0], f.u[0])
        amp = scale * math.hypot(f.u[0], f.w[0])
        b2 = -f.u[1] * math.sin(phi) + f.w[1] * math.cos(phi)
        theta_c = amp * math.sin(self.psi0 - phi)
        lead = 2j * math.pi * f.sqrt_d / abs(f.a) * f.radius * b2
        return complex(lead * special.j1(amp) * cmath.exp(-1j * theta_c))

    @cached_property
    def _turns(self) -> tuple[float, float]:
        s = self.sleigh
        if self.kind == "rest" or s.M * s.L1 + s.L2 * s.Z == 0.0:
            return 0.0, 0.0
        return _turn_per_period(s, self.omega0, self.v10)

    @cached_property
    def limits(self) -> tuple[Equilibrium, ...]:
        """The equilibria the orbit tends to (``h >= h0``): ``(attractor, repeller)``, or the
        double equilibrium; from the exact gap ``c^2 - a^2`` of the initial state."""
        if self.regime is Regime.SUBCRITICAL or self.sleigh.E == 0.0:
            return ()
        return level_equilibria(self.sleigh, self.h, self.consts.get("root", 0.0))

    def transition(self, t):
        """``Y0 + mu t``: the heteroclinic's progress, from ``-inf`` (repeller) to ``+inf``."""
        return self.consts["Y0"] + self.consts["mu"] * np.asarray(t, dtype=float)

    # ---- public evaluation -----------------------------------------------------------------
    def velocities(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``(omega(t), v1(t))``."""
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(np.asarray(t, dtype=float))
            return self.omega0 + z, self.v10 + z
        ph = self._phase(t)
        om, v = self.frame.point(ph.cos, ph.sin)
        return np.asarray(om), np.asarray(v)

    def motion(self, t) -> Motion:
        """``omega, v1, theta - theta0, s`` and ``int_0^t v1`` at times ``t``, from one phase.

        .. math:: \\theta - \\theta_0 = \\frac{P\\,X + Z D \\ln(s/s_0)}{E}, \\qquad
                  \\int_0^t v_1 = \\frac{(L_1 L_2 + Z J)\\,X - L_1 D \\ln(s/s_0)}{E}, \\qquad
                  X = \\sqrt D\\,(\\psi - \\psi_0) - a t,

        both with full relative precision when small (``X`` and ``ln(s/s0)`` are computed
        without cancellation); ``s = s0 exp(ln(s/s0))`` likewise. ``drift`` is ``None`` where
        the primitives are ill-conditioned (see :attr:`primitive_is_accurate`).
        """
        t = np.asarray(t, dtype=float)
        s = self.sleigh
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(t)
            return Motion(self.omega0 + z, self.v10 + z, self.omega0 * t, self.s0 + z, self.v10 * t)
        ph = self._phase(t)
        om, v = (np.asarray(x) for x in self.frame.point(ph.cos, ph.sin))
        if s.E == 0.0:  # harmonic: psi = psi0 + a t / sqrt(D), s = a
            f = self.frame
            scale = f.radius * f.sqrt_d / f.a
            d_sin, d_cos = ph.sin - math.sin(self.psi0), ph.cos - math.cos(self.psi0)
            primitive = [scale * (f.u[i] * d_sin - f.w[i] * d_cos) for i in (0, 1)]
            return Motion(om, v, primitive[0], self.s0 + 0.0 * t, primitive[1])
        value = math.copysign(1.0, self.s0) * np.exp(math.log(abs(self.s0)) + ph.log_ratio)
        if not self.primitive_is_accurate:  # fold onto one period, then integrate omega
            n, tau = self._fold(t.ravel())
            theta = integrate_along(self, 0.0, tau, self._omega).real
            turn = (theta + n * (self.delta_theta or 0.0)).reshape(t.shape)
            return Motion(om, v, turn, value, None)
        (p_x, p_log), (q_x, q_log) = self._primitive_coefficients
        return Motion(om, v, p_x * ph.excess + p_log * ph.log_ratio, value,
                      q_x * ph.excess + q_log * ph.log_ratio)  # fmt: skip

    @cached_property
    def _primitive_coefficients(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """``(P/E, Z D/E)`` and ``((L1 L2 + Z J)/E, -L1 D/E)``: the primitives in ``X, ln s``."""
        s = self.sleigh
        E = s.E
        return (
            ((s.M * s.L1 + s.L2 * s.Z) / E, s.Z * s.D / E),
            ((s.L1 * s.L2 + s.Z * s.J) / E, -s.L1 * s.D / E),
        )

    def equilibrium_value(self, t) -> np.ndarray:
        """``s(t) = L1 omega + Z v1 + rho alpha``, without cancellation."""
        return self.motion(t).s

    def heading(self, t) -> np.ndarray:
        """``theta(t)``, continuous, from the exact primitive of ``omega``."""
        return self.theta0 + self.turn(t)

    def turn(self, t) -> np.ndarray:
        """``theta(t) - theta0``, to full relative precision even when it is small."""
        return self.motion(t).turn

    def drift(self, t) -> np.ndarray | None:
        """``int_0^t v1 dt`` in closed form (``None`` where the primitive is ill-conditioned)."""
        return self.motion(t).drift

    @cached_property
    def primitive_is_accurate(self) -> bool:
        """Whether the primitives' rounding error stays below ``1e-12`` rad.

        Their coefficients grow like ``1/E`` near ``Z = L1 = 0``; past the bound the heading
        is a Gauss-Legendre quadrature of ``omega`` instead.
        """
        s = self.sleigh
        if s.E == 0.0 or self.kind in ("rest", "equilibrium", "uniform"):
            return True
        P = s.M * s.L1 + s.L2 * s.Z
        log_s0 = abs(math.log(abs(self.s0)))
        eps = np.finfo(float).eps
        bound = eps * (2 * np.pi * abs(P) * self.frame.sqrt_d + abs(s.Z) * s.D * (1 + log_s0))
        return bound <= 1e-12 * s.E

    def _fold(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``t = n T + tau`` with ``tau`` in ``[0, T)`` for periodic orbits (else ``n = 0``)."""
        T = self.period
        if T is None:
            return np.zeros_like(t), t
        n = np.floor(t / T)
        return n, t - n * T

    def _omega(self, t):
        return self.velocities(t)[0].astype(complex)

    def rates(self) -> float:
        """An upper bound of the angular rates present (for choosing quadrature panels)."""
        f = self.frame
        om_max = f.radius * math.sqrt(self.sleigh.M / self.sleigh.D)
        return max(om_max, (abs(f.a) + f.c) / f.sqrt_d, abs(self.omega0), 1e-300)

    @cached_property
    def path(self) -> ContactPath:
        """The contact point in bounded work (:class:`~hydrosleigh.analysis.path.ContactPath`)."""
        return ContactPath(self)

    def contact_point(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``(x(t), y(t))``, at a cost that does not grow with ``|t|``.

        Gauss-Legendre quadrature of ``v1 exp(i theta)`` near the fast passage, the guiding
        centre series where the heading winds (:mod:`hydrosleigh.analysis.guiding`), and the
        monodromy for periodic orbits; see :class:`~hydrosleigh.analysis.path.ContactPath`.
        """
        t = np.asarray(t, dtype=float)
        z = self.path(t.ravel()).reshape(t.shape)
        return z.real, z.imag

    def integrand(self, t) -> np.ndarray:
        """``v1 exp(i theta)``: the velocity of the contact point as a complex number."""
        _, v = self.velocities(t)
        return v * np.exp(1j * self.heading(t))

    def evaluate(self, t) -> np.ndarray:
        """Rows ``(omega, v1, theta, x, y)`` at times ``t``."""
        om, v = self.velocities(t)
        x, y = self.contact_point(t)
        return np.vstack([om, v, self.heading(t), x, y])


def integrate_along(sol: ExactSolution, t0: float, ts: np.ndarray, fn=None) -> np.ndarray:
    """``int_{t0}^{t} fn(tau) d tau`` for every ``t`` in ``ts`` (default ``fn`` the integrand).

    Gauss-Legendre on uniform panels no longer than ``pi / (8 * rate)`` (12 nodes each); the
    work is checked against :data:`~hydrosleigh.analysis.path.MAX_PANELS` first.
    """
    return integrate_uniform(sol.integrand if fn is None else fn, sol.rates(), t0, ts)


def _log_cosh(y):
    y = np.abs(y)
    return y + np.log1p(np.exp(-2.0 * y)) - math.log(2.0)


def reduced_state(initial) -> State:
    """``initial`` as a :class:`~hydrosleigh.State` of the reduced system: ``v2 = 0`` (the
    fin's constraint), or a ``ValueError``."""
    st = as_state(initial)
    if st.v2 != 0.0:
        raise ValueError(f"initial: the reduced system needs v2 = 0 (the fin's constraint), "
                         f"got v2={st.v2}")  # fmt: skip
    return st


def exact_solution(sleigh: Sleigh, initial) -> ExactSolution:
    """The closed-form solution through ``initial`` (a State or ``(omega, v1, theta, x, y)``).

    Covers every case: ``h = 0`` (rest), a point on ``ell`` (relative equilibrium),
    ``alpha = 0``, ``Z = 0``, ``L1 = 0``, ``Z = L1 = 0`` (harmonic), and the three regimes.
    """
    st = reduced_state(initial)
    h = state_energy(sleigh, st.omega, st.v1)
    a = sleigh.rho_alpha
    s0, gap = _exact_invariants(sleigh, st.omega, st.v1)
    frame = LevelFrame(sleigh, h)
    if math.isinf(sleigh.h0) or a == 0.0:
        kind_regime = regime(sleigh, h)
    elif abs(gap) <= CRITICAL_RTOL * a * a:  # |h - h0| <= CRITICAL_RTOL h0, exactly
        kind_regime = Regime.CRITICAL
    else:
        kind_regime = Regime.SUBCRITICAL if gap > 0 else Regime.SUPERCRITICAL
    psi0 = frame.angle(st.omega, st.v1) if h > 0 else 0.0
    if sleigh.E == 0.0 and a == 0.0:
        kind = "uniform"
    elif abs(s0) <= ON_LINE_RTOL * (abs(sleigh.L1 * st.omega) + abs(sleigh.Z * st.v1) + abs(a)):
        kind = "equilibrium"
    elif h == 0.0:
        kind = "rest"
    elif sleigh.E == 0.0:
        kind = "harmonic"
    else:
        kind = {
            Regime.SUBCRITICAL: "periodic",
            Regime.CRITICAL: "homoclinic",
            Regime.SUPERCRITICAL: "heteroclinic",
        }[kind_regime]
    return ExactSolution(
        sleigh=sleigh, omega0=st.omega, v10=st.v1, theta0=st.theta, x0=st.x, y0=st.y, h=h,
        regime=kind_regime, kind=kind, branch=int(np.sign(s0)), frame=frame,
        psi0=psi0, s0=s0, consts=_constants(kind, kind_regime, frame, psi0, s0, gap),
    )  # fmt: skip


def _exact_invariants(sleigh: Sleigh, omega: float, v1: float) -> tuple[float, float]:
    """``s0`` and ``a^2 - c^2 = 2 E (h0 - h) / D``, in exact rational arithmetic.

    Both are differences of nearly equal numbers near ``ell`` and near ``h0``; computed from
    the exact values of the floating-point inputs they are correct to rounding, so that
    ``h`` even ``1e-14 h0`` from ``h0`` keeps its gap to ``h0`` to full precision.
    """
    J, M, L1, L2, Z, a = (Fraction(x) for x in sleigh.reduced_args)
    w, v = Fraction(omega), Fraction(v1)
    s0 = L1 * w + Z * v + a
    D = J * M - L2 * L2
    two_h = J * w * w + M * v * v - 2 * L2 * w * v
    E = J * Z * Z + 2 * Z * L1 * L2 + M * L1 * L1
    return float(s0), float(a * a - two_h * E / D)


_PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459230782")


def _turn_per_period(sleigh: Sleigh, omega: float, v1: float) -> tuple[float, float]:
    """``Delta theta`` and its residue modulo ``2 pi``, in 60-digit decimal arithmetic.

    Near ``h0`` the rotation per period is ``O((h0 - h)^(-1/2))`` radians; in floating point
    its residue, which is all that ``exp(i Delta theta)`` sees, would keep only
    ``eps |Delta theta|`` of absolute precision.
    """
    J, M, L1, L2, Z, a = (Fraction(x) for x in sleigh.reduced_args)
    w, v = Fraction(omega), Fraction(v1)
    D = J * M - L2 * L2
    two_h = J * w * w + M * v * v - 2 * L2 * w * v
    E = J * Z * Z + 2 * Z * L1 * L2 + M * L1 * L1
    with localcontext() as ctx:
        ctx.prec = 60

        def dec(x: Fraction) -> Decimal:
            return Decimal(x.numerator) / Decimal(x.denominator)

        root = dec(a * a - two_h * E / D).sqrt()
        sig = 1 if a > 0 else -1
        num = -2 * _PI * sig * dec((M * L1 + L2 * Z) * two_h)
        turn = num / (dec(D).sqrt() * root * (root + dec(abs(a))))
        residue = turn - 2 * _PI * (turn / (2 * _PI) + Decimal("0.5")).to_integral_value(
            rounding=ROUND_FLOOR
        )
        return float(turn), float(residue)


def _constants(kind, reg, frame, psi0, s0, gap) -> dict:
    """The regime's constants, computed once (see :meth:`ExactSolution._phase`)."""
    if kind not in ("periodic", "homoclinic", "heteroclinic", "harmonic"):
        return {}
    a, c, sd = frame.a, frame.c, frame.sqrt_d
    sig = math.copysign(1.0, a)
    if reg is Regime.SUBCRITICAL:  # gap = a^2 - c^2 > 0
        root, big = math.sqrt(gap), abs(a) + c
        small = gap / big  # |a| - c without cancellation
        k = (big if sig > 0 else small) / root  # sqrt((a + c) / (a - c))
        # tan X0 = sig tan(psi0/2) / k, needed mod pi only. The fast passage of the orbit is
        # at X = 0 (k > 1) or X = pi/2 (k < 1): X is measured from there ("shift"), so that
        # a start near the passage keeps its full relative precision
        shift = k < 1.0
        if shift:  # X0 - pi/2, from cot X0 = sig k cot(psi0/2), in [-pi/2, pi/2]
            num, den = sig * k * math.cos(psi0 / 2), math.sin(psi0 / 2)
            x0 = -math.atan2(math.copysign(num, num * den), abs(den))
            cx, sx = -math.sin(x0), math.cos(x0)
        else:
            x0 = math.atan2(sig * math.sin(psi0 / 2), k * math.cos(psi0 / 2))
            cx, sx = math.cos(x0), math.sin(x0)
        km = 2.0 * c / small if sig > 0 else -2.0 * c / big  # k^2 - 1 without cancellation
        g0 = math.atan(km / (k + 1.0) * sx * cx / (cx * cx + k * sx * sx))
        den0 = cx * cx + k * k * sx * sx
        log_den0 = math.log1p(km * sx * sx) if abs(km) < 0.5 else math.log(den0)
        return {"sig": sig, "k": k, "km": km, "nu": root / (2.0 * sd), "root": root, "X0": x0,
                "shift": shift, "g0": g0, "drift": -sig * c * c / (root + abs(a)),
                "log_den0": log_den0}  # fmt: skip
    if reg is Regime.CRITICAL:
        chi0 = (psi0 - (math.pi if sig > 0 else 0.0)) % (2.0 * math.pi)
        w0 = 1.0 / math.tan(chi0 / 2.0)
        if abs(w0) > 2.0:  # near the double equilibrium: from s0 = 2a / (1 + w0^2), exact
            w0 = math.copysign(math.sqrt(max(2.0 * a / s0 - 1.0, 0.0)), w0)
        return {"sig": sig, "w0": w0}
    gap = -gap  # c^2 - a^2 > 0
    root, big = math.sqrt(gap), c + abs(a)
    c_plus_a, c_minus_a = (big, gap / big) if a >= 0 else (gap / big, big)
    kp = c_plus_a / root  # sqrt((c + a) / (c - a))
    if s0 > 0:
        q0, amp = math.tan(psi0 / 2.0), c_plus_a
        ratio = q0 / kp
    else:
        q0, amp = 1.0 / math.tan((psi0 % (2.0 * math.pi)) / 2.0), c_minus_a
        ratio = kp * q0
    # tanh(Y0) = ratio; near |ratio| = 1 use cosh(Y0)^2 = amp / (|s0| (1 + q0^2)) instead,
    # in logarithms so that an s0 of any size (even subnormal) gives a finite Y0
    if abs(ratio) < 0.5:
        y0 = math.atanh(ratio)
    else:
        half_log = 0.5 * (math.log(amp) - math.log(abs(s0)) - math.log1p(q0 * q0))
        acosh = half_log + math.log1p(math.sqrt(-math.expm1(-2.0 * max(half_log, 0.0))))
        y0 = math.copysign(acosh, ratio)
    qc = kp * math.tanh(y0) if s0 > 0 else math.tanh(y0) / kp  # the closed form's own q(0)
    return {"kp": kp, "mu": root / (2.0 * sd), "root": root, "Y0": y0, "atan_q0": math.atan(q0),
            "log_cosh0": 2.0 * _log_cosh(y0) + math.log1p(qc * qc)}  # fmt: skip


def exact_trajectory(sleigh: Sleigh, initial, t_span, *, t_eval=None, events=()):
    """``simulate(..., method="exact")``: the closed form sampled like a numerical solution."""
    if events:
        raise ValueError("events are not available with method='exact'; use a scipy method")
    sol = exact_solution(sleigh, initial)
    t0, t1 = t_span
    ts = np.linspace(t0, t1, 1001) if t_eval is None else np.asarray(t_eval, dtype=float)
    rows = sol.evaluate(ts - t0)

    def dense(t):
        return sol.evaluate(np.asarray(t, dtype=float) - t0)

    return Trajectory(
        t=ts, omega=rows[0], v1=rows[1], theta=rows[2], x=rows[3], y=rows[4], sleigh=sleigh,
        system="reduced", method="exact", stats={"kind": sol.kind, "regime": sol.regime.value},
        dense=dense,
    )  # fmt: skip
