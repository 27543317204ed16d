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

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from hydrosleigh.analysis.energies import CRITICAL_RTOL, Regime, regime, state_energy
from hydrosleigh.analysis.level import LevelFrame
from hydrosleigh.integrate.state import as_state
from hydrosleigh.integrate.trajectory import Trajectory
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["ExactSolution", "exact_solution", "exact_trajectory"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)
ON_LINE_RTOL = 16 * np.finfo(float).eps
"""A state with ``|s| <= ON_LINE_RTOL * (|L1 omega| + |Z v1| + |rho alpha|)`` is on ``ell``."""
MAX_PANELS = 50_000_000
"""Largest number of Gauss-Legendre panels one quadrature may use."""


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
    def _phase(self, t):
        """``(cos psi, sin psi, psi - psi0, log|s|)`` at times ``t`` (exact, no cancellation)."""
        t = np.asarray(t, dtype=float)
        k = self.consts
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(t)
            return math.cos(self.psi0) + z, math.sin(self.psi0) + z, z, np.log(abs(self.s0)) + z
        if self.regime is Regime.SUBCRITICAL:  # tan(psi/2) = sig k tan X, X = X0 + nu t
            sig, kk, X = k["sig"], k["k"], k["X0"] + k["nu"] * t
            cx, sx = (-np.sin(X), np.cos(X)) if k["shift"] else (np.cos(X), np.sin(X))
            den = cx * cx + kk * kk * sx * sx
            cos_psi = (cx * cx - kk * kk * sx * sx) / den
            sin_psi = 2.0 * sig * kk * sx * cx / den
            g = np.arctan((kk - 1.0) * sx * cx / (cx * cx + kk * sx * sx))
            dpsi = 2.0 * sig * (k["nu"] * t + g - k["g0"])
            return cos_psi, sin_psi, dpsi, k["log_ac"] - np.log(den)
        if self.regime is Regime.CRITICAL:  # chi = psi - psi*, cot(chi/2) = w0 - a t / sqrt(D)
            sig = k["sig"]
            w = k["w0"] - self.frame.a * t / self.frame.sqrt_d
            cos_chi = (w * w - 1.0) / (w * w + 1.0)
            sin_chi = 2.0 * w / (w * w + 1.0)
            dpsi = 2.0 * (np.arctan(k["w0"]) - np.arctan(w))
            return -sig * cos_chi, -sig * sin_chi, dpsi, k["log_2a"] - np.log1p(w * w)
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
        return cos_psi, sin_psi, dpsi, k["log_amp"] - 2.0 * _log_cosh(Y) - np.log1p(q * q)

    @property
    def period(self) -> float | None:
        """Period ``pi / nu`` of the reduced motion (``h < h0``, E:Period); else ``None``."""
        return math.pi / self.consts["nu"] if "nu" in self.consts else None

    @property
    def delta_theta(self) -> float | None:
        """Heading increment over one period (E:Deltaphi, corrected); else ``None``."""
        if self.period is None:
            return None
        s = self.sleigh
        if s.E == 0.0:
            return 0.0
        sig = math.copysign(1.0, s.rho_alpha)
        P = s.M * s.L1 + s.L2 * s.Z
        return (P / s.E) * (2.0 * math.pi * sig * self.frame.sqrt_d - s.rho_alpha * self.period)

    def transition(self, t):
        """``Y0 + mu t``: the heteroclinic's progress, from ``-inf`` (repeller) to ``+inf``."""
        return self.consts["Y0"] + self.consts["mu"] * np.asarray(t, dtype=float)

    # ---- public evaluation -----------------------------------------------------------------
    def velocities(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``(omega(t), v1(t))``."""
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(np.asarray(t, dtype=float))
            return self.omega0 + z, self.v10 + z
        cos_psi, sin_psi, _, _ = self._phase(t)
        om, v = self.frame.point(cos_psi, sin_psi)
        return np.asarray(om), np.asarray(v)

    def heading(self, t) -> np.ndarray:
        """``theta(t)``, continuous, from the exact primitive of ``omega``."""
        t = np.asarray(t, dtype=float)
        s = self.sleigh
        if self.kind in ("rest", "equilibrium", "uniform"):
            return self.theta0 + self.omega0 * t
        cos_psi, sin_psi, dpsi, log_s = self._phase(t)
        if s.E == 0.0:  # harmonic: psi = psi0 + a t / sqrt(D)
            f = self.frame
            scale = f.radius * f.sqrt_d / f.a
            return self.theta0 + scale * (
                f.u[0] * (sin_psi - math.sin(self.psi0)) - f.w[0] * (cos_psi - math.cos(self.psi0))
            )
        P = s.M * s.L1 + s.L2 * s.Z
        log_s0 = float(self._phase(np.zeros(1))[3][0])  # the closed form's own s(0)
        # rounding error of the primitive, whose coefficients grow like 1/E near Z = L1 = 0:
        # past 1e-12 rad, integrate omega instead (Gauss-Legendre, rounding-level accurate)
        eps = np.finfo(float).eps
        bound = eps * (2 * np.pi * abs(P) * self.frame.sqrt_d + abs(s.Z) * s.D * (1 + abs(log_s0)))
        if bound > 1e-12 * s.E:
            theta = integrate_along(self, 0.0, t.ravel(), self._omega).real
            return self.theta0 + theta.reshape(t.shape)
        return (
            self.theta0
            + (P / s.E) * (self.frame.sqrt_d * dpsi - s.rho_alpha * t)
            + (s.Z * s.D / s.E) * (log_s - log_s0)
        )

    def _omega(self, t):
        return self.velocities(t)[0].astype(complex)

    def rates(self) -> float:
        """An upper bound of the angular rates present (for choosing quadrature panels)."""
        f = self.frame
        om_max = f.radius * math.sqrt(self.sleigh.M / self.sleigh.D)
        return max(om_max, (abs(f.a) + f.c) / f.sqrt_d, abs(self.omega0), 1e-300)

    def contact_point(self, t) -> tuple[np.ndarray, np.ndarray]:
        """``(x(t), y(t))`` by Gauss-Legendre quadrature of ``v1 exp(i theta)``.

        Panels are at most a sixteenth of the shortest time scale long, so the error is at
        rounding level for any span.
        """
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        z = self.x0 + 1j * self.y0 + integrate_along(self, 0.0, flat)
        return z.real.reshape(t.shape), z.imag.reshape(t.shape)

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

    Gauss-Legendre on panels no longer than ``pi / (8 * rate)`` (12 nodes each).
    """
    fn = sol.integrand if fn is None else fn
    ts = np.asarray(ts, dtype=float)
    if ts.size == 0:
        return np.zeros(0, dtype=complex)
    width = math.pi / (8.0 * sol.rates())
    lo, hi = min(t0, ts.min()), max(t0, ts.max())
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"the quadrature span [{lo}, {hi}] must be finite")
    n = max(1, math.ceil((hi - lo) / width))
    if n > MAX_PANELS:
        raise ValueError(
            f"the span [{lo}, {hi}] needs {n} quadrature panels (limit {MAX_PANELS}): "
            "shorten it or use a scipy method"
        )
    grid = np.unique(np.concatenate([np.linspace(lo, hi, n + 1), ts, [t0]]))
    panel = np.empty(grid.size - 1, dtype=complex)
    for start in range(0, grid.size - 1, 1 << 16):  # bounded memory
        g = grid[start : start + (1 << 16) + 1]
        mid, half = 0.5 * (g[1:] + g[:-1]), 0.5 * (g[1:] - g[:-1])
        nodes = mid[:, None] + half[:, None] * _GL_X[None, :]
        values = fn(nodes.ravel()).reshape(nodes.shape)
        panel[start : start + half.size] = (values * _GL_W).sum(axis=1) * half  # no BLAS
    cum = np.concatenate([[0.0], np.cumsum(panel)])
    at = cum[np.searchsorted(grid, ts)]
    return at - cum[np.searchsorted(grid, t0)]


