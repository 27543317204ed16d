"""Poincare sections of a circular hull with the fin and one vortex (docs/vortices.md).

Run ``python docs/vortex_sections.py [--quick]``: writes ``docs/images/vortex-sections.png``
and prints, for each orbit, its energy drift and how many section points it gave. The unit
circle has its centre of mass at its centre and the fin at ``(0.5, 0)`` along the x-axis
(density 1, rho = 1, kappa = 0), the vortex has strength 6. On each energy level the orbits
start at rest in rotation (``omega = 0``), the vortex at ``(r, 0.2)`` in the body frame, ``v1``
from the energy; the section is the vortex crossing the fin's line ahead of the centre
(``Im zeta = 0 < Re zeta``, either way), where ``(|zeta|, omega)`` is drawn. ``lyapunov`` is
the largest Lyapunov exponent of an orbit over a finite time. The right-hand side is the
library's (:func:`hydrosleigh.dynamics._vortex_kernels.rhs`), integrated by scipy's DOP853
at rtol 1e-11 with the section as an event. ``--foppl`` prints instead the largest real part
of the spectrum of Foppl's equilibria (``foppl_spectrum``) with the fin at the centre, behind
and ahead of it, and without the fin.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

from hydrosleigh import Sleigh
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.dynamics._vortex_kernels import invariants, rhs
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse

BODY = Body.from_mass(Ellipse(1.0, 1.0), density=1.0, contact=(0.5, 0.0))
SLEIGH = Sleigh.from_body(BODY)
GAMMA = 6.0
ESCAPE = 20.0  # an orbit whose vortex goes beyond |zeta| = 20 has escaped: it stops there


def start(r: float, energy: float):
    """The solver's state with the vortex at ``(r, 0.2)``, ``omega = 0``, ``v1 > 0`` on the
    level ``energy`` (``None`` if the level is below the vortex's energy there) and the
    compiled terms' parameters."""
    v = PointVortices.around(BODY, [[r, 0.2]], [GAMMA])
    args = v.arguments(SLEIGH, True)
    zeta = v.circle_plane((0.0, 0.0, 0.0))
    y = np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [zeta[0].real, zeta[0].imag]])
    kinetic = energy - invariants(y[:, None], *args)[0, 0]
    if kinetic <= 0.0:
        return None, args
    y[:3] = SLEIGH.tensor @ np.array([0.0, math.sqrt(2.0 * kinetic / SLEIGH.tensor[1, 1]), 0.0])
    return y, args


def lyapunov(r: float, energy: float, t_final: float, step: float = 10.0) -> float:
    """The largest Lyapunov exponent of the reduced motion (impulses and the vortex's
    ``zeta``; the pose is left out) by Benettin's renormalisation of a neighbour at ``1e-8``
    every ``step``."""
    y, args = start(r, energy)
    reduced = np.r_[0:3, 6:8]
    other = y.copy()
    other[6] += 1e-8
    total = 0.0
    for k in range(int(t_final / step)):
        span = (k * step, (k + 1) * step)
        y, other = (solve_ivp(rhs, span, u, method="DOP853", rtol=1e-11, atol=1e-13,
                              args=args).y[:, -1] for u in (y, other))  # fmt: skip
        gap = other[reduced] - y[reduced]
        size = float(np.linalg.norm(gap))
        total += math.log(size / 1e-8)
        other = y.copy()
        other[reduced] += gap * (1e-8 / size)
    return total / (int(t_final / step) * step)


def orbit(r: float, energy: float, t_final: float):
    """Section points ``(arg zeta, |zeta|)`` of the orbit from the vortex at ``(r, 0.2)``,
    ``omega = 0`` and ``v1 > 0`` on the level ``energy``; ``None`` if the level is not reached
    there. Also the orbit's relative energy drift."""
    y, args = start(r, energy)
    if y is None:
        return None, None, 0.0
    iinv = args[0]

    def section(t, y, *_):  # the vortex crosses the fin's line (kept: ahead of the centre)
        return y[7]

    def escaped(t, y, *_):
        return math.hypot(y[6], y[7]) - ESCAPE

    escaped.terminal = True
    sol = solve_ivp(rhs, (0.0, t_final), y, method="DOP853", rtol=1e-11, atol=1e-13,
                    args=args, events=(section, escaped))  # fmt: skip
    points = sol.y_events[0]
    points = points[points[:, 6] > 0] if points.size else np.empty((0, y.size))
    omega = points[:, :3] @ iinv[0]
    e = invariants(np.ascontiguousarray(sol.y), *args)[0]
    drift = float(np.abs(e - e[0]).max() / abs(e[0]))
    return np.column_stack([points[:, 6], omega]), drift, sol.t[-1]


