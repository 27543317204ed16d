"""Exterior conformal maps (:mod:`hydrosleigh.flow.conformal`) against the flow solver, in the
same run.

Run ``python benchmarks/bench_conformal.py [--quick]``. For every shape,
``ConformalMap.from_shape(shape, tol=1e-10)`` is timed and its measured boundary mismatch
(``error``) printed; the plain baseline is the library's boundary solver
``PotentialFlow(shape)`` at ``tol=1e-10``, which gives the same conformal centre (its centre
of circulation) and added inertia: the ratio is the solver's time over the map's, and the
last two columns are the differences between them (the map's ``a0`` and tensor against the
solver's, relative to the size and to the largest entry). The issue's target: the map of a
1000-point outline (a blob, an ellipse, a curve of 5- and 9-fold lobes) to 1e-10 in under 1 s.

Timings are medians over repeats (``time.perf_counter``); set ``OPENBLAS_NUM_THREADS=1`` on a
busy machine.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np
from _timing import timed

from hydrosleigh.flow import ConformalMap, PotentialFlow
from hydrosleigh.shapes import (
    Ellipse,
    FourierCurve,
    JoukowskiFoil,
    KarmanTrefftzFoil,
    Naca4,
    Outline,
    Polygon,
)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from test_conformal import blob, wobbly

ANGLES = 2.0 * np.pi * np.arange(1000) / 1000
ELLIPSE = np.c_[2.0 * np.cos(ANGLES), np.sin(ANGLES)]  # 2:1

SHAPES = {
    "outline, 1000 points": lambda: blob(1000),
    "ellipse outline, 1000": lambda: Outline(ELLIPSE),
    "wobbly outline, 1000": lambda: wobbly(1000),
    "ellipse 2:1": lambda: Ellipse(2.0, 1.0),
    "Fourier curve": lambda: FourierCurve({1: 1.0, 0: 0.3 - 0.2j, 2: 0.1j, -2: 0.12, 3: 0.03}),
    "Joukowski": lambda: JoukowskiFoil(-0.1 + 0.12j, 1.0),
    "Karman-Trefftz 17 deg": lambda: KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3),
    "square": lambda: Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]),
    "pentagon, reflex corner": lambda: Polygon([(0, 0), (2, 0), (2, 2), (1, 0.5), (0, 2)]),
    "NACA 0012": lambda: Naca4("0012"),
    "NACA 2412": lambda: Naca4("2412"),
    "NACA 4415": lambda: Naca4("4415"),
    "NACA 6409": lambda: Naca4("6409"),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one repeat, two shapes")
    args = parser.parse_args()
    repeat = 1 if args.quick else 5
    names = list(SHAPES)[:2] if args.quick else list(SHAPES)
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
          f"load average {os.getloadavg()}")  # fmt: skip
    print(f"{'shape':<26}{'map s':>9}{'error':>10}{'terms':>7}{'solver s':>10}{'ratio':>8}"
          f"{'|a0 - c|':>10}{'added':>10}")  # fmt: skip
    for name in names:
        shape = SHAPES[name]()
        t_map, _, fmap = timed(lambda shape=shape: ConformalMap.from_shape(shape, 1e-10), repeat)
        t_flow, _, flow = timed(lambda shape=shape: PotentialFlow(shape), max(1, repeat // 2))
        terms = fmap.laurent().size
        centre = abs(fmap.a0 - flow.centre_of_circulation) / shape.size
        want = flow.added_inertia()
        added = np.abs(fmap.added_inertia() - want).max() / np.abs(want).max()
        print(f"{name:<26}{t_map:9.3f}{fmap.error:10.1e}{terms:7d}{t_flow:10.3f}"
              f"{t_flow / t_map:8.1f}{centre:10.1e}{added:10.1e}")  # fmt: skip
        if "outline" in name:
            verdict = "met" if t_map < 1.0 and fmap.error < 1e-10 else "NOT met"
            print(f"    target (1000-point outline to 1e-10 in < 1 s): {verdict}")


if __name__ == "__main__":
    main()
