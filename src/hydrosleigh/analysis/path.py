"""The contact point along an exact solution, in work that does not grow with time.

``z(t) = x + i y`` is the integral of ``v1 exp(i theta)`` (E:Reconstruction_Equations_2D).
Every orbit of the reduced system has at most one fast passage per period (or per orbit),
where the state turns round the energy ellipse; away from it the state creeps towards the
double equilibrium (or its ghost, just below ``h0``) or towards the limit equilibria, while
the heading keeps winding. :class:`ContactPath` splits the time axis accordingly:

* **Gauss-Legendre cells** around the passage ``t_p``: the first cell ``|t - t_p| <= 8/rate``
  has uniform panels ``pi / (8 rate)`` long; beyond it the cells grow geometrically (ratio
  ``sqrt 2``, so each lies farther from the passage's complex singularities than it is long)
  and get one panel per ``pi/8`` of change of the heading or of the angle ``psi``.
* **Guiding-centre windows** (:mod:`hydrosleigh.analysis.guiding`) where the series
  converges: ``z = G - i exp(i theta) S_n`` with ``G`` constant. A window starts where the
  bound ``int |omega rho^(n)| dt`` of the drift of ``G`` over the rest of the window falls
  below ``TOLERANCE`` times the orbit's length scale; ``n`` (up to
  :data:`~hydrosleigh.analysis.guiding.ORDER`) is chosen to make the quadrature cheapest.
* **The monodromy** for periodic orbits: ``z(t + T) - z(T) = exp(i Delta theta)
  (z(t) - z(0))``, so one period is computed and any other time costs one evaluation.

The quadrature integrates ``v1 (exp(i (theta - theta0)) - 1)`` and adds the closed form of
``int v1 dt`` (:meth:`~hydrosleigh.analysis.exact.ExactSolution.drift`), which keeps the
relative precision of the shift over one period at small energies, where it is ``O(h)``
while ``v1`` is ``O(sqrt h)``.

Before any quadrature the panels are counted; above :data:`MAX_PANELS` a ``ValueError`` is
raised.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from hydrosleigh.analysis.guiding import ORDER, rho_derivatives, series_sum

__all__ = [
    "MAX_PANELS",
    "TOLERANCE",
    "ContactPath",
    "check_work",
    "cumulative",
    "integrate_uniform",
]

GL_NODES, GL_WEIGHTS = np.polynomial.legendre.leggauss(12)
MAX_PANELS = 2_000_000
"""Work budget: the most 12-node Gauss-Legendre panels one evaluation may use (~2 us each).

