"""Free point vortices: the compiled right-hand side against a plain numpy implementation of
the same equations, in one run, for N = 10, 100, 1000 vortices around an ellipse with a fin.

Run ``python benchmarks/bench_vortices.py [--quick]``. For each N: the time of one evaluation
of each (the two timed in turn, in short repeats of about 2 ms, so that a load on the
machine meets both; the least of the repeats, the one least disturbed), their ratio and the
largest difference of their results relative to the largest entry. The requirement is a ratio of
at least 50 at N = 100; a full run asserts it, ``--quick`` (the smoke run of CI) only
reports it. The numpy reference multiplies its ``N x N`` array by the strengths with BLAS:
run it with ``OPENBLAS_NUM_THREADS=1`` (as ``run.py`` does), or a BLAS thread pool on a loaded
machine disturbs the reference.
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import timed

from hydrosleigh import Sleigh
from hydrosleigh.dynamics import PointVortices
from hydrosleigh.dynamics._vortex_kernels import rhs
from hydrosleigh.model import Body
from hydrosleigh.shapes import Ellipse

REQUIRED = 50.0


def numpy_rhs(t, y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin):
    """The vector field of :func:`hydrosleigh.dynamics._vortex_kernels.rhs` with numpy
    arrays: the pair sums as ``N x N`` arrays (the reference of the speed-up)."""
    omega, v1, v2 = Iinv @ y[:3]
    vel = complex(v1, v2)
    zeta = y[6::2] + 1j * y[7::2]
    q = 1.0 / zeta
    powers = q[None, :] ** np.arange(b.size - 1)[:, None]  # q^j, j = 0 .. len(b) - 2
    j = np.arange(2, b.size)[:, None]
    f0 = b[0] * zeta + b[1] + np.sum(b[2:, None] * powers[1:], axis=0)
    f1 = b[0] - np.sum((j - 1) * b[2:, None] * powers[1:] * q, axis=0)
    f2 = np.sum((j - 1) * j * b[2:, None] * powers[1:] * q * q, axis=0)
    m = np.arange(1, h.size + 1)[:, None]
    s1 = -np.sum(m * h[:, None] * q[None, :] ** (m + 1), axis=0)
    image = 1.0 / np.conj(zeta)
    d = zeta[:, None] - zeta[None, :]
    np.fill_diagonal(d, np.inf)
    pairs = (1.0 / d - 1.0 / (zeta[:, None] - image[None, :]) + q[:, None]) @ gam
    w = (vel * np.conj(b[0]) * q * q + np.conj(vel) * (f1 - b[0]) - 1j * omega * s1
         + (kappa * q + pairs - 0.5 * gam * f2 / f1) / (2j * np.pi))  # fmt: skip
    rel = np.conj(w / f1) - vel - 1j * omega * f0
    dz = rel / f1
    g = rho * gam
    pv = np.sum(-1j * g * (b[1] + b[0] * (zeta - image)))
    dpv = np.sum(-1j * g * b[0] * (dz + np.conj(dz) * image * image))
    dkv = np.sum(-g * ((np.conj(f0) * rel).real - (s1 * dz).real))
    p = complex(y[1], y[2]) + 1j * rho * complex(alpha, beta) + pv
    dp = -1j * omega * p + 1j * rho * (kappa + gam.sum()) * vel - dpv
    dmu = np.array([(vel * np.conj(p)).imag - dkv, dp.real, dp.imag])
    if fin:
        dmu[2] -= (Iinv[2] @ dmu) / Iinv[2, 2]
    c, s = np.cos(y[3]), np.sin(y[3])
    out = np.empty(y.size)
    out[:6] = [*dmu, omega, v1 * c - v2 * s, v1 * s + v2 * c]
    out[6::2], out[7::2] = dz.real, dz.imag
    return out


def case(n: int, rng) -> tuple[np.ndarray, tuple]:
    """``n`` vortices spread over the annulus 1.5 < r < 6 around the ellipse, the state."""
    body = Body.from_mass(Ellipse(1.5, 0.8), density=1.0, contact=(0.3, 0.1), angle=0.2)
    sleigh = Sleigh.from_body(body, kappa=0.7)
    r, phi = rng.uniform(2.0, 6.0, n), rng.uniform(0.0, 2 * np.pi, n)
    v = PointVortices.around(body, np.column_stack([r * np.cos(phi), r * np.sin(phi)]),
                             rng.normal(0.0, 1.0, n), min_distance=1e-9)  # fmt: skip
    zeta = v.circle_plane((0.1, 0.2, -0.1))
    mu = sleigh.tensor @ np.array([0.3, 0.8, 0.0])
    y = np.concatenate([mu, [0.1, 0.2, -0.1], np.column_stack([zeta.real, zeta.imag]).ravel()])
    return y, v.arguments(sleigh, True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (smoke run)")
    quick = parser.parse_args().quick
    repeat = 5 if quick else 41
    rng = np.random.default_rng(1)
    y, args = case(3, rng)
    rhs(0.0, y, *args)  # compile (or load numba's cache)
    print(f"right-hand side, one evaluation (least of {repeat}); ellipse with fin, kappa = 0.7")
    print(f"{'N':>6} {'compiled':>12} {'numpy':>12} {'ratio':>8} {'difference':>11}")
    ratios = {}
    for n in (10, 100, 1000):
        y, args = case(n, rng)
        fast, slow = [], []
        for _ in range(repeat):  # in turn: the same load for both
            fast.append(timed(lambda y=y, args=args: rhs(0.0, y, *args), 1, 2e-3)[0])
            slow.append(timed(lambda y=y, args=args: numpy_rhs(0.0, y, *args), 1, 2e-3)[0])
        fast, slow = min(fast), min(slow)
        a, b = rhs(0.0, y, *args), numpy_rhs(0.0, y, *args)
        ratios[n] = slow / fast
        difference = np.abs(a - b).max() / np.abs(b).max()
        print(f"{n:>6} {1e6 * fast:>9.1f} us {1e6 * slow:>9.1f} us {ratios[n]:>7.1f}x "
              f"{difference:>11.2e}")  # fmt: skip
        assert difference < 1e-12, f"the two implementations differ by {difference:.2e}"
    print(f"compiled at N = 1000: {1e9 * fast / n**2:.2f} ns per ordered vortex pair (N^2 of them)")
    verdict = "met" if ratios[100] >= REQUIRED else "MISSED"
    print(f"ratio at N = 100: {ratios[100]:.1f}x (requirement: >= {REQUIRED:.0f}x, {verdict})")
    if not quick:
        assert ratios[100] >= REQUIRED, f"{ratios[100]:.1f}x at N = 100, under {REQUIRED:.0f}x"


if __name__ == "__main__":
    main()
