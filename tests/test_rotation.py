"""The compiled Theorem 3.1 (``analysis._rotation``) against ``planar.classify`` (fractions)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrosleigh.analysis import _rotation as rotation
from hydrosleigh.analysis.planar import MAX_DENOMINATOR, ROTATION_TOL, classify
from hydrosleigh.analysis.vectorised import MOTIONS


def compiled(nus, dz, scale=1.0) -> list[str]:
    turn = 2.0 * np.pi * np.asarray(nus, dtype=float)
    n = turn.size
    codes = np.empty(n, np.int8)
    dz = np.broadcast_to(np.asarray(dz, dtype=complex), (n,))
    rotation.planar_motion(
        np.ones(n), turn, dz.real.copy(), dz.imag.copy(), np.full(n, scale), codes
    )
    return [None if c == rotation.UNDECIDED else MOTIONS[c] for c in codes]


def exact(nu: float, dz: complex, scale: float = 1.0) -> str:
    turn = 2.0 * math.pi * nu
    residue = math.remainder(turn, 2.0 * math.pi)
    return classify(turn, residue, dz, scale)[0].value


near_fractions = st.builds(
    lambda p, q, rel: p / q * (1.0 + rel),
    st.integers(-400 * MAX_DENOMINATOR, 400 * MAX_DENOMINATOR),
    st.integers(1, MAX_DENOMINATOR),
    st.one_of(
        st.just(0.0),
        st.floats(-3 * ROTATION_TOL, 3 * ROTATION_TOL),
        st.floats(-1e-6, 1e-6),
    ),
)
anything = st.one_of(near_fractions, st.floats(-600.0, 600.0), st.floats(-1e-3, 1e-3))


@settings(max_examples=400)
@given(nu=anything, moving=st.booleans())
def test_compiled_rules_are_classify(nu, moving):
    dz = 0.3 - 0.2j if moving else 1e-12j
    got = compiled([nu], dz)[0]
    if got is not None:  # decided by the kernel: must be what exact fractions decide
        assert got == exact(nu, dz)


def test_edges_and_undecided_rows():
    tol = ROTATION_TOL
    nus = [0.0, 1.0, -2.0, 0.5, 1 / 3, 2 / 7 * (1 + 0.5 * tol), 2 / 7 * (1 + 2 * tol),
           math.sqrt(2), 1e-300, 1e-10, 600.5, 3 / 1000, 1 / 1001]  # fmt: skip
    got = compiled(nus, 0.3j)
    assert got[:9] == ["unbounded", "unbounded", "unbounded", "annulus-periodic",
                       "annulus-periodic", "annulus-periodic", "annulus-dense", "annulus-dense",
                       None]  # fmt: skip
    assert got[10] is None  # |nu| >= 500: left to classify
    for nu, g in zip(nus, got, strict=True):
        if g is not None:
            assert g == exact(nu, 0.3j)
    assert compiled([2.0], 1e-12, scale=1.0) == ["periodic"]  # |dz| below 1e-9 of the scale
    assert compiled([np.nan], 0.1) == [None]
