"""Vortex shedding from a sharp trailing edge: discrete vortices released at a fixed interval,
each of the strength that makes the flow at the edge finite (the Kutta condition), the body's
circulation changed by minus that strength (the total circulation conserved), the body's
impulses changed so that the total impulse is conserved (with the fin, up to the fin's
impulsive lateral force). A run is a sequence of :func:`~hydrosleigh.simulate` segments with
one more vortex each. The model and the measurements are in ``docs/vortices.md``.
"""

from __future__ import annotations

import cmath
import dataclasses
import itertools
import math
from dataclasses import dataclass

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.vortices import PointVortices

__all__ = ["Shedding", "edge_preimage", "edge_velocity", "shed"]


@dataclass(frozen=True)
class Shedding:
    """The result of :func:`shed`: ``segments`` (one :class:`~hydrosleigh.integrate.Trajectory`
    per interval, with ``1, 2, ...`` more vortices than the start), the released
    ``strengths``, the body's circulation ``kappa`` after each release, and
    ``kutta_residual``: ``|W'(sigma_te)|`` after each release relative to the rigid motion's
    ``|c| |v1 + i v2| + |c|^2 |omega|``, ``kutta_before`` the same just before it (what one
    interval lets grow), and the final ``vortices``."""

    segments: list
    strengths: np.ndarray
    kappa: np.ndarray
    kutta_residual: np.ndarray
    kutta_before: np.ndarray
    vortices: PointVortices

    def trajectory(self):
        """The segments as one :class:`~hydrosleigh.integrate.Trajectory` on strictly
        increasing ``t``: each segment but the last without its final sample (the state just
        before a release; the next segment starts at that time with the state just after).
        ``vortex_x``, ``vortex_y`` have a row per vortex of the end, ``NaN`` before its
        release; ``extra["circulation"]`` is ``kappa + sum Gamma``; ``events["release"]``
        the release times; ``sleigh`` the first segment's; the solver counts are summed; the
        dense output is each segment's on its interval (at a release, the state after it)."""
        from hydrosleigh.integrate import Trajectory

        segs = self.segments
        cut = [slice(None, -1)] * (len(segs) - 1) + [slice(None)]
        n = segs[-1].extra["vortex_x"].shape[0]
        gam = np.asarray(self.vortices.strengths)

        def joined(get) -> np.ndarray | None:
            parts = [get(s) for s in segs]
            return None if parts[0] is None else np.concatenate(
                [p[..., c] for p, c in zip(parts, cut, strict=True)], axis=-1)  # fmt: skip

        def padded(s, name: str) -> np.ndarray:
            rows = s.extra[name]
            return np.vstack([rows, np.full((n - rows.shape[0], rows.shape[1]), np.nan)])

        extra = {name: joined(lambda s, k=name: s.extra[k]) for name in segs[0].extra
                 if segs[0].extra[name].ndim == 1}  # fmt: skip
        extra["circulation"] = joined(lambda s: np.full(
            s.t.size, s.sleigh.kappa + gam[:s.extra["vortex_x"].shape[0]].sum()))  # fmt: skip
        extra |= {k: joined(lambda s, k=k: padded(s, k)) for k in ("vortex_x", "vortex_y")}
        stats = dict(segs[-1].stats)
        for key in ("nfev", "njev", "nlu"):
            stats[key] = sum(int(s.stats[key]) for s in segs)
        stats["notes"] = tuple(sorted({note for s in segs for note in s.stats["notes"]}))
        events = {k: np.concatenate([s.events[k] for s in segs]) for k in segs[0].events}
        events["release"] = np.array([s.t[-1] for s in segs[:-1]])
        starts = np.array([s.t[0] for s in segs[1:]])

        def dense(t):
            times = np.atleast_1d(t)
            which = np.searchsorted(starts, times, side="right")
            rows = np.empty((5, times.size))
            for j in np.unique(which):
                rows[:, which == j] = segs[j].dense(times[which == j])
            return rows if np.ndim(t) else rows[:, 0]

        fields = ("t", "omega", "v1", "theta", "x", "y", "v2", "fin_force")
        return Trajectory(**{f: joined(lambda s, f=f: getattr(s, f)) for f in fields},
                          sleigh=segs[0].sleigh, system=segs[0].system, method=segs[0].method,
                          stats=stats, events=events, extra=extra,
                          dense=None if segs[0].dense is None else dense)  # fmt: skip


