"""Thin NACA sections at the flow solver's defaults: unknowns, estimate, error, time.

Run ``python benchmarks/bench_thin_foils.py [--quick]``. For each section
``PotentialFlow(Naca4(code))`` (median time of three) against the baseline, a solve with
``nodes=3072`` (panels spread by arc length: a different mesh, what a fixed resolution
costs), timed in the same run: the ratio is its time over the default's. The error is against
an independent reference: the conformal map where its own ``error`` is below 1e-10, else the
baseline; in the estimate's measure: the tensor's entries scaled by ``diag(L^2, L, L)``
relative to the largest, and the centre of circulation relative to ``L``.
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import timed

from hydrosleigh.flow import ConformalMap, PotentialFlow
from hydrosleigh.shapes import Naca4

CODES = ["0001", "0002", "0004", "0006", "1401", "2401", "2412"]


def scaled(shape, tensor: np.ndarray) -> np.ndarray:
    s = np.array([shape.size**2, shape.size, shape.size])
    return tensor / np.outer(s, s)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one section, one repeat")
    args = parser.parse_args()
    codes, repeat = (CODES[1:2], 1) if args.quick else (CODES, 3)
    print(f"   {'section':8s} {'time':>8s} {'nodes':>6s} {'estimate':>9s} {'tensor':>9s} "
          f"{'centre':>9s} {'baseline':>9s} {'ratio':>6s}  reference")  # fmt: skip
    for code in codes:
        shape = Naca4(code)
        t, _, f = timed(lambda shape=shape: PotentialFlow(shape), repeat)
        t_base, _, g = timed(lambda shape=shape: PotentialFlow(shape, nodes=3072), 1)
        ref = ConformalMap.from_shape(shape) if code[0] == "0" else None
        if ref is not None and ref.error < 1e-10:
            tensor, centre, kind = ref.added_inertia(), ref.a0, f"conformal map ({ref.error:.0e})"
        else:
            tensor, centre = g.added_inertia(), g.centre_of_circulation
            kind = f"nodes=3072 (estimate {g.error:.0e})"
        want = scaled(shape, tensor)
        err = np.abs(scaled(shape, f.added_inertia()) - want).max() / np.abs(want).max()
        off = abs(f.centre_of_circulation - centre) / shape.size
        print(f"   {code:8s} {t * 1e3:6.0f}ms {f.nodes:6d} {f.error:9.1e} {err:9.1e} "
              f"{off:9.1e} {t_base * 1e3:7.0f}ms {t_base / t:6.1f}  {kind}")  # fmt: skip


if __name__ == "__main__":
    main()
