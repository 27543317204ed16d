"""Pareto fronts of speed against power across hulls (docs/swimming.md, "Across hulls").

Run ``python docs/hull_fronts.py`` from the repository root: writes
``docs/images/hull-fronts.png`` and prints a table per hull. The hulls have one area (that
of the NACA 0012 of chord 1) and density 1, so one mass; each has its fin at 90% of its
length from the nose, on its axis, in a fluid with ``rho = 1`` and circulation
``kappa = 0.05``; the rotor (``J_r = 0.002``, bearing friction ``c_rotor = 1e-4``) and the
drag (``c_omega = 0.02``, ``c_v = 0.1``) are those of the NACA case of docs/swimming.md.
Each hull's sine gaits are swept on a grid of ``amplitude x frequency`` (``gait_sweep``);
at the power budget ``POWER`` the best gait (the cheapest transport, which at a fixed
power is the fastest) is found by ``gait_at_power`` at each frequency, the frequency by
``minimize_scalar`` from the sweep's best row.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import minimize_scalar

from hydrosleigh import Sleigh
from hydrosleigh.analysis.swimming import gait_at_power, gait_sweep, pareto_front
from hydrosleigh.dynamics import Actuation, Drag
from hydrosleigh.flow import PotentialFlow
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse, JoukowskiFoil, KarmanTrefftzFoil, Naca4

OUT = Path(__file__).resolve().parent / "images" / "hull-fronts.png"
FIN = 0.9  # the fin's distance from the nose, a fraction of the length
POWER = 0.01  # the power budget
GAIT = Actuation(rotor_inertia=0.002, law="sine", amplitude=1.0, frequency=1.0)
DRAG = Drag(c_omega=0.02, c_v=0.1, c_rotor=1e-4)
AMPLITUDES = np.geomspace(0.01, 2.0, 40)
FREQUENCIES = np.geomspace(0.2, 50.0, 40)
AREA = Naca4("0012", chord=1.0).area
HULLS = {  # name: the shape of a given scale
    "ellipse 4:1": lambda s: Ellipse(s, s / 4.0),
    "NACA 0012": lambda s: Naca4("0012", chord=s),
    "NACA 0024": lambda s: Naca4("0024", chord=s),
    "Joukowski": lambda s: JoukowskiFoil(-0.1 * s, scale=s),
    "Karman-Trefftz": lambda s: KarmanTrefftzFoil(-0.1 * s, scale=s, trailing_edge_angle=0.3),
}


def hull(make):
    """The sleigh of the shape ``make`` scaled to the area ``AREA``, its shape and length."""
    shape = make(math.sqrt(AREA / make(1.0).area))
    x = shape.outline(2048).real
    nose, tail = x.min(), x.max()
    body = Body.uniform(shape, density=1.0, contact=(nose + FIN * (tail - nose), 0.0))
    sleigh = Sleigh.from_body(body, rho=1.0, kappa=0.05, flow=PotentialFlow(shape, tol=1e-7))
    return sleigh, shape, tail - nose


def best_at_power(sleigh: Sleigh, sweep: dict):
    """The limit cycle of the fastest gait of mean power ``POWER``: the sweep's fastest row
    there (the power grows with the amplitude), then the frequency between its neighbours."""
    speeds = [
        np.interp(math.log(POWER), np.log(p), s) if p[0] <= POWER <= p[-1] else -1.0
        for p, s in zip(sweep["mean_power"], sweep["mean_speed"], strict=True)
    ]
    i = int(np.argmax(speeds))
    low, high = FREQUENCIES[max(i - 1, 0)], FREQUENCIES[min(i + 1, FREQUENCIES.size - 1)]

    def at(f):
        gait = dataclasses.replace(GAIT, frequency=float(f))
        return gait_at_power(sleigh, gait, DRAG, POWER, amplitude_max=8.0, rtol=1e-10, atol=1e-12)

    best = minimize_scalar(
        lambda f: -at(f).mean_speed, bounds=(low, high), method="bounded", options={"xatol": 1e-3}
    )
    return at(best.x)


def main() -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5), width_ratios=(2.2, 1))
    print(f"area {AREA:.5f}, power budget {POWER:g}")
    print(
        f"{'hull':15} {'length':>6} {'J':>7} {'L1':>8} {'amplitude':>9} {'frequency':>9} "
        f"{'speed':>7} {'cost':>7} {'turning':>8}"
    )
    for k, name in enumerate(HULLS):
        make = HULLS[name]
        start = time.perf_counter()
        sleigh, shape, length = hull(make)
        sweep = gait_sweep(sleigh, GAIT, DRAG, amplitude=AMPLITUDES, frequency=FREQUENCIES)
        speed, power = sweep["mean_speed"].ravel(), sweep["mean_power"].ravel()
        front = pareto_front(speed, power)
        (line,) = ax.plot(power[front], speed[front], label=name)
        c = best_at_power(sleigh, sweep)
        ax.plot(c.mean_power, c.mean_speed, "o", color=line.get_color())
        outline = shape.outline(400)
        outline -= outline.real.min() + 0.15j * k  # the nose at x = 0, one below the other
        bx.plot(outline.real, outline.imag, color=line.get_color())
        bx.plot(FIN * length, -0.15 * k, "|", color=line.get_color(), ms=12)
        print(
            f"{name:15} {length:6.3f} {sleigh.J:7.4f} {sleigh.L1:8.4f} "
            f"{c.actuation.amplitude:9.3f} {c.actuation.frequency:9.3f} "
            f"{c.mean_speed:7.4f} {c.cost_of_transport:7.4f} {c.mean_turning_rate:8.4f}"
            f"   ({time.perf_counter() - start:.0f} s)"
        )
    ax.axvline(POWER, color="0.7", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("mean power")
    ax.set_ylabel("mean speed")
    ax.set_title("Pareto fronts (dots: the best gait at the power budget)")
    ax.legend()
    bx.set_aspect("equal")
    bx.set_title("the hulls (equal area) and their fins")
    bx.set_yticks([])
    fig.tight_layout()
    tmp = OUT.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    tmp.replace(OUT)


if __name__ == "__main__":
    main()
