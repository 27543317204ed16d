"""Shared fixtures and hypothesis strategies for the model, dynamics and simulation tests.

The reference sleigh of the issue is ``J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, N=3.0,
rho=1, alpha=-0.9``; ``beta=0.35, kappa=1.3`` are our choice (only the unreduced equations
see them).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from hydrosleigh import Sleigh

settings.register_profile(
    "hydrosleigh",
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("ci", parent=settings.get_profile("hydrosleigh"), derandomize=True)
settings.load_profile("ci" if os.environ.get("CI") else "hydrosleigh")  # CI: reproducible


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The tests marked ``slow`` first (a stable sort): pytest-xdist hands tests to its workers
    in this order, so the long ones start early and the short ones fill the workers' tails
    (longest first: the usual rule for packing jobs on a few machines)."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(autouse=True)
def _mpmath_precision_restored():
    """Each test leaves mpmath's working precision as it found it: a reference that sets
    ``mp.dps`` must not lower the precision of the references of the tests after it."""
    import mpmath

    prec = mpmath.mp.prec
    yield
    mpmath.mp.prec = prec


REFERENCE = {
    "J": 2.5,
    "M": 1.2,
    "L1": 0.4,
    "L2": 0.2,
    "Z": -0.6,
    "N": 3.0,
    "rho": 1.0,
    "alpha": -0.9,
    "beta": 0.35,
    "kappa": 1.3,
}

SIGNS = (-1.0, 1.0)


@pytest.fixture
def reference_sleigh() -> Sleigh:
    """The sleigh of the issue (J=2.5, M=1.2, L1=0.4, L2=0.2, Z=-0.6, N=3, rho=1, alpha=-0.9)."""
    return Sleigh(**REFERENCE)


def rotation(angle: float) -> np.ndarray:
    """Counter-clockwise rotation of the plane, written out here (not imported from src)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])


def se2(angle: float, origin) -> np.ndarray:
    """The 3x3 matrix of the element ``(R(angle), origin)`` of SE(2)."""
    g = np.eye(3)
    g[:2, :2] = rotation(angle)
    g[:2, 2] = origin
    return g


def hat(xi) -> np.ndarray:
    """``(omega, v1, v2) -> [[0, -omega, v1], [omega, 0, v2], [0, 0, 0]]`` in se(2)."""
    omega, v1, v2 = xi
    return np.array([[0.0, -omega, v1], [omega, 0.0, v2], [0.0, 0.0, 0.0]])


def vee(m) -> np.ndarray:
    """Inverse of :func:`hat`."""
    return np.array([m[1, 0], m[0, 2], m[1, 2]])


magnitude = st.floats(0.1, 1.0)
sign = st.sampled_from(SIGNS)


@st.composite
def signed(draw, allow_zero: bool = False):
    """A number of magnitude in [0.1, 1] with either sign (or exactly 0 when allowed)."""
    if allow_zero and draw(st.booleans()):
        return 0.0
    return draw(sign) * draw(magnitude)


@st.composite
def sleighs(draw, l2_zero: bool | None = None, alpha_zero: bool = False):
    """A full sleigh (tensor SPD, alpha, beta, kappa) over all sign combinations.

    ``alpha``, ``Z``, ``L1`` each take either sign; ``L2`` is 0 or not (``l2_zero`` forces one
    or the other). The diagonal is made dominant, so the tensor is SPD with its smallest
    eigenvalue >= 0.2.
    """
    L1 = draw(signed())
    Z = draw(signed())
    if l2_zero is None:
        L2 = draw(signed(allow_zero=True))
    else:
        L2 = 0.0 if l2_zero else draw(signed())
    J = abs(L1) + abs(L2) + draw(st.floats(0.2, 2.0))
    M = abs(L2) + abs(Z) + draw(st.floats(0.2, 2.0))
    N = abs(L1) + abs(Z) + draw(st.floats(0.2, 2.0))
    alpha = 0.0 if alpha_zero else draw(signed())
    return Sleigh(
        J=J, M=M, L1=L1, L2=L2, Z=Z, N=N,
        rho=draw(st.floats(0.3, 2.0)), alpha=alpha,
        beta=draw(signed(allow_zero=True)), kappa=draw(signed(allow_zero=True)),
    )  # fmt: skip


@st.composite
def spd_tensors(draw):
    """A random symmetric positive-definite 3x3 tensor ``Q diag(lam) Q^T``."""
    lam = [draw(st.floats(0.2, 3.0)) for _ in range(3)]
    seed = draw(st.integers(0, 2**31 - 1))
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q @ np.diag(lam) @ q.T


frames = st.tuples(st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(-np.pi, np.pi))
"""A change of body frame ``(r, s, angle)``."""

velocity = st.one_of(st.just(0.0), st.floats(0.01, 1.0), st.floats(-1.0, -0.01))
"""An initial velocity component: 0 or of magnitude in [0.01, 1]. (Values like 1e-163 make
scipy's DOP853 error estimate 0/0 after underflow, a RuntimeWarning that is not ours.)"""
