"""Limit cycles of a swimming gait: shooting against plain forward integration with scipy.

Run: ``python benchmarks/bench_swim.py [--quick]`` (or ``python benchmarks/run.py --only
swim``). Cases, on the reference sleigh with a rotor ``J_r = 0.3`` and drag
``c_omega = 0.3, c_v = 0.8``:

``cycle``  one limit cycle and its Floquet multipliers (:func:`limit_cycle`, rtol 1e-12):
           median of 7 calls, its periodicity (one period of ``simulate`` from the cycle)
``gaits``  a sweep of amplitude x frequency (10 x 10; 4 x 4 with --quick) by
           :func:`gait_sweep` on scipy (rtol 1e-12) against the plain way: ``solve_ivp`` (DOP853,
           rtol 1e-10 and 1e-12) on the forced equations written out here, 40 periods from
           rest and the means over the 41st. Prints the time per gait of both, their
           ratios, and the largest difference (from the plain way at rtol 1e-12) of the mean
           ``int v1 dt / T`` (over the largest of it: it changes sign) and the relative one of
           the mean power, with the plain way's convergence bound ``|lambda|^40``.
``sweep``  the sweep of 100 x 100 gaits (20 x 20 with --quick; amplitude 0.25 to 2,
           frequency 0.25 to 1) by :func:`gait_cycles` on the compiled solver, on numba's
           threads (two: ``--threads``), its first call (loading or compiling the kernel)
           timed apart; against :func:`limit_cycle` (scipy, one core) on 50 gaits of the grid
           drawn at random (seed 0), scaled to the grid: the ratio, and the largest
           differences of the means on those gaits (relative, over each mean's largest).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np
from _timing import timed
from scipy.integrate import solve_ivp

from hydrosleigh import Sleigh, simulate
from hydrosleigh.analysis.swimming import SWEPT, gait_cycles, gait_sweep, limit_cycle
from hydrosleigh.dynamics import Actuation, Drag

SLEIGH = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, N=3.0, rho=1.0, alpha=-0.9,
                beta=0.35, kappa=1.3)  # fmt: skip
GAIT = Actuation(rotor_inertia=0.3, law="sine", amplitude=1.0, frequency=0.5)
DRAG = Drag(0.3, 0.8)
PERIODS = 40


def cycle_case() -> None:
    median, times, cycle = timed(lambda: limit_cycle(SLEIGH, GAIT, DRAG), repeat=7)
    T = cycle.period
    run = simulate(SLEIGH, (*cycle.state, 0, 0, 0), (0, T), actuation=GAIT, drag=DRAG,
                   t_eval=[0, T], rtol=1e-12, atol=1e-14)  # fmt: skip
    gap = max(abs(run.omega[1] - run.omega[0]), abs(run.v1[1] - run.v1[0]))
    print(f"limit cycle + multipliers: median {median * 1e3:.0f} ms (min {min(times) * 1e3:.0f}"
          f" ms) over 7 calls; {cycle.iterations} Newton steps")  # fmt: skip
    print(f"  state {cycle.state}, multipliers {cycle.multipliers}")
    print(f"  residual {cycle.residual:.2g}; one period of simulate from it: {gap:.2g}")
    print(f"  mean speed {cycle.mean_speed:.6g}, mean v1 {cycle.mean_v1:.6g}, turning "
          f"{cycle.mean_turning_rate:.6g}/time, mean power {cycle.mean_power:.6g}, cost of "
          f"transport {cycle.cost_of_transport:.6g}")  # fmt: skip


def plain(a: float, f: float, rtol: float) -> tuple[float, float]:
    """Mean ``v1`` and power over period 41 from rest, by ``solve_ivp`` on the equations."""
    J, M, L1, L2, Z, ra = SLEIGH.reduced_args
    D, jr, cw, cv = J * M - L2 * L2, GAIT.rotor_inertia, DRAG.c_omega, DRAG.c_v
    w = 2 * math.pi * f

    def rhs(t, y):
        omega, v1 = y[0], y[1]
        acc, rate = -a * w * w * math.sin(w * t), a * w * math.cos(w * t)
        s = L1 * omega + Z * v1 + ra
        qw, qv = -cw * omega - jr * acc, -cv * v1
        dw = (s * (L2 * omega - M * v1) + M * qw + L2 * qv) / D
        dv = (s * (J * omega - L2 * v1) + L2 * qw + J * qv) / D
        return [dw, dv, v1, jr * (dw + acc) * rate]

    T = 1.0 / f
    sol = solve_ivp(rhs, (0, (PERIODS + 1) * T), [0, 0, 0, 0], method="DOP853", rtol=rtol,
                    atol=rtol / 100, t_eval=[PERIODS * T, (PERIODS + 1) * T])  # fmt: skip
    return (sol.y[2, 1] - sol.y[2, 0]) / T, (sol.y[3, 1] - sol.y[3, 0]) / T


def gaits_case(n: int) -> None:
    amps, freqs = np.linspace(0.25, 2.0, n), np.linspace(0.25, 1.0, n)
    t0 = time.perf_counter()
    sweep = gait_sweep(SLEIGH, GAIT, DRAG, amplitude=amps, frequency=freqs, method="scipy")
    ours = (time.perf_counter() - t0) / n**2
    theirs = {}
    for rtol in (1e-10, 1e-12):
        t0 = time.perf_counter()
        base = np.array([[plain(a, f, rtol) for a in amps] for f in freqs])
        theirs[rtol] = (time.perf_counter() - t0) / n**2
    dv = np.max(np.abs(sweep["mean_v1"] - base[..., 0])) / np.max(np.abs(base[..., 0]))
    dp = np.max(np.abs(sweep["mean_power"] - base[..., 1]) / np.abs(base[..., 1]))
    bound = np.max(sweep["multiplier"]) ** PERIODS
    print(
        f"gait sweep {n} x {n}: shooting (rtol 1e-12) {ours * 1e3:.0f} ms a gait; plain "
        f"solve_ivp ({PERIODS} periods + 1) at rtol 1e-10 {theirs[1e-10] * 1e3:.0f} ms "
        f"(ratio {theirs[1e-10] / ours:.2f}), at rtol 1e-12 {theirs[1e-12] * 1e3:.0f} ms "
        f"(ratio {theirs[1e-12] / ours:.2f})"
    )
    print(
        f"  largest difference: mean v1 {dv:.2g} of its largest, mean power {dp:.2g} "
        f"relative; plain's "
        f"convergence bound max|lambda|^{PERIODS} = {bound:.2g}"
    )
    print(f"  a 100 x 100 sweep at this rate: {ours * 1e4:.0f} s on one core")
    best = np.unravel_index(np.argmin(sweep["cost_of_transport"]), sweep["mean_speed"].shape)
    print(
        f"  least cost of transport {sweep['cost_of_transport'][best]:.4g} at amplitude "
        f"{amps[best[1]]:.3g}, frequency {freqs[best[0]]:.3g}"
    )


def sweep_case(n: int, threads: int, subset: int = 50) -> None:
    import numba

    numba.set_num_threads(threads)
    grid = [(a, f) for f in np.linspace(0.25, 1.0, n) for a in np.linspace(0.25, 2.0, n)]
    gaits = [dataclasses.replace(GAIT, amplitude=a, frequency=f) for a, f in grid]
    t0 = time.perf_counter()
    gait_cycles(SLEIGH, gaits[:1], DRAG)
    first = time.perf_counter() - t0
    t0 = time.perf_counter()
    cycles = gait_cycles(SLEIGH, gaits, DRAG)
    ours = time.perf_counter() - t0
    picks = np.random.default_rng(0).choice(len(gaits), subset, replace=False)
    t0 = time.perf_counter()
    alone = [limit_cycle(SLEIGH, gaits[i], DRAG) for i in picks]
    theirs = (time.perf_counter() - t0) / subset * len(gaits)
    worst = {}
    for name in SWEPT[:-1]:
        want = np.array([getattr(c, name) for c in alone])
        worst[name] = np.max(np.abs(cycles[name][picks] - want)) / np.max(np.abs(want))
    want = np.array([np.max(np.abs(c.multipliers)) for c in alone])
    worst["multiplier"] = np.max(np.abs(cycles["multiplier"][picks] - want) / want)
    print(f"compiled gait sweep {n} x {n} on {threads} threads: {ours:.2f} s "
          f"({ours / len(gaits) * 1e3:.2f} ms a gait; first call {first:.1f} s); scipy "
          f"limit_cycle on {subset} of its gaits, scaled: {theirs:.0f} s on one core "
          f"(ratio {theirs / ours:.0f})")  # fmt: skip
    print("  largest difference on those gaits, of each mean's largest: "
          + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    cycle_case()
    gaits_case(4 if args.quick else 10)
    sweep_case(20 if args.quick else 100, args.threads, 10 if args.quick else 50)


if __name__ == "__main__":
    main()
