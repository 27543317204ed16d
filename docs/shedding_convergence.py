"""Convergence of discrete-vortex shedding in the release interval (docs/vortices.md).

Run ``python docs/shedding_convergence.py [--t-final T] [--intervals 0.2 0.1 ...]
[--offset 0.1]``: the Joukowski foil of the docs (centre ``-0.1 + 0.05i``, density 1, the fin
at the shape's origin turned by pi, kappa = 0, no free vortex) from ``omega = 0.5``,
``v1 = 1`` sheds a vortex every ``interval`` (:func:`hydrosleigh.dynamics.shedding.shed`,
``rtol = 1e-10``); the script prints, just after the release at ``t = T``, ``v1``,
``omega``, the heading ``theta`` and the total shed circulation for each interval, the
observed order ``log2(|Q(h) - Q(h/2)| / |Q(h/2) - Q(h/4)|)`` of each halving, and
Richardson's value ``Q(h/2) + (Q(h/2) - Q(h)) / (2^p - 1)`` at the measured order ``p``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from hydrosleigh import Sleigh, State
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.dynamics.shedding import shed
from hydrosleigh.model import Body
from hydrosleigh.shapes import JoukowskiFoil

FOIL = Body.from_mass(JoukowskiFoil(complex(-0.1, 0.05)), density=1.0, angle=math.pi)
NAMES = ("v1", "omega", "theta", "shed")


def quantities(interval: float, t_final: float,
               offset: float = 0.1) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """``(v1, omega, theta, total shed circulation)`` just after the release at ``t_final``
    (a multiple of ``interval``: the run goes on to ``t_final + interval / 2``), the run's
    time in seconds and the number of releases up to ``t_final``."""
    none = PointVortices.around(FOIL, np.empty((0, 2)), [])
    began = time.perf_counter()
    run = shed(Sleigh.from_body(FOIL), State(0.5, 1.0), (0.0, t_final + 0.5 * interval), none,
               interval, offset=offset, rtol=1e-10, atol=1e-12)  # fmt: skip
    count = round(t_final / interval)
    after = run.segments[count]  # from the release at t_final on
    assert abs(after.t[0] - t_final) < 1e-9 and run.strengths.size == count
    values = np.array([after.v1[0], after.omega[0], after.theta[0], run.strengths.sum()])
    return values, time.perf_counter() - began, count


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-final", type=float, default=2.0)
    parser.add_argument("--offset", type=float, default=0.1, help="shed's offset")
    parser.add_argument("--intervals", type=float, nargs="+",
                        default=[0.2, 0.1, 0.05, 0.025, 0.0125])  # fmt: skip
    options = parser.parse_args()
    rows = []
    for h in options.intervals:
        values, seconds, count = quantities(h, options.t_final, options.offset)
        rows.append(values)
        print(f"interval {h:g}: " + ", ".join(f"{k} {v:.6f}" for k, v in zip(NAMES, values,
              strict=True)) + f" ({count} releases, {seconds:.0f} s)")  # fmt: skip
    q = np.array(rows)
    steps = np.diff(q, axis=0)
    for i in range(len(steps) - 1):
        order = np.log2(np.abs(steps[i]) / np.abs(steps[i + 1]))
        extrapolated = q[i + 2] + steps[i + 1] / (2.0**order - 1.0)
        print(f"halving {options.intervals[i + 1]:g} -> {options.intervals[i + 2]:g}: "
              + ", ".join(f"{k} order {p:.2f}, Richardson {r:.6f}" for k, p, r in zip(
                  NAMES, order, extrapolated, strict=True)))  # fmt: skip


if __name__ == "__main__":
    main()
