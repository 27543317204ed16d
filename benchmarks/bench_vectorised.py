"""Compiled closed forms for many states (``hydrosleigh.analysis.vectorised``) against the numpy
closed forms, the scalar analysis and scipy's DOP853, in the same run.

Run ``python benchmarks/bench_vectorised.py [--quick]``. Sections, each with its baseline and
the accuracy reached:

a. ``motion``: ``(omega, v1, theta)`` of 1000 states at 10 000 times each (1e7 points) vs
   ``ExactSolution.motion`` (numpy) state by state, on one numba thread: into fresh arrays,
   and into preallocated ones (``out=``); a few states against DOP853.
a'. ``contact_points``: ``(x, y)`` of the same workload vs ``ExactSolution.contact_point``
   on 20 states; 5 states against DOP853.
b. ``period_delta_theta`` for 1e6 states vs ``period`` and ``delta_theta`` of
   :mod:`hydrosleigh.analysis` on the same energies (numpy, one sleigh).
c. ``monodromies`` (``Delta x, Delta y``, the planar motion) for 1e5 states vs
   ``monodromy`` per state on a sample, on one numba thread and on all
   (``NUMBA_NUM_THREADS``).
c'. ``limit_radii`` and ``centre_distances`` for 1e5 states above ``h0`` vs
   ``limit_circles`` per state on a sample.
d. ``region_labels`` of a 1000 x 1000 grid of ``(omega, v1)`` vs ``region`` per point on a
   sample.
e. Cold start: a fresh process imports hydrosleigh and makes the first call of ``motion`` and
   ``monodromies`` (numba's cache warm).

States: energies uniform in ``[0.02, 0.98] h0`` (a, b, c) or ``[0.02, 3] h0`` (a, a') at random
angles on the level, on the reference sleigh.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import time

import numba
import numpy as np
from _timing import timed

from hydrosleigh import Sleigh
from hydrosleigh.analysis import (
    delta_theta,
    exact_solution,
    limit_circles,
    monodromy,
    period,
    region,
    region_labels,
    state_at_energy,
)
from hydrosleigh.analysis import vectorised as vec
from hydrosleigh.analysis.regions import LABELS
from hydrosleigh.dynamics import reduced_rhs

SLEIGH = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
TARGETS = {"motion": 150e6, "contact": 20e6, "period": 100e6, "shift": 1e6, "regions": 1.0,
           "cold": 3.0}  # fmt: skip


def states(n: int, lo: float, hi: float, rng) -> tuple[np.ndarray, np.ndarray]:
    """``n`` states with energies uniform in ``[lo, hi] h0`` at random angles."""
    hs = SLEIGH.h0 * rng.uniform(lo, hi, n)
    angles = rng.uniform(-math.pi, math.pi, n)
    pts = [state_at_energy(SLEIGH, float(h), float(a)) for h, a in zip(hs, angles, strict=True)]
    return np.array([s.omega for s in pts]), np.array([s.v1 for s in pts])


def verdict(value: float, target: float, above: bool = True) -> str:
    met = value >= target if above else value <= target
    return f"target {'>=' if above else '<='} {target:.3g}: {'met' if met else 'MISSED'}"


def dop853(omega, v1, t):
    """``(i, y)`` for 5 of the states: DOP853 (rtol 1e-12) from ``theta = x = y = 0``,
    ``y`` the ``(5, len(t))`` samples of ``(omega, v1, theta, x, y)``."""
    from scipy.integrate import solve_ivp

    for i in range(0, omega.size, max(1, omega.size // 5)):
        sol = solve_ivp(lambda _, y: reduced_rhs(0.0, y, *SLEIGH.reduced_args), (0, t[-1]),
                        [omega[i], v1[i], 0, 0, 0], method="DOP853", t_eval=t, rtol=1e-12,
                        atol=1e-14)  # fmt: skip
        yield i, sol.y


def bench_motion(n: int, m: int, repeat: int, rng) -> None:
    print(f"\n== a. motion: {n} states x {m} times in [0, 50] = {n * m:.0e} points")
    omega, v1 = states(n, 0.02, 3.0, rng)
    t = np.linspace(0.0, 50.0, m)
    numba.set_num_threads(1)
    fast, _, out = timed(lambda: vec.motion(SLEIGH, omega, v1, t), repeat)
    given = vec.ClosedFormMotion(np.empty((n, m)), np.empty((n, m)), np.empty((n, m)),
                                 np.empty(n, bool))  # fmt: skip
    into, _, _ = timed(lambda: vec.motion(SLEIGH, omega, v1, t, out=given), repeat)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    same = all(np.array_equal(a, b) for a, b in zip(out, given, strict=True))
    k = max(1, n // 50)  # numpy path on every k-th state

    def numpy_path():
        return [
            exact_solution(SLEIGH, (omega[i], v1[i], 0, 0, 0)).motion(t) for i in range(0, n, k)
        ]

    slow, _, ref = timed(numpy_path, repeat)
    rows = range(0, n, k)
    err = max(
        max(
            np.abs(out.omega[i] - r.omega).max(),
            np.abs(out.v1[i] - r.v1).max(),
            (np.abs(out.turn[i] - r.turn) / (1 + np.abs(r.turn))).max(),
        )
        for i, r in zip(rows, ref, strict=True)
    )
    rate, base, rate_out = n * m / fast, len(rows) * m / slow, n * m / into
    target = verdict(rate, TARGETS["motion"])
    print(f"   compiled : {rate:10.4g} points/s ({fast * 1e3:.1f} ms, fresh arrays); {target}")
    target = verdict(rate_out, TARGETS["motion"])
    print(f"   out=     : {rate_out:10.4g} points/s ({into * 1e3:.1f} ms, preallocated); {target}")
    print(f"   (one numba thread; out= gives the same bits: {same})")
    print(f"   numpy    : {base:10.4g} points/s (ExactSolution.motion, {len(rows)} states)")
    print(
        f"   ratio compiled/numpy: {rate / base:.3g}; scalar fallback rows {int(out.scalar.sum())}"
    )
    print(f"   max difference to numpy (omega, v1 abs; theta rel to 1 + |theta|): {err:.2e}")
    worst = 0.0
    for i, y in dop853(omega, v1, t[:: m // 100]):
        d = np.abs(y[:3] - np.array([out.omega[i], out.v1[i], out.turn[i]])[:, :: m // 100])
        worst = max(worst, float(d.max()))
    print(f"   max |difference| to DOP853 (rtol 1e-12), 5 states: {worst:.2e}")


def bench_contact(n: int, m: int, repeat: int, rng) -> None:
    print(f"\n== a'. contact_points: {n} states x {m} times in [0, 50] = {n * m:.0e} points")
    omega, v1 = states(n, 0.02, 3.0, rng)
    t = np.linspace(0.0, 50.0, m)
    fast, _, out = timed(lambda: vec.contact_points(SLEIGH, omega, v1, t), repeat)
    rows = range(0, n, max(1, n // 20))

    def scalar_path():
        return [exact_solution(SLEIGH, (omega[i], v1[i], 0, 0, 0)).contact_point(t) for i in rows]

    slow, _, ref = timed(scalar_path, max(1, repeat // 2))
    err = max(
        float(np.hypot(out.x[i] - x, out.y[i] - y).max()) / max(1.0, float(np.hypot(x, y).max()))
        for i, (x, y) in zip(rows, ref, strict=True)
    )
    rate, base = n * m / fast, len(rows) * m / slow
    print(f"   compiled : {rate:10.4g} points/s; {verdict(rate, TARGETS['contact'])}")
    print(f"   scalar   : {base:10.4g} points/s (ExactSolution.contact_point, {len(rows)} states)")
    print(
        f"   ratio compiled/scalar: {rate / base:.3g}; scalar fallback rows {int(out.scalar.sum())}"
    )
    print(f"   max |difference| to the scalar path, over max(1, |z|): {err:.2e}")
    worst = 0.0
    for i, y in dop853(omega, v1, t[:: m // 100]):
        z = out.x[i, :: m // 100] + 1j * out.y[i, :: m // 100]
        worst = max(worst, float(np.abs(y[3] + 1j * y[4] - z).max()))
    print(f"   max |difference| to DOP853 (rtol 1e-12), 5 states: {worst:.2e}")


def bench_period(n: int, repeat: int, rng) -> None:
    print(f"\n== b. period and Delta theta of {n:.0e} states")
    omega, v1 = states(min(n, 20_000), 0.02, 0.98, rng)
    omega, v1 = np.resize(omega, n), np.resize(v1, n)
    h = 0.5 * (SLEIGH.J * omega**2 + SLEIGH.M * v1**2 - 2 * SLEIGH.L2 * omega * v1)
    fast, _, (T, dth) = timed(lambda: vec.period_delta_theta(SLEIGH, omega, v1), repeat)
    slow, _, (T0, dth0) = timed(lambda: (period(SLEIGH, h), delta_theta(SLEIGH, h)), repeat)
    rate, base = n / fast, n / slow
    print(f"   compiled : {rate:10.4g} states/s; {verdict(rate, TARGETS['period'])}")
    print(f"   numpy    : {base:10.4g} states/s (period and delta_theta of the energies)")
    print(f"   ratio compiled/numpy: {rate / base:.3g}")
    e = max(np.abs(T / T0 - 1).max(), np.abs(dth / dth0 - 1).max())
    print(f"   max relative difference (T, Delta theta): {e:.2e}")


def bench_shift(n: int, sample: int, repeat: int, rng) -> None:
    print(f"\n== c. monodromies (Delta x, Delta y, planar motion) of {n:.0e} states")
    omega, v1 = states(min(n, 20_000), 0.02, 0.98, rng)
    omega, v1 = np.resize(omega, n), np.resize(v1, n)
    fast, threads = {}, (1, numba.config.NUMBA_NUM_THREADS)
    for count in threads:
        numba.set_num_threads(count)
        fast[count], _, out = timed(lambda: vec.monodromies(SLEIGH, omega, v1), repeat)
    rows = np.arange(0, n, n // sample)

    def scalar():
        return [monodromy(SLEIGH, (omega[i], v1[i])) for i in rows]

    slow, _, ref = timed(scalar, max(1, repeat // 2))
    err = max(
        abs(complex(out.delta_x[i], out.delta_y[i]) - complex(r.delta_x, r.delta_y))
        / abs(complex(r.delta_x, r.delta_y))
        for i, r in zip(rows, ref, strict=True)
    )
    same = all(vec.MOTIONS[out.motion[i]] == r.motion.value for i, r in zip(rows, ref, strict=True))
    base = rows.size / slow
    for count in threads:
        rate = n / fast[count]
        print(f"   compiled : {rate:10.4g} states/s on {count} numba thread(s); "
              f"{verdict(rate, TARGETS['shift'])}")  # fmt: skip
    print(f"   scalar   : {base:10.4g} states/s (monodromy, {rows.size} states, with the annulus)")
    print(
        f"   ratio compiled/scalar: {rate / base:.3g}; scalar fallback rows {int(out.scalar.sum())}"
    )
    print(f"   max relative difference of Delta x + i Delta y: {err:.2e}; same motion: {same}")


def bench_limits(n: int, sample: int, repeat: int, rng) -> None:
    print(f"\n== c'. limit_radii and centre_distances of {n:.0e} states in [1.05, 3] h0")
    omega, v1 = states(min(n, 20_000), 1.05, 3.0, rng)
    omega, v1 = np.resize(omega, n), np.resize(v1, n)
    t_r, _, radii = timed(lambda: vec.limit_radii(SLEIGH, omega, v1), repeat)
    t_d, _, dist = timed(lambda: vec.centre_distances(SLEIGH, omega, v1), max(1, repeat // 2))
    rows = np.arange(0, n, n // sample)
    slow, _, ref = timed(lambda: [limit_circles(SLEIGH, (omega[i], v1[i])) for i in rows], 1)
    r_err = max(abs(float(np.arctan(radii.r_plus[i]) - np.arctan(c.r_plus))) for i, c in
                zip(rows, ref, strict=True))  # fmt: skip
    d_err = max(abs(dist.distance[i] - c.distance) / c.distance for i, c in
                zip(rows, ref, strict=True))  # fmt: skip
    base = rows.size / slow
    print(f"   limit_radii      : {n / t_r:10.4g} states/s")
    print(f"   centre_distances : {n / t_d:10.4g} states/s; scalar rows {int(dist.scalar.sum())}")
    print(f"   limit_circles    : {base:10.4g} states/s ({rows.size} states, radii and distance)")
    print(f"   ratio centre_distances/limit_circles: {n / t_d / base:.3g}")
    print(f"   max difference: direction of r+ {r_err:.1e} rad; distance relative {d_err:.1e}")


def bench_regions(side: int, sample: int, repeat: int, rng) -> None:
    print(f"\n== d. region labels of a {side} x {side} grid")
    r = 2.5 * math.sqrt(SLEIGH.h0)
    w, v = np.meshgrid(np.linspace(-r, r, side), np.linspace(-r, r, side))
    fast, _, labels = timed(lambda: region_labels(SLEIGH, w, v), repeat)
    idx = rng.integers(0, side * side, sample)
    pts = [(float(w.flat[i]), float(v.flat[i])) for i in idx]
    slow, _, ref = timed(lambda: [region(SLEIGH, p).label for p in pts], 1)
    codes = [0 if lab is None else LABELS.index(lab) + 1 for lab in ref]
    agree = np.mean(labels.flat[idx] == np.array(codes))
    print(f"   region_labels : {fast:.3f} s; {verdict(fast, TARGETS['regions'], above=False)}")
    print(f"   region        : {slow / sample * 1e6:.1f} us a point ({sample} points)")
    print(f"   ratio: {slow / sample * side * side / fast:.3g}; labels agree on {agree:.1%}")


COLD = """
import time; t0 = time.perf_counter()
import numpy as np
from hydrosleigh import Sleigh
from hydrosleigh.analysis import vectorised as vec
s = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, rho=1.0, alpha=-0.9)
w, v = np.array([0.1, 0.5]), np.array([0.3, 0.2])
vec.motion(s, w, v, np.linspace(0, 1, 10)); vec.monodromies(s, w, v)
print(time.perf_counter() - t0)
"""


def bench_cold(repeat: int) -> None:
    print("\n== e. cold start: import and first calls, numba's cache warm (fresh processes)")
    run = [sys.executable, "-c", COLD]
    subprocess.run(run, check=True, capture_output=True)  # fill the cache
    times = [float(subprocess.run(run, check=True, capture_output=True, text=True).stdout)
             for _ in range(repeat)]  # fmt: skip
    med = float(np.median(times))
    print(f"   median {med:.2f} s of {repeat}; {verdict(med, TARGETS['cold'], above=False)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (smoke run)")
    quick = parser.parse_args().quick
    rng = np.random.default_rng(7)
    repeat = 3 if quick else 5
    print(f"reference sleigh {SLEIGH.reduced_args}; {'quick' if quick else 'full'} mode")
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '(unset)')}")
    t0 = time.perf_counter()
    vec.monodromies(SLEIGH, np.array([0.1]), np.array([0.2]))  # compile or load the kernels
    vec.motion(SLEIGH, np.array([0.1]), np.array([0.2]), np.array([0.0, 1.0]))
    print(f"first calls (numba cache load or compile): {time.perf_counter() - t0:.2f} s")
    layer = numba.threading_layer()  # known once a parallel kernel has run
    print(f"numba threads: {numba.config.NUMBA_NUM_THREADS} ({layer} layer)")
    bench_motion(100 if quick else 1000, 1000 if quick else 10_000, repeat, rng)
    bench_contact(100 if quick else 1000, 1000 if quick else 10_000, repeat, rng)
    bench_period(10_000 if quick else 1_000_000, repeat, rng)
    bench_shift(2000 if quick else 100_000, 10 if quick else 100, repeat, rng)
    bench_limits(2000 if quick else 100_000, 10 if quick else 100, repeat, rng)
    bench_regions(200 if quick else 1000, 200 if quick else 2000, repeat, rng)
    bench_cold(2 if quick else 5)
    print(f"\ntotal wall time {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