Set ``hydrosleigh.analysis.path.MAX_PANELS`` to a larger value to allow more work.
"""
TOLERANCE = 2.0**-56
"""Bound on the drift of a window's guiding centre, relative to the orbit's length scale."""
PASSAGE_SPAN = 8.0
"""Half-width of the first cell around the passage, in units of ``1 / rate``."""
_CELL_RATIO = math.sqrt(2.0)
_TERMS = (1, 2, 3, 4, 6, 8, 12, 16, 20, ORDER)


def _node_integrals() -> np.ndarray:
    """``C[i, j] = int_{-1}^{x_i} l_j``: integrals of the Lagrange basis of the nodes."""
    x, w = GL_NODES, GL_WEIGHTS
    k = np.arange(x.size)
    coef = (k[:, None] + 0.5) * np.polynomial.legendre.legvander(x, x.size - 1).T * w[None, :]
    prim = np.stack(
        [np.polynomial.legendre.legval(x, np.polynomial.legendre.legint(np.eye(x.size)[j], lbnd=-1))
         for j in range(x.size)], axis=1,
    )  # fmt: skip
    return prim @ coef


_NODE_INTEGRALS = _node_integrals()


def check_work(panels: int, what: str) -> None:
    """Refuse a quadrature that needs more than :data:`MAX_PANELS` panels."""
    if panels > MAX_PANELS:
        raise ValueError(
            f"{what} needs {panels} Gauss-Legendre panels, more than the work budget "
            f"hydrosleigh.analysis.path.MAX_PANELS = {MAX_PANELS}; raise it to allow the "
            "work, shorten the span, or use a scipy method"
        )


def cumulative(fn, edges: np.ndarray, origin: int = 0) -> np.ndarray:
    """``int_{edges[origin]}^{edges[i]} fn`` for every ``i`` (12-node Gauss-Legendre per
    panel), summed outwards from ``edges[origin]`` so that rounding grows with the distance
    travelled from there, not from ``edges[0]``."""
    panel = np.empty(edges.size - 1, dtype=complex)
    for start in range(0, edges.size - 1, 1 << 15):  # bounded memory
        g = edges[start : start + (1 << 15) + 1]
        mid, half = 0.5 * (g[1:] + g[:-1]), 0.5 * (g[1:] - g[:-1])
        values = fn((mid[:, None] + half[:, None] * GL_NODES).ravel()).reshape(half.size, -1)
        panel[start : start + half.size] = (values * GL_WEIGHTS).sum(axis=1) * half  # no BLAS
    after = np.cumsum(panel[origin:])
    before = -np.cumsum(panel[:origin][::-1])[::-1]
    return np.concatenate([before, [0.0], after])


def integrate_uniform(fn, rate: float, t0: float, ts: np.ndarray) -> np.ndarray:
    """``int_{t0}^{t} fn`` for every ``t`` in ``ts``, on uniform panels ``pi / (8 rate)`` long."""
    ts = np.asarray(ts, dtype=float)
    if ts.size == 0:
        return np.zeros(0, dtype=complex)
    lo, hi = min(t0, ts.min()), max(t0, ts.max())
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"the quadrature span [{lo}, {hi}] must be finite")
    n = max(1, math.ceil((hi - lo) * 8.0 * rate / math.pi))
    check_work(n + ts.size, f"the quadrature over [{lo:.6g}, {hi:.6g}]")
    grid = np.unique(np.concatenate([np.linspace(lo, hi, n + 1), ts, [t0]]))
    return cumulative(fn, grid, int(np.searchsorted(grid, t0)))[np.searchsorted(grid, ts)]


def _partial(fn, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """``int_{starts}^{ends} fn`` for short intervals (one panel each)."""
    half = 0.5 * (ends - starts)
    if half.size == 0:
        return np.zeros(0, dtype=complex)
    values = fn((starts[:, None] + half[:, None] * (GL_NODES + 1.0)).ravel())
    return (values.reshape(half.size, -1) * GL_WEIGHTS).sum(axis=1) * half


def _wrap(x):
    """``x`` reduced to ``[-pi, pi)``."""
    return (np.asarray(x) + np.pi) % (2.0 * np.pi) - np.pi


@dataclass
class _Window:
    """A stretch where ``zeta = centre - i exp(i phi) S_n``: a tail (``+1`` beyond the last
    edge, ``-1`` before the first) or the middle of a period (``0``)."""

    n: int
    centre: complex = 0j


class ContactPath:
    """The unit-pose path ``zeta(t) = int_0^t v1 exp(i (theta - theta0))`` of an exact
    solution, and ``z = z0 + exp(i theta0) zeta``; call it with an array of times.

    See the module docstring for the method. Attributes set for orbits with a passage:
    ``passage`` (time of the fast passage), ``edges`` (the panels of the quadrature region),
    ``windows`` (a dict: ``+1``/``-1`` for the tails, ``0`` for the middle of a period).
    """

    def __init__(self, sol) -> None:
        self.sol = sol
        self.z0 = complex(sol.x0, sol.y0)
        self.rot0 = cmath.exp(1j * sol.theta0)
        self.windows: dict[int, _Window] = {}
        self.edges = None  # no quadrature region (closed forms, or quadrature from t = 0)
        if sol.kind in ("rest", "equilibrium", "uniform"):
            return
        sleigh = sol.sleigh
        self.rate = sol.rates()
        self.with_drift = sol.primitive_is_accurate
        self.scale = sol.frame.radius * math.sqrt(sleigh.J / sleigh.D) / self.rate  # v1max/rate
        self.span0 = PASSAGE_SPAN / self.rate
        k = sol.consts
        if sol.period is not None:
            self.passage = -k["X0"] / k["nu"]
            self._build_periodic()
        else:
            a, sd = sol.frame.a, sol.frame.sqrt_d
            self.passage = k["w0"] * sd / a if "w0" in k else -k["Y0"] / k["mu"]
            if self.with_drift:  # else built by limit_centres: the work grows with the tails
                self._build_aperiodic()

    # ---- evaluation ------------------------------------------------------------------------
    def __call__(self, t) -> np.ndarray:
        """``z(t)`` for an array of times."""
        t = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t)):
            raise ValueError("the times must be finite")
        return self.z0 + self.rot0 * self.zeta(t)

    def zeta(self, t: np.ndarray) -> np.ndarray:
        """``zeta(t)`` (unit initial pose)."""
        sol = self.sol
        t = np.asarray(t, dtype=float)
        if sol.kind == "rest":
            return np.zeros(t.shape, dtype=complex)
        if sol.kind in ("equilibrium", "uniform"):  # v1 int_0^t exp(i omega s) ds
            x = 0.5 * sol.omega0 * t
            return sol.v10 * t * np.sinc(x / np.pi) * np.exp(1j * x)
        if sol.period is not None:
            return self._zeta_periodic(t)
        if self.edges is None:  # no accurate heading in closed form: quadrature from t = 0
            return integrate_uniform(self._fn, self.rate, 0.0, t)
        return self._zeta_aperiodic(t)

    def _fn(self, t):
        """The quadrature's integrand: ``v1 (exp(i phi) - 1)`` (or ``v1 exp(i phi)``)."""
        m = self.sol.motion(t)
        v, phi = m.v1, m.turn
        if self.with_drift:
            return v * (-2.0 * np.sin(0.5 * phi) ** 2 + 1j * np.sin(phi))
        return v * np.exp(1j * phi)

    def _drift(self, t):
        return self.sol.drift(t) if self.with_drift else 0.0

    def _zeta_region(self, t: np.ndarray) -> np.ndarray:
        """``zeta`` on the quadrature region ``[edges[0], edges[-1]]``."""
        i = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, self.edges.size - 2)
        start = self.edges[i]
        return self._drift(t) + self.cum[i] + _partial(self._fn, start, t) + self.offset

    def _zeta_window(self, t: np.ndarray, window: _Window, turns: float = 0.0) -> np.ndarray:
        """``centre - i exp(i (phi(t) + turns)) S_n(t)``."""
        m = self.sol.motion(t)
        derivs = rho_derivatives(self.sol.sleigh, m.omega, m.v1, m.s, window.n)
        return window.centre - 1j * np.exp(1j * (m.turn + turns)) * series_sum(derivs, window.n)

    def _series(self, t, n: int) -> np.ndarray:
        """``S_n(t)``."""
        m = self.sol.motion(t)
        return series_sum(rho_derivatives(self.sol.sleigh, m.omega, m.v1, m.s, n), n)

    def _centre_at(self, t: float, zeta: complex, n: int) -> complex:
        """``G_n = zeta + i exp(i phi) S_n`` at the time ``t`` where ``zeta(t)`` is known."""
        tt = np.array([t])
        return zeta + 1j * complex(np.exp(1j * self.sol.turn(tt))[0] * self._series(tt, n)[0])

    # ---- cells, panels and windows ---------------------------------------------------------
    def _grid(self, end: float) -> np.ndarray:
        """``0, span0, span0 sqrt2, ...`` up to ``end`` (included)."""
        if end <= self.span0:
            return np.array([0.0, end])
        count = math.ceil(math.log(end / self.span0) / math.log(_CELL_RATIO))
        g = self.span0 * _CELL_RATIO ** np.arange(count)
        return np.concatenate([[0.0], g[g < end], [end]])

    def _panel_counts(self, times: np.ndarray) -> np.ndarray:
        """Panels for each cell between consecutive ``times`` (monotone, starting at t_p)."""
        sol = self.sol
        mid = 0.5 * (times[1:] + times[:-1])
        phi, phi_mid = np.split(sol.turn(np.concatenate([times, mid])), [times.size])
        dpsi = sol._phase(times).dpsi
        change = np.abs(phi_mid - phi[:-1]) + np.abs(phi[1:] - phi_mid) + np.abs(np.diff(dpsi))
        with np.errstate(invalid="ignore"):  # cells far out on a tail may be never used
            counts = np.clip(np.nan_to_num(np.ceil(change / (np.pi / 8.0)), nan=2.0**40), 1, 2**40)
        counts = counts.astype(np.int64)
        counts[0] = max(counts[0], math.ceil(abs(times[1] - times[0]) * self.rate * 8 / np.pi))
        return counts

    @staticmethod
    def _edges(times: np.ndarray, counts: np.ndarray) -> np.ndarray:
        """Panel edges: each cell of ``times`` cut into ``counts`` equal panels."""
        cell = np.repeat(np.arange(counts.size), counts)
        within = np.arange(cell.size) - np.repeat(np.cumsum(counts) - counts, counts)
        frac = within / counts[cell]
        return np.concatenate([times[cell] + frac * (times[cell + 1] - times[cell]), times[-1:]])

    def _drift_bounds(self, times: np.ndarray, taus: np.ndarray, tail: bool):
        """For every number of terms ``n``: bound on ``int |omega rho^(n)| dt`` from each
        grid point outwards, and the length scale there. Non-finite where unusable."""
        m = self.sol.motion(times)
        derivs = np.abs(rho_derivatives(self.sol.sleigh, m.omega, m.v1, m.s))
        with np.errstate(invalid="ignore", over="ignore"):  # inf at omega = 0
            f = np.abs(m.omega) * derivs  # (ORDER + 1, grid)
            cell = np.empty((f.shape[0], taus.size - 1))
            cell[:, 0] = 0.5 * (f[:, 0] + f[:, 1]) * taus[1]
            logs = np.log(taus[2:] / taus[1:-1])
            cell[:, 1:] = 0.5 * (f[:, 1:-1] * taus[1:-1] + f[:, 2:] * taus[2:]) * logs
            beyond = f[:, -1] * taus[-1] if tail else np.zeros(f.shape[0])
            suffix = np.cumsum(cell[:, ::-1], axis=1)[:, ::-1] + beyond[:, None]
            bounds = np.concatenate([suffix, beyond[:, None]], axis=1)
            bounds[~np.isfinite(bounds)] = np.inf
        scale = np.maximum(self.scale, derivs[0])
        return bounds, scale

    def _resolved_bounds(self, times: np.ndarray, taus: np.ndarray):
        """:meth:`_drift_bounds` over one period's half. Where half a period is within one
        span of the passage the grid is its two ends; a bound that is 0 there (the integrand
        vanishing at both ends, e.g. for ``Z = 0``) is summed again over 9 points."""
        bounds, scale = self._drift_bounds(times, taus, False)
        if taus.size > 2 or np.all(bounds[:, 0] > 0.0):
            return bounds, scale
        fine = np.linspace(0.0, taus[-1], 9)
        resolved = self._drift_bounds(times[0] + (times[-1] - times[0]) * fine / taus[-1], fine,
                                      False)[0][:, [0, -1]]  # fmt: skip
        return np.where(bounds == 0.0, resolved, bounds), scale

    def _window_start(self, bounds, scale, counts, share: float):
        """``{n: (j, panels before j)}``: the first grid point from which the window holds."""
        out = {}
        for n in _TERMS:
            ok = np.isfinite(scale) & (bounds[n] <= share * TOLERANCE * scale)
            bad = np.nonzero(~ok)[0]
            j = 0 if bad.size == 0 else int(bad[-1]) + 1
            if j < ok.size:
                out[n] = (j, int(counts[:j].sum()))
        return out

    def _build_periodic(self) -> None:
        sol, T = self.sol, self.sol.period
        if self.with_drift:
            times, counts, n = self._periodic_cells()
        else:  # the heading is a quadrature from t = 0: one cell of uniform panels
            times, counts, n = (
                np.array([0.0, T]),
                np.array([math.ceil(T * self.rate * 8 / np.pi)]),
                0,
            )
        lo, hi = times[0], times[-1]  # the period cell is [lo, lo + T)
        window = _Window(n) if n else None
        if window is None or lo <= 0.0 <= hi:
            self._quadrature(times, counts, 0.0, 0j)
        else:  # t = 0 lies in the window after the region, or before it (previous period)
            edge = lo if lo > 0.0 else hi
            known = _Window(n, self._centre_at(0.0, 0j, n))
            self._quadrature(times, counts, edge, self._zeta_window(np.array([edge]), known)[0])
        if window is not None:
            window.centre = self._centre_at(hi, self._zeta_region(np.array([hi]))[0], n)
            self.windows[0] = window
        self.z_lo = self._zeta_region(np.array([lo]))[0]
        if window is None:  # O(h) at small h: the closed form of int v1, plus O(h) quadrature
            drift = sol.period_drift if self.with_drift else 0.0
            self.shift = drift + (self.cum[-1] - self.cum[0])
        else:  # theta(lo + T) = theta(lo) + Delta theta, S_n(lo + T) = S_n(lo)
            res = sol.delta_theta_residue
            self.shift = self._zeta_window(np.array([lo]), window, turns=res)[0] - self.z_lo

    def _quadrature(self, times, counts, anchor: float, value: complex) -> None:
        """Panels over the cells and ``int fn`` from the edge at ``anchor`` (made an edge),
        where ``zeta = value``: measured from there, the sums stay as small as the path near
        the anchor even when it travels far over the region (a ghost with ``omega = 0``).
        The panels are counted against the budget first."""
        check_work(int(counts.sum()), "the contact point about the passage")  # before edges
        self.edges = np.unique(np.append(self._edges(times, counts), anchor))
        check_work(self.edges.size - 1, "the contact point about the passage")
        self.cum = cumulative(self._fn, self.edges, int(np.searchsorted(self.edges, anchor)))
        self.offset = 0.0
        self.offset = value - self._zeta_region(np.array([anchor]))[0]

    def _periodic_cells(self):
        """Cells about the passage over one period, and the window's number of terms (0 for
        none): the window about the slow part (the ghost, near ``h0``) that makes the
        quadrature cheapest, if any."""
        sol, tp = self.sol, self.passage
        taus = self._grid(0.5 * sol.period)
        fwd, bwd = tp + taus, tp - taus
        cf, cb = self._panel_counts(fwd), self._panel_counts(bwd)
        jf, jb, n = taus.size - 1, taus.size - 1, 0
        if sol.kind == "periodic":
            starts_f = self._window_start(*self._resolved_bounds(fwd, taus), cf, 0.5)
            starts_b = self._window_start(*self._resolved_bounds(bwd, taus), cb, 0.5)
            best = cf.sum() + cb.sum()
            for m in sorted(set(starts_f) & set(starts_b)):
                (ja, pa), (jz, pz) = starts_f[m], starts_b[m]
                if pa + pz < best and max(ja, jz) < taus.size - 1:
                    best, jf, jb, n = pa + pz, ja, jz, m
        times = np.concatenate([bwd[: jb + 1][::-1], fwd[1 : jf + 1]])
        return times, np.concatenate([cb[:jb][::-1], cf[:jf]]), n

    def _zeta_periodic(self, t: np.ndarray) -> np.ndarray:
        """Fold ``t`` onto the period cell: ``zeta(lo + nT + tau) = Delta sum_{j<n} e^{i j dth}
        + e^{i n dth} zeta(lo + tau) + (1 - e^{i n dth}) zeta(lo)``, with ``Delta`` the shift of
        the cell."""
        T, dth = self.sol.period, self.sol.delta_theta_residue
        lo, hi = self.edges[0], self.edges[-1]
        n = np.floor((t - lo) / T)
        tau = t - n * T
        if 0 not in self.windows:  # one cell covers the period: at huge t rounding can put
            tau = np.clip(tau, lo, hi)  # tau outside it, by a few ulp(t)
        local = np.empty(t.shape, dtype=complex)
        inside = tau <= hi
        local[inside] = self._zeta_region(tau[inside])
        if not np.all(inside):  # the window: heading and series from the nearer passage
            far = ~inside & (tau - self.passage > 0.5 * T)
            near = ~inside & ~far
            local[near] = self._zeta_window(tau[near], self.windows[0])
            local[far] = self._zeta_window(tau[far] - T, self.windows[0], turns=dth)
        half = 0.5 * dth
        if abs(math.sin(half)) < 1e-300:  # sum_{j<n} e^{i j dth} -> n
            geo = n
        else:
            geo = np.exp(1j * (n - 1) * half) * (np.sin(n * half) / math.sin(half))
        turned = np.exp(1j * n * dth)  # 1 - turned = -2i sin(n dth/2) exp(i n dth/2)
        return (
            self.shift * geo
            + turned * local
            - 2j * np.sin(n * half) * np.exp(1j * n * half) * self.z_lo
        )

    def _build_aperiodic(self) -> None:
        sol, tp = self.sol, self.passage
        eqs = sol.limits
        mu = sol.consts.get("mu")
        far = self.span0 * 2.0**80 if mu is None else max(self.span0, 80.0 / mu)
        reach = {1: 0.0, -1: 0.0}
        self.unresolved = set()  # tails whose limit circle has a centre but no window
        parts = {}
        for side, eq in ((1, eqs[0]), (-1, eqs[-1])):
            # a limit radius beyond scale / eps is a straight line to double precision
            if not abs(eq.radius) * np.finfo(float).eps < self.scale:
                continue
            taus = self._grid(far)
            times = tp + side * taus
            counts = self._panel_counts(times)
            starts = self._window_start(*self._drift_bounds(times, taus, True), counts, 1.0)
            if not starts:
                self.unresolved.add(side)
                continue
            n = min(starts, key=lambda m: (starts[m][1], m))
            j = starts[n][0]
            self.windows[side] = _Window(n)
            reach[side] = taus[j]
            parts[side] = (times[: j + 1], counts[:j])
        for side in (1, -1):  # a straight tail: cells out to t = 0 if it lies there
            if side not in parts:
                taus = self._grid(max(side * (0.0 - tp), 0.0))
                times = tp + side * taus
                parts[side] = (times, self._panel_counts(times))
                reach[side] = taus[-1]
        self.reach = reach
        times = np.concatenate([parts[-1][0][::-1], parts[1][0][1:]])
        counts = np.concatenate([parts[-1][1][::-1], parts[1][1]])
        lo, hi = times[0], times[-1]
        if lo <= 0.0 <= hi:
            self._quadrature(times, counts, 0.0, 0j)
        else:  # t = 0 lies in a tail window
            side = 1 if hi < 0.0 else -1
            edge = hi if side > 0 else lo
            window = self.windows[side]
            window.centre = self._centre_at(0.0, 0j, window.n)
            self._quadrature(times, counts, edge, self._zeta_window(np.array([edge]), window)[0])
        for side, edge in ((1, hi), (-1, lo)):
            window = self.windows.get(side)
            if window is not None:
                window.centre = self._centre_at(
                    edge, self._zeta_region(np.array([edge]))[0], window.n
                )

    def _zeta_aperiodic(self, t: np.ndarray) -> np.ndarray:
        lo, hi = self.edges[0], self.edges[-1]
        out = np.empty(t.shape, dtype=complex)
        inside = (t >= lo) & (t <= hi)
        out[inside] = self._zeta_region(t[inside])
        for side, beyond in ((1, t > hi), (-1, t < lo)):
            if not np.any(beyond):
                continue
            window = self.windows.get(side)
            if window is not None:
                out[beyond] = self._zeta_window(t[beyond], window)
            else:
                out[beyond] = self._zeta_straight_tail(t[beyond], side)
        return out

    def _zeta_straight_tail(self, t: np.ndarray, side: int) -> np.ndarray:
        """Beyond the region on a tail without a window: more geometric cells."""
        tp, edge = self.passage, self.edges[-1] if side > 0 else self.edges[0]
        taus = self._grid(float(np.max(side * (t - tp))))
        taus = np.concatenate([[self.reach[side]], taus[taus > self.reach[side]]])
        times = tp + side * taus
        counts = self._panel_counts(np.concatenate([[tp], times]))[1:]
        check_work(int(counts.sum()) + t.size, "the contact point on a straight tail")
        edges = self._edges(times, counts)
        if side < 0:
            edges = edges[::-1]
        cum = cumulative(self._fn, edges, 0 if side > 0 else edges.size - 1)  # from the edge
        base = self._zeta_region(np.array([edge]))[0] - self._drift(np.array([edge]))[0]
        i = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, edges.size - 2)
        return self._drift(t) + cum[i] + _partial(self._fn, edges[i], t) + base

    # ---- results -----------------------------------------------------------------------------
    def limit_centres(self) -> dict[int, complex | None]:
        """Centres of the limit circles (``+1``: ``t -> +inf``, ``-1``), pose included;
        ``None`` for a straight limit motion. Where the heading is a quadrature (no accurate
        primitive) the cells and windows of the tails are built here, on first use."""
        if self.edges is None:  # the heading is a quadrature: the tails' cells and windows now
            self._build_aperiodic()
        if self.unresolved:
            raise ArithmeticError("the guiding-centre series does not converge on a tail")
        out = dict.fromkeys((1, -1))
        for side, window in self.windows.items():
            out[side] = self.z0 + self.rot0 * window.centre
        return out

    @property
    def period_shift(self) -> complex:
        """``zeta(T) - zeta(0)``: the shift over one period from ``t = 0``."""
        return complex(self.zeta(np.array([self.sol.period]))[0])

    def distance_extrema(self, centre: complex) -> tuple[float, float]:
        """Smallest and largest ``|zeta(t) - centre|`` over all ``t`` of a periodic orbit.

        ``|zeta - Q|`` is periodic when ``Q`` is the fixed point of the monodromy, so one
        period cell suffices. Local extrema are bracketed on the quadrature nodes, then
        refined by safeguarded Newton steps on ``d |zeta - Q|^2 / dt = 2 Re(conj(zeta - Q)
        zeta')``; in the window the extremes of the envelope ``|G - Q| +- |S_n|`` locate the
        turns that reach the extremes.
        """
        window = self.windows.get(0)
        edges, half = self.edges, 0.5 * np.diff(self.edges)
        nodes = edges[:-1, None] + half[:, None] * (GL_NODES + 1.0)
        # zeta at the nodes, for bracketing only (interpolatory, degree 11); exact at the edges
        inner = self.cum[:-1, None] + half[:, None] * (self._fn(nodes) @ _NODE_INTEGRALS.T)
        zeta_nodes = inner + self._drift(nodes) + self.offset
        zeta_edges = self._zeta_region(edges)
        samples = np.append(np.column_stack([edges[:-1], nodes]).ravel(), edges[-1])
        zeta = np.append(np.column_stack([zeta_edges[:-1], zeta_nodes]).ravel(), zeta_edges[-1])
        slope = self._slope(samples, zeta, centre)
        flips = np.nonzero(np.sign(slope[:-1]) * np.sign(slope[1:]) < 0)[0]
        ends = (slope[flips], slope[flips + 1])
        found = [
            self._refine(samples[flips], samples[flips + 1], centre, slopes=ends),
            np.abs(zeta_edges - centre),
        ]
        if window is not None:
            found.append(self._window_extrema(window, centre))
        values = np.concatenate(found)
        return float(values.min()), float(values.max())

    def _slope(self, t, zeta, centre):
        """``Re(conj(zeta - Q) zeta')``: half the derivative of ``|zeta - Q|^2``."""
        m = self.sol.motion(t)
        return np.real(np.conj(zeta - centre) * m.v1 * np.exp(1j * m.turn))

    def _refine(self, a, b, centre: complex, steps: int = 100, slopes=None) -> np.ndarray:
        """``|zeta - Q|`` at the roots of the slope in the brackets ``[a, b]``: Newton steps,
        bisection when a step would leave the bracket, until every root is converged (or
        after ``steps``). With the ``slopes`` at both ends, start from the secant's root."""
        sol = self.sol
        J, L2, D = sol.sleigh.J, sol.sleigh.L2, sol.sleigh.D
        a, b = a.copy(), b.copy()
        if slopes is None:
            sign_a, t = np.sign(self._slope(a, self.zeta(a), centre)), 0.5 * (a + b)
        else:
            sign_a, t = np.sign(slopes[0]), a + (b - a) * slopes[0] / (slopes[0] - slopes[1])
        active = np.ones(t.size, dtype=bool)
        for _ in range(steps):
            if not np.any(active):
                break
            ta = t[active]
            zeta = self.zeta(ta)
            m = sol.motion(ta)
            om, v, rot = m.omega, m.v1, np.exp(1j * m.turn)
            vel, dist = v * rot, np.conj(zeta - centre)
            g = np.real(dist * vel)
            dv = m.s * (J * om - L2 * v) / D
            dg = np.abs(vel) ** 2 + np.real(dist * (dv + 1j * om * v) * rot)
            same = np.sign(g) == sign_a[active]
            lo, hi = np.where(same, ta, a[active]), np.where(same, b[active], ta)
            with np.errstate(divide="ignore", invalid="ignore"):
                newton = ta - g / dg
            tol = 4.0 * np.finfo(float).eps * np.maximum(np.abs(ta), 1.0 / self.rate)
            converged = np.abs(newton - ta) <= tol
            inside = (newton >= lo) & (newton <= hi)
            step = np.where(inside | converged, newton, 0.5 * (lo + hi))
            done = converged | (hi - lo <= tol) | (g == 0.0)
            a[active], b[active], t[active] = lo, hi, step
            active[np.flatnonzero(active)[done]] = False
        return np.abs(self.zeta(t) - centre)

    def _window_extrema(self, window: _Window, centre: complex) -> np.ndarray:
        """Candidates for the extrema of ``|zeta - Q|`` inside the window.

        There ``zeta - Q = g - i exp(i phi) S_n`` with ``g = G - Q`` constant, so over each
        turn the distance swings between ``| |g| - |S_n| |`` and ``|g| + |S_n|``. The turns that
        reach the extremes lie next to the extremes of ``|S_n|`` and to the crossings
        ``|S_n| = |g|``; those are located on a geometric grid and zoomed in on, then the
        turns about them are refined like the other extrema.
        """
        sol, T = self.sol, self.sol.period
        a, b = self.edges[-1], self.edges[0] + T
        g = window.centre - centre
        taus = self._grid(0.5 * (b - a))
        ts = np.unique(np.concatenate([a + taus, b - taus]))
        env = np.abs(self._series(ts, window.n))
        objectives = [(int(np.argmax(env)), lambda e: -e), (int(np.argmin(env)), lambda e: e)]
        cross = np.nonzero(np.sign(env[:-1] - abs(g)) * np.sign(env[1:] - abs(g)) < 0)[0]
        objectives += [(int(i), lambda e: np.abs(e - abs(g))) for i in cross]
        lo = np.array([ts[max(i - 1, 0)] for i, _ in objectives])
        hi = np.array([ts[min(i + 1, ts.size - 1)] for i, _ in objectives])
        frac = np.linspace(0.0, 1.0, 257)
        for _ in range(3):  # zoom in by 128 each time, all candidates at once
            grid = lo[:, None] + (hi - lo)[:, None] * frac
            env = np.abs(self._series(grid.ravel(), window.n)).reshape(grid.shape)
            k = np.array([np.argmin(f(e)) for (_, f), e in zip(objectives, env, strict=True)])
            rows = np.arange(k.size)
            lo, hi = grid[rows, np.maximum(k - 1, 0)], grid[rows, np.minimum(k + 1, 256)]
        t0 = grid[rows, k]
        om, _ = sol.velocities(t0)
        s0 = self._series(t0, window.n)
        beta = sol.turn(t0) + np.angle(-1j * s0) - (cmath.phase(g) if g != 0 else 0.0)
        turns = []
        for target in (0.0, np.pi):  # the nearest maximum and minimum of each turn
            base = t0 + _wrap(target - beta) / om
            turns += [base + 2.0 * np.pi * k / om for k in (-1, 0, 1)]
        tk = np.concatenate(turns)
        tk = tk[(tk > a) & (tk < b)]
        quarter = 0.5 * np.pi / np.abs(sol.velocities(tk)[0])
        # Newton from the predicted turn converges in a few steps; where |S_n| ~ 0 the turn
        # has no phase to speak of, and the distance is |g| to within |S_n| anyway
        found = self._refine(tk - quarter, tk + quarter, centre, steps=8)
        return np.concatenate([found, np.abs(self.zeta(t0) - centre)])