def edge_preimage(vortices: PointVortices, samples: int = 1 << 14) -> complex:
    """``sigma_te``, ``|sigma_te| = 1``: the point of the circle where the map's ``|F'|`` is
    least (the trailing edge's preimage, where ``F' = 0``): ``F'`` at ``samples`` equispaced
    points by one FFT (the coefficients folded onto them), refined by golden section."""
    coefficients = np.asarray(vortices.boundary.coefficients)
    n = np.arange(coefficients.size)
    slope = coefficients * (1 - n)  # F'(sigma) = sum_n slope_n sigma^-n
    folded = np.bincount(n % samples, slope.real, samples) + 1j * np.bincount(
        n % samples, slope.imag, samples)  # fmt: skip
    k = int(np.argmin(np.abs(np.fft.fft(folded))))  # F' at exp(2 pi i k / samples)
    phi = 2.0 * math.pi * k / samples
    lo, hi = phi - 2.0 * math.pi / samples, phi + 2.0 * math.pi / samples
    g = (math.sqrt(5.0) - 1.0) / 2.0

    def size(p: float) -> float:
        return float(abs(np.sum(slope * np.exp(-1j * p * n))))

    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    size_a, size_b = size(a), size(b)
    for _ in range(60):  # each step keeps one of the two inner points
        if size_a < size_b:
            hi, b, size_b = b, a, size_a
            a = hi - g * (hi - lo)
            size_a = size(a)
        else:
            lo, a, size_a = a, b, size_b
            b = lo + g * (hi - lo)
            size_b = size(b)
    return cmath.exp(0.5j * (lo + hi))


def edge_velocity(sigma: complex, xi, kappa: float, vortices: PointVortices,
                  zeta: np.ndarray, strengths=None) -> complex:  # fmt: skip
    """``W'(sigma)``: the derivative in the circle plane of the body frame's complex
    potential of the body's motion ``xi = (omega, v1, v2)``, its circulation ``kappa`` and
    vortices at ``zeta`` of ``strengths`` (default ``vortices.strengths``) around the map of
    ``vortices`` (``docs/vortices.md``, The flow)."""
    b = np.asarray(vortices.boundary.coefficients)
    h = np.asarray(vortices._h)
    omega, vel = float(xi[0]), complex(xi[1], xi[2])
    n = np.arange(max(b.size, h.size + 2))
    powers = np.exp(-cmath.log(sigma) * n)  # sigma^-n (4 times faster than **)
    f1 = np.sum(b * (1 - n[: b.size]) * powers[: b.size])
    s1 = -np.sum(n[1 : h.size + 1] * h * powers[2 : h.size + 2])
    gam = np.asarray(vortices.strengths if strengths is None else strengths, dtype=float)
    total = kappa + gam.sum()
    pairs = np.sum(gam * (1.0 / (sigma - zeta) - 1.0 / (sigma - 1.0 / np.conj(zeta))))
    return complex(vel * np.conj(b[0]) / sigma**2 + np.conj(vel) * (f1 - b[0])
                   - 1j * omega * s1 + (total / sigma + pairs) / (2j * math.pi))  # fmt: skip


def _impulse_parts(vortices: PointVortices, zeta: complex, rho: float) -> tuple[float, complex]:
    """``(k, p)`` per unit strength that a vortex at ``zeta`` born from the body's own
    circulation adds to the fluid's impulses (its ``k_k, p_k`` less the change of ``k_kappa,
    p_kappa``)."""
    b = np.asarray(vortices.boundary.coefficients)
    c, a0 = b[0], b[1]
    z = complex(vortices.boundary(zeta))
    s = complex(np.sum(np.asarray(vortices._h) * zeta ** (-np.arange(1.0, vortices._h.size + 1))))
    k = -0.5 * rho * (abs(z) ** 2 - 2.0 * s.real) + 0.5 * rho * float(np.sum(np.abs(b) ** 2))
    p = -1j * rho * (a0 + c * (zeta - 1.0 / np.conj(zeta))) + 1j * rho * a0
    return k, p