def _log_cosh(y):
    y = np.abs(y)
    return y + np.log1p(np.exp(-2.0 * y)) - math.log(2.0)


def exact_solution(sleigh: Sleigh, initial) -> ExactSolution:
    """The closed-form solution through ``initial`` (a State or ``(omega, v1, theta, x, y)``).

    Covers every case: ``h = 0`` (rest), a point on ``ell`` (relative equilibrium),
    ``alpha = 0``, ``Z = 0``, ``L1 = 0``, ``Z = L1 = 0`` (harmonic), and the three regimes.
    """
    st = as_state(initial)
    if st.v2 != 0.0:
        raise ValueError(f"the reduced system needs v2 = 0, got v2={st.v2}")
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
        g0 = math.atan((k - 1.0) * sx * cx / (cx * cx + k * sx * sx))
        return {"sig": sig, "k": k, "nu": root / (2.0 * sd), "X0": x0, "shift": shift,
                "g0": g0, "log_ac": math.log(big if sig > 0 else small)}  # fmt: skip
    if reg is Regime.CRITICAL:
        chi0 = (psi0 - (math.pi if sig > 0 else 0.0)) % (2.0 * math.pi)
        w0 = 1.0 / math.tan(chi0 / 2.0)
        if abs(w0) > 2.0:  # near the double equilibrium: from s0 = 2a / (1 + w0^2), exact
            w0 = math.copysign(math.sqrt(max(2.0 * a / s0 - 1.0, 0.0)), w0)
        return {"sig": sig, "w0": w0, "log_2a": math.log(2.0 * abs(a))}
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
    return {"kp": kp, "mu": root / (2.0 * sd), "Y0": y0, "atan_q0": math.atan(q0),
            "log_amp": math.log(amp)}  # fmt: skip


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
