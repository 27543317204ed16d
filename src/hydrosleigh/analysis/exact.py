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

import numpy as np

from hydrosleigh.analysis.energies import Regime, regime, state_energy
from hydrosleigh.dynamics.reduced import equilibrium_function
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["ExactSolution", "LevelFrame", "exact_solution", "exact_trajectory"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)


class LevelFrame:
    """The energy-orthonormal frame ``(u, w)`` of a level ``H = h`` and its constants."""

    def __init__(self, sleigh: Sleigh, h: float) -> None:
        J, M, L1, L2, Z, a = sleigh.reduced_args
        D, E = sleigh.D, sleigh.E
        self.a, self.D, self.sqrt_d = a, D, math.sqrt(D)
        self.radius = math.sqrt(2.0 * h)
        if E > 0.0:
            m = math.sqrt(E / D)
            self.u = np.array([M * L1 + L2 * Z, L2 * L1 + J * Z]) / (D * m)
            self.w = np.array([-Z, L1]) / (self.sqrt_d * m)
        else:  # no line of equilibria: any energy-orthonormal, positively oriented pair
            self.u = np.array([1.0 / math.sqrt(J), 0.0])
            self.w = np.array([L2, J]) / math.sqrt(J * D)
        self.c = self.radius * math.sqrt(E / D)
        self.ic = sleigh.restricted_tensor()

    def point(self, cos_psi, sin_psi):
        """``(omega, v1)`` at the angle ``psi`` on the level."""
        r = self.radius
        return (
            r * (cos_psi * self.u[0] + sin_psi * self.w[0]),
            r * (cos_psi * self.u[1] + sin_psi * self.w[1]),
        )

    def angle(self, omega: float, v1: float) -> float:
        """The angle ``psi`` in ``(-pi, pi]`` of a point of the level."""
        xi = self.ic @ np.array([omega, v1])
        return math.atan2(self.w @ xi, self.u @ xi)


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

    # ---- the angle on the level ----------------------------------------------------------
    def _phase(self, t):
        """``(cos psi, sin psi, psi - psi0, log|s|)`` at times ``t`` (exact, no cancellation)."""
        t = np.asarray(t, dtype=float)
        f, a, c = self.frame, self.frame.a, self.frame.c
        sd = f.sqrt_d
        if self.kind in ("rest", "equilibrium", "uniform"):
            z = np.zeros_like(t)
            return math.cos(self.psi0) + z, math.sin(self.psi0) + z, z, np.log(abs(self.s0)) + z
        if self.regime is Regime.SUBCRITICAL:  # tan(psi/2) = sigma k tan X, X = X0 + nu t
            sig = math.copysign(1.0, a)
            gap = 2.0 * self.sleigh.E * (self.sleigh.h0 - self.h) / self.sleigh.D  # a^2 - c^2
            root = math.sqrt(gap) if math.isfinite(gap) else abs(a)
            k = (abs(a) + sig * c) / root  # sqrt((a + c)/(a - c))
            nu = root / (2.0 * sd)
            x0 = math.atan2(sig * math.sin(self.psi0 / 2), k * math.cos(self.psi0 / 2))
            X = x0 + nu * t
            cx, sx = np.cos(X), np.sin(X)
            den = cx * cx + k * k * sx * sx
            cos_psi = (cx * cx - k * k * sx * sx) / den
            sin_psi = 2.0 * sig * k * sx * cx / den

            def g(cx, sx, den):
                return np.arctan((k - 1.0) * sx * cx / (cx * cx + k * sx * sx))

            g0 = g(math.cos(x0), math.sin(x0), None)
            dpsi = 2.0 * sig * (nu * t + g(cx, sx, den) - g0)
            log_s = math.log(abs(a + c)) - np.log(den)
            return cos_psi, sin_psi, dpsi, log_s
        if self.regime is Regime.CRITICAL:  # chi = psi - psi*, cot(chi/2) = w0 - a t / sqrt(D)
            sig = math.copysign(1.0, a)
            chi0 = (self.psi0 - (math.pi if sig > 0 else 0.0)) % (2.0 * math.pi)
            w = 1.0 / math.tan(chi0 / 2.0) - a * t / sd
            cos_chi = (w * w - 1.0) / (w * w + 1.0)
            sin_chi = 2.0 * w / (w * w + 1.0)
            chi = np.pi - 2.0 * np.arctan(w)
            log_s = math.log(2.0 * abs(a)) - np.log1p(w * w)
            return -sig * cos_chi, -sig * sin_chi, chi - chi0, log_s
        # supercritical: tanh branch (s > 0) in tan(psi/2), the other in cot(psi/2)
        gap = 2.0 * self.sleigh.E * (self.h - self.sleigh.h0) / self.sleigh.D  # c^2 - a^2
        root = math.sqrt(gap)
        kp = (c + a) / root  # sqrt((c + a)/(c - a))
        mu = root / (2.0 * sd)
        if self.branch > 0:
            Y = math.atanh(max(-1.0, min(1.0, math.tan(self.psi0 / 2) / kp))) + mu * t
            q = kp * np.tanh(Y)  # tan(psi/2)
            cos_psi, sin_psi = (1.0 - q * q) / (1.0 + q * q), 2.0 * q / (1.0 + q * q)
            psi = 2.0 * np.arctan(q)
            log_s = math.log(c + a) - 2.0 * _log_cosh(Y) - np.log1p(q * q)
            return cos_psi, sin_psi, psi - self.psi0, log_s
        psi0 = self.psi0 % (2.0 * math.pi)
        Y = math.atanh(max(-1.0, min(1.0, kp / math.tan(psi0 / 2)))) + mu * t
        q = np.tanh(Y) / kp  # cot(psi/2)
        cos_psi, sin_psi = (q * q - 1.0) / (q * q + 1.0), 2.0 * q / (q * q + 1.0)
        psi = np.pi - 2.0 * np.arctan(q)
        log_s = math.log(c - a) - 2.0 * _log_cosh(Y) - np.log1p(q * q)
        return cos_psi, sin_psi, psi - psi0, log_s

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
        log_s0 = math.log(abs(self.s0))
        return (
            self.theta0
            + (P / s.E) * (self.frame.sqrt_d * dpsi - s.rho_alpha * t)
            + (s.Z * s.D / s.E) * (log_s - log_s0)
        )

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
    n = max(1, math.ceil((hi - lo) / width))
    grid = np.unique(np.concatenate([np.linspace(lo, hi, n + 1), ts, [t0]]))
    mid, half = 0.5 * (grid[1:] + grid[:-1]), 0.5 * (grid[1:] - grid[:-1])
    nodes = mid[:, None] + half[:, None] * _GL_X[None, :]
    panel = (fn(nodes.ravel()).reshape(nodes.shape) @ _GL_W) * half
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
    from hydrosleigh.integrate.simulate import _as_state

    st = _as_state(initial)
    if st.v2 != 0.0:
        raise ValueError(f"the reduced system needs v2 = 0, got v2={st.v2}")
    h = state_energy(sleigh, st.omega, st.v1)
    J, M, L1, L2, Z, a = sleigh.reduced_args
    s0 = float(equilibrium_function(st.omega, st.v1, L1, Z, a))
    frame = LevelFrame(sleigh, h)
    kind_regime = regime(sleigh, h)
    if h == 0.0:
        kind = "rest"
    elif sleigh.E == 0.0:
        kind = "uniform" if a == 0.0 else "harmonic"
    elif s0 == 0.0:
        kind = "equilibrium"
    else:
        kind = {
            Regime.SUBCRITICAL: "periodic",
            Regime.CRITICAL: "homoclinic",
            Regime.SUPERCRITICAL: "heteroclinic",
        }[kind_regime]
    return ExactSolution(
        sleigh=sleigh, omega0=st.omega, v10=st.v1, theta0=st.theta, x0=st.x, y0=st.y, h=h,
        regime=kind_regime, kind=kind, branch=int(np.sign(s0)), frame=frame,
        psi0=frame.angle(st.omega, st.v1) if h > 0 else 0.0, s0=s0,
    )  # fmt: skip


def exact_trajectory(sleigh: Sleigh, initial, t_span, *, t_eval=None, events=()):
    """``simulate(..., method="exact")``: the closed form sampled like a numerical solution."""
    from hydrosleigh.integrate.trajectory import Trajectory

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
