"""Poincare sections of a circular hull with the fin and one vortex (docs/vortices.md).

Run ``python docs/vortex_sections.py [--quick]``: writes ``docs/images/vortex-sections.png``
and prints, for each orbit, its energy drift and how many section points it gave. The unit
circle has its centre of mass at its centre and the fin at ``(0.5, 0)`` along the x-axis
(density 1, rho = 1, kappa = 0), the vortex has strength 6. On each energy level the orbits
start at rest in rotation (``omega = 0``), the vortex at ``(r, 0.2)`` in the body frame, ``v1``
from the energy; the section is the vortex crossing the fin's line ahead of the centre
(``Im zeta = 0 < Re zeta``, either way), where ``(|zeta|, omega)`` is drawn. The right-hand
side is the library's (:func:`hydrosleigh.dynamics._vortex_kernels.rhs`), integrated by
scipy's DOP853 at rtol 1e-11 with the section as an event. ``--foppl`` prints instead the
largest real part of the spectrum of Foppl's equilibria (``foppl_spectrum``) with the fin at
the centre, behind and ahead of it, and without the fin. ``--lyapunov [--jobs N]`` prints
the largest Lyapunov exponent (``lyapunov``, over ``T_MAP``) and its ``verdict`` for the fin
at ``FINS``, the levels ``LEVELS`` and the starts ``RADII`` (the vortex at ``(R, 0.2)`` from
the centre), and for half the strength on a quarter of one level, and draws the estimates
against ``T`` in ``docs/images/vortex-lyapunov.png``.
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
from hydrosleigh.dynamics.lyapunov import largest_lyapunov
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse

BODY = Body.from_mass(Ellipse(1.0, 1.0), density=1.0, contact=(0.5, 0.0))
SLEIGH = Sleigh.from_body(BODY)
GAMMA = 6.0
ESCAPE = 20.0  # an orbit whose vortex goes beyond |zeta| = 20 has escaped: it stops there


def start(r: float, energy: float, contact=BODY.contact, gamma: float = GAMMA):
    """The solver's state with the vortex of strength ``gamma`` at ``(r, 0.2)`` in the fin
    frame, ``omega = 0``, ``v1 > 0`` on the level ``energy`` (``None`` if the level is below
    the vortex's energy there), for the fin at ``contact`` (shape frame, along the x-axis),
    and the compiled terms' parameters."""
    body = Body.from_mass(BODY.shape, density=1.0, contact=contact)
    sleigh = Sleigh.from_body(body)
    v = PointVortices.around(body, [[r, 0.2]], [gamma])
    args = v.arguments(sleigh, True)
    zeta = v.circle_plane((0.0, 0.0, 0.0))
    y = np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [zeta[0].real, zeta[0].imag]])
    kinetic = energy - invariants(y[:, None], *args)[0, 0]
    if kinetic <= 0.0:
        return None, args
    y[:3] = sleigh.tensor @ np.array([0.0, math.sqrt(2.0 * kinetic / sleigh.tensor[1, 1]), 0.0])
    return y, args


REDUCED = (0, 1, 2, 6, 7)  # the impulses and the vortex's zeta: the pose is left out
FINS = (0.0, 0.25, 0.5, 0.75)  # the map's fin positions (0: the integrable control)
LEVELS = (-0.8, -0.6, -0.4, -0.25, -0.1)  # the map's energies for GAMMA = 6
RADII = (1.3, 1.6, 1.9)  # the map's starts: the vortex at (R, 0.2) from the circle's centre
T_MAP = 10000.0  # the length of the map's orbits


def lyapunov(r: float, energy: float, t_final: float, contact=BODY.contact,
             gamma: float = GAMMA) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """The running estimate of the largest Lyapunov exponent of the reduced motion from
    :func:`start` (:func:`~hydrosleigh.dynamics.lyapunov.largest_lyapunov`: neighbours at
    ``1e-8`` and ``1e-6`` renormalised every 10 time units): ``(times, estimates)``."""
    y, args = start(r, energy, contact, gamma)
    return largest_lyapunov(rhs, y, args, t_final, coordinates=REDUCED)