def foppl_spectrum(contact, r: float, fin: bool = True, speed: float = 1.0) -> np.ndarray:
    """Eigenvalues of the reduced vector field (``omega, v1`` [``, v2``], the vortices'
    ``zeta``) at Foppl's pair ``r^2 - 1 = 2 r y`` behind the unit circle (density 2) moving
    at ``-speed`` along the fin, the fin at ``contact`` (shape frame), by central differences."""
    body = Body.from_mass(Ellipse(1.0, 1.0), density=2.0, contact=contact)
    sleigh = Sleigh.from_body(body)
    y = (r * r - 1.0) / (2.0 * r)
    x, gamma = math.sqrt(r * r - y * y) - contact[0], -4.0 * math.pi * speed * y * (1 - r**-4)
    v = PointVortices.around(body, [[x, y], [x, -y]], [gamma, -gamma])
    args = v.arguments(sleigh, fin)
    zeta = v.circle_plane((0.0, 0.0, 0.0))
    moving = 2 if fin else 3

    def field(u):
        xi = np.r_[u[:moving], 0.0][:3]
        dy = rhs(0.0, np.concatenate([sleigh.tensor @ xi, [0.0, 0.0, 0.0], u[moving:]]), *args)
        return np.concatenate([(args[0] @ dy[:3])[:moving], dy[6:]])

    base = np.concatenate([[0.0, -speed, 0.0][:moving],
                           np.column_stack([zeta.real, zeta.imag]).ravel()])  # fmt: skip
    h = 1e-6
    jac = np.column_stack([(field(base + h * e) - field(base - h * e)) / (2 * h)
                           for e in np.eye(base.size)])  # fmt: skip
    return np.linalg.eigvals(jac)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short orbits (smoke run)")
    parser.add_argument("--foppl", action="store_true", help="the Foppl equilibria's spectra")
    options = parser.parse_args()
    quick = options.quick
    if options.foppl:
        for r in (1.3, 2.0, 4.0):
            cases = {"no fin": ((0.0, 0.0), False), "fin at the centre": ((0.0, 0.0), True),
                     "fin behind (0.5, 0)": ((0.5, 0.0), True),
                     "fin ahead (-0.5, 0)": ((-0.5, 0.0), True)}  # fmt: skip
            for name, (contact, fin) in cases.items():
                ev = foppl_spectrum(contact, r, fin)
                print(f"r = {r:g}, {name}: largest real part {ev.real.max():.4f}")
        return
    t_final = 200.0 if quick else 10000.0
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    levels = (-0.6, -0.2)
    fig = Figure(figsize=(11.0, 4.5), layout="constrained")
    axes = fig.subplots(1, len(levels))
    for ax, energy in zip(axes, levels, strict=True):
        for i, r in enumerate(np.linspace(1.25, 1.9, 4 if quick else 10)):
            points, drift, end = orbit(float(r), energy, t_final)
            if points is None:
                continue
            fate = "bound" if end == t_final else f"escaped at t = {end:.0f}"
            print(f"E = {energy:g}, r = {r:.3f}: {len(points)} section points, {fate}, "
                  f"energy drift {drift:.1e}")  # fmt: skip
            ax.plot(points[:, 0], points[:, 1], ".", ms=1.5, color=f"C{i % 10}")
        ax.set_xlabel(r"$|\zeta|$ of the vortex on the fin's line")
        ax.set_ylabel(r"$\omega$")
        ax.set_title(f"E = {energy:g}")
    out = Path(__file__).resolve().parent / "images" / "vortex-sections.png"
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
