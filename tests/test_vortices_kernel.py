"""The compiled pair sums of the body-vortex field against a straightforward O(N^2)
evaluation in 40-digit arithmetic, for random configurations (N = 0, 1, 2 among them)."""

from __future__ import annotations

import math

import mpmath
import numpy as np
from hypothesis import assume, example, given
from hypothesis import strategies as st

from hydrosleigh.dynamics._vortex_kernels import _pair_sums

EPS = np.finfo(float).eps
VORTEX = st.tuples(
    st.floats(1.001, 30.0),  # |zeta|, outside the unit circle
    st.floats(0.0, 2 * math.pi),
    st.floats(-10.0, 10.0).filter(lambda g: g == 0 or abs(g) > 1e-100),  # Gamma, no underflow
)


def straightforward(zeta: np.ndarray, gam: np.ndarray) -> tuple[list, np.ndarray]:
    """``sum_(j != k) Gamma_j (1/(zeta_k - zeta_j) - 1/(zeta_k - 1/conj(zeta_j)))`` in mpmath,
    and the bound of the rounding of the kernel's evaluation: eps times ``sum_j |Gamma_j| (1 +
    |zeta_k|)(1 + |zeta_j|)(1/|zeta_k - zeta_j| + 1/|zeta_k - image_j|)^2``, the size of the
    terms times the condition of the differences."""
    z = [mpmath.mpc(complex(v)) for v in zeta]
    sums, scale = [], np.zeros(len(z))
    for k, zk in enumerate(z):
        total = mpmath.mpc(0)
        for j, zj in enumerate(z):
            if j != k:
                image = 1 / mpmath.conj(zj)
                total += float(gam[j]) * (1 / (zk - zj) - 1 / (zk - image))
                far = 1 / abs(zk - zj) + 1 / abs(zk - image)
                scale[k] += abs(gam[j]) * (1 + abs(zk)) * (1 + abs(zj)) * float(far) ** 2
        sums.append(total)
    return sums, scale


@given(st.lists(VORTEX, max_size=12))
@example([])
@example([(1.5, 0.3, 2.0)])
@example([(1.5, 0.3, 2.0), (1.6, 0.35, -1.0)])
@example([(1.01, 0.0, 1.0), (1.01, 1e-3, 1.0), (25.0, 3.0, -4.0)])  # near the wall, far off
def test_pair_sums_equal_the_straightforward_sum(vortices):
    zeta = np.array([r * complex(math.cos(a), math.sin(a)) for r, a, _ in vortices], complex)
    gam = np.array([g for *_, g in vortices], float)
    n = zeta.size
    d = np.abs(zeta[:, None] - zeta[None, :]) + np.eye(n)
    assume(n < 2 or d.min() > 1e-6)  # distinct vortices
    x, y = zeta.real.copy(), zeta.imag.copy()
    sr, si = np.zeros(n), np.zeros(n)
    _pair_sums(x, y, gam * (x * x + y * y - 1.0), sr, si)
    with mpmath.workdps(40):
        exact, scale = straightforward(zeta, gam)
        error = [abs(complex(sr[k], si[k]) - exact[k]) for k in range(n)]
    assert all(e <= 16 * EPS * s for e, s in zip(error, scale, strict=True)), (error, scale)