def verdict(times: np.ndarray, estimates: np.ndarray) -> tuple[str, np.ndarray]:
    """The orbit's kind and its exponent over the last half ``[T/2, T]`` (one per
    separation). A regular orbit's gap grows like a power of ``t``: by a factor of about 2
    (``log`` growth 0.7) over the last half. ``"chaotic"``: it grew by more than ``e^10``
    there for every separation; ``"regular"``: by less for every one, ``"transient"`` if
    moreover it had grown by more than ``e^30`` over the first half (chaos that ended on a
    regular orbit, as an attractor allows; the fin at the centre gives at most ``e^13``);
    else ``"undecided"``."""
    half = times.size // 2 - 1
    first = estimates[:, half] * times[half]
    late = (estimates[:, -1] * times[-1] - first) / (times[-1] - times[half])
    grew = late * (times[-1] - times[half]) > 10.0
    if np.all(grew):
        return "chaotic", late
    if np.any(grew):
        return "undecided", late
    return ("transient" if np.all(first > 30.0) else "regular"), late


def _cell(job: tuple) -> tuple:
    """One orbit of the map: ``(job, times, estimates, verdict, late exponent)``."""
    d, energy, radius, gamma, t_final = job
    times, est = lyapunov(radius - d, energy, t_final, (d, 0.0), gamma)
    return (job, times, est, *verdict(times, est))


def lyapunov_map(t_final: float, jobs: int = 1) -> None:
    """Print the exponent over the fins ``FINS``, levels ``LEVELS`` and starts ``RADII``
    (and the same orbits at ``GAMMA / 2`` on a quarter of the level, which the scaling makes
    half as large) and draw the estimates against ``T`` in ``vortex-lyapunov.png``."""
    import multiprocessing

    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    grid = [(d, e, r, GAMMA, t_final) for d in FINS for e in LEVELS for r in RADII]
    grid += [(0.5, e / 4.0, r, GAMMA / 2.0, 2.0 * t_final) for e in LEVELS[1:2] for r in RADII]
    with multiprocessing.Pool(jobs) as pool:
        results = pool.map(_cell, grid)
    fig = Figure(figsize=(11.0, 4.5), layout="constrained")
    axes = fig.subplots(1, len(FINS), sharey=True)
    colours = {"chaotic": "C3", "regular": "C0", "transient": "C1", "undecided": "C2"}
    for (d, energy, radius, gamma, _), times, est, fate, late in results:
        tenth = times.size // 10 - 1
        print(f"fin {d:g}, Gamma {gamma:g}, E {energy:g}, R {radius:g}: {fate}, "
              f"{' / '.join(f'{v:.4f}' for v in est[:, tenth])} at T = {times[tenth]:g}, "
              f"{' / '.join(f'{v:.4f}' for v in est[:, -1])} at T = {times[-1]:g}, "
              f"{' / '.join(f'{v:.4f}' for v in late)} over the last half")  # fmt: skip
        if gamma == GAMMA:
            ax = axes[FINS.index(d)]
            ax.loglog(times, np.abs(est[0]), color=colours[fate], lw=0.8)
    for fate, colour in colours.items():
        axes[-1].plot([], [], color=colour, label=fate)
    axes[-1].plot([], [], "k--", lw=0.8, label="log(T) / T")
    axes[-1].legend(loc="lower left", fontsize=8)
    for ax, d in zip(axes, FINS, strict=True):
        t = np.geomspace(t_final / 100.0, t_final)
        ax.loglog(t, np.log(t) / t, "k--", lw=0.8)
        ax.set_title(f"fin at ({d:g}, 0)" + (" (centre)" if d == 0 else ""))
        ax.set_xlabel("T")
    axes[0].set_ylabel("largest Lyapunov exponent, estimate over [0, T]")
    out = Path(__file__).resolve().parent / "images" / "vortex-lyapunov.png"
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")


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
    parser.add_argument("--lyapunov", action="store_true", help="the exponent's map")
    parser.add_argument("--jobs", type=int, default=1, help="processes for --lyapunov")
    options = parser.parse_args()
    quick = options.quick
    if options.lyapunov:
        lyapunov_map(2000.0 if quick else T_MAP, options.jobs)
        return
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
