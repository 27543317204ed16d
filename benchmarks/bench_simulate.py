"""``simulate(method="exact")`` against ``simulate(method="DOP853")`` in the same run.

Run ``python benchmarks/bench_simulate.py [--quick]``. The reduced system (with the
reconstruction theta, x, y) of the reference sleigh from ``omega = 0, v1 = 0.8`` over
``t in [0, 50]`` sampled at 2001 times; DOP853 with the library defaults ``rtol=1e-12,
atol=1e-14``. Prints medians over repeats of the wall time, the ratio, the largest difference
of each row and the energy drift of DOP853 (and of the closed form, for reference).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np
import scipy
from _timing import timed

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis import state_energy

SLEIGH = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
INITIAL = State(0.0, 0.8)
T_END, SAMPLES = 50.0, 2001


def drift(traj) -> float:
    h = 0.5 * (
        SLEIGH.J * traj.omega**2 + SLEIGH.M * traj.v1**2 - 2 * SLEIGH.L2 * traj.omega * traj.v1
    )
    h0 = state_energy(SLEIGH, INITIAL.omega, INITIAL.v1)
    return float(np.max(np.abs(h - h0)) / h0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (smoke run)")
    repeat = 3 if parser.parse_args().quick else 7
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '(unset)')}")
    print(f"reference sleigh, initial omega=0, v1=0.8, t in [0, {T_END}], {SAMPLES} samples")
    t_eval = np.linspace(0.0, T_END, SAMPLES)
    runs = {}
    for method in ("exact", "DOP853"):

        def run(method=method):
            return simulate(SLEIGH, INITIAL, (0.0, T_END), method=method, t_eval=t_eval)

        runs[method] = timed(run, repeat)
    (t_ex, all_ex, ex), (t_dp, all_dp, dp) = runs["exact"], runs["DOP853"]
    print(
        f"   exact  : median {t_ex * 1e3:8.3f} ms  (min {min(all_ex) * 1e3:.3f}, "
        f"max {max(all_ex) * 1e3:.3f}; {repeat} repeats)"
    )
    print(
        f"   DOP853 : median {t_dp * 1e3:8.3f} ms  (min {min(all_dp) * 1e3:.3f}, "
        f"max {max(all_dp) * 1e3:.3f}; nfev {dp.stats['nfev']})"
    )
    print(f"   speed ratio exact/DOP853: {t_dp / t_ex:.3g}")
    diffs = {name: float(np.max(np.abs(getattr(ex, name) - getattr(dp, name))))
             for name in ("omega", "v1", "theta", "x", "y")}  # fmt: skip
    print("   max |exact - DOP853|: " + ", ".join(f"{k} {v:.2e}" for k, v in diffs.items()))
    print(f"   relative energy drift max|H - H0|/H0: DOP853 {drift(dp):.2e}, exact {drift(ex):.2e}")


if __name__ == "__main__":
    main()