def shed(sleigh, state, t_span, vortices: PointVortices, interval: float, *,
         system: str = "constrained", offset: float = 0.1, samples: int = 11,
         **options) -> Shedding:  # fmt: skip
    """Simulate with a vortex released from the trailing edge every ``interval``.

    Parameters
    ----------
    sleigh, state, t_span
        As for :func:`~hydrosleigh.simulate`; the sleigh's ``kappa`` is the body's circulation
        at the start.
    vortices
        The free vortices at the start (:meth:`PointVortices.around`, possibly none); its map
        must have a sharp edge (``F'`` vanishing on the circle).
    interval
        Time between releases (the first at ``t_span[0] + interval``).
    system
        ``"constrained"`` (the fin) or ``"chaplygin-lamb"`` (the free body).
    offset
        Where a vortex is born: at ``sigma_te (1 + offset)`` in the circle plane.
    samples
        Samples per segment (``t_eval``).
    options
        Passed to :func:`~hydrosleigh.simulate` (``rtol``, ``atol``, ...).
    """
    from hydrosleigh import State, simulate

    if not isinstance(vortices, PointVortices):
        raise TypeError(f"vortices must be PointVortices, got {type(vortices).__name__}")
    if system not in ("constrained", "chaplygin-lamb"):
        raise ValueError(f"system must be 'constrained' or 'chaplygin-lamb', got {system!r}")
    interval = check.positive("interval", interval)
    offset = check.positive("offset", offset)
    t0, t1 = (check.real("t_span", t) for t in t_span)
    if not t1 > t0:
        raise ValueError(f"t_span must run forward, t_span[1] > t_span[0], got {t_span!r}")
    sigma = edge_preimage(vortices)
    scale = abs(vortices.boundary.coefficients[0])
    if abs(vortices.boundary.derivative(sigma)) > 1e-3 * scale:
        raise ValueError(
            "vortices: shedding needs a body with a sharp trailing edge "
            "(JoukowskiFoil, KarmanTrefftzFoil, Naca4); this map's |F'| is at "
            f"least {abs(vortices.boundary.derivative(sigma)):.3g} on the circle"
        )
    fin = system == "constrained"
    Iinv = np.linalg.inv(sleigh.tensor)
    born = sigma * (1.0 + offset)
    born_z = complex(vortices.boundary(born))  # in the fin frame
    unit_k, unit_p = _impulse_parts(vortices, born, sleigh.rho)
    unit = np.array([-unit_k, -unit_p.real, -unit_p.imag])  # d mu / d Gamma
    if fin:
        unit[2] -= (Iinv[2] @ unit) / Iinv[2, 2]  # the fin's impulse keeps v2 = 0
    segments, strengths, kappas, residuals, before = [], [], [], [], []
    t, zeta = t0, vortices.circle_plane(state.pose)
    slack = 1e-12 * max(1.0, abs(t0), abs(t1))  # a release this close to t1 is none
    for k in itertools.count(1):
        stop = t0 + k * interval  # not a sum of intervals: its rounding would add a release
        stop = t1 if stop > t1 - slack else stop
        tr = simulate(sleigh, state, (t, stop), system=system, vortices=vortices,
                      t_eval=np.linspace(t, stop, samples), **options)  # fmt: skip
        segments.append(tr)
        if tr.t[-1] < stop or stop >= t1:
            break
        pose = (float(tr.theta[-1]), float(tr.x[-1]), float(tr.y[-1]))
        xi = np.array([tr.omega[-1], tr.v1[-1], tr.v2[-1]])
        mu = sleigh.tensor @ xi
        now = np.column_stack([tr.extra["vortex_x"][:, -1], tr.extra["vortex_y"][:, -1]])
        vortices = dataclasses.replace(vortices, positions=now)
        zeta = vortices.circle_plane(pose, seeds=zeta)
        kappa = float(sleigh.kappa)
        size = abs(scale * complex(xi[1], xi[2])) + scale**2 * abs(xi[0])
        before.append(abs(edge_velocity(sigma, xi, kappa, vortices, zeta)) / size)
        f0, f1 = (1j * sigma * edge_velocity(
            sigma, Iinv @ (mu + g * unit), kappa - g, vortices, np.r_[zeta, born],
            np.r_[vortices.strengths, g]) for g in (0.0, 1.0))  # fmt: skip  # real on the circle
        gamma = -f0.real / (f1.real - f0.real)
        mu = mu + gamma * unit
        xi = Iinv @ mu
        kappa -= gamma
        turn = cmath.exp(1j * pose[0])
        at = complex(pose[1], pose[2]) + turn * born_z
        vortices = PointVortices(
            vortices.boundary,
            np.r_[vortices.positions, [[at.real, at.imag]]],
            np.r_[vortices.strengths, gamma],
            vortices.min_distance,
        )
        zeta = np.r_[zeta, born]
        after = edge_velocity(sigma, xi, kappa, vortices, zeta)
        alpha_beta = complex(sleigh.alpha, sleigh.beta) + gamma * complex(
            vortices.boundary.coefficients[1]
        )  # alpha + i beta = -kappa a0
        sleigh = dataclasses.replace(sleigh, kappa=kappa, alpha=alpha_beta.real,
                                     beta=alpha_beta.imag)  # fmt: skip
        state = State(xi[0], xi[1], *pose, v2=0.0 if fin else xi[2])
        strengths.append(gamma)
        kappas.append(kappa)
        residuals.append(abs(after) / size)
        t = stop
    return Shedding(segments, np.array(strengths), np.array(kappas), np.array(residuals),
                    np.array(before), vortices)  # fmt: skip
