"""The sweep's compiled ``analysis`` evaluator gives what ``analyze`` gives point by point."""

from __future__ import annotations

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, sleigh_for
from conftest import sleighs
from hypothesis import given
from hypothesis import strategies as st

from hydrosleigh import Sleigh
from hydrosleigh.analysis import state_at_energy
from hydrosleigh.sweep import quantities

NAMES = [
    "period",
    "delta_theta",
    "delta_x",
    "delta_y",
    "planar_motion",
    "regime",
    "region",
    "r_plus",
    "r_minus",
    "centre_distance",
]
DEGENERATE = {
    "Z=L1=0": Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.3, Z=0.0, rho=1.0, alpha=0.9),
    "alpha=0": Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.3, Z=0.6, rho=1.0, alpha=0.0),
    "L1=0": Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.3, Z=0.6, rho=1.0, alpha=0.9),
    "Z=0": Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.0, Z=0.0, rho=1.0, alpha=-0.9),
    "uniform": Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.0, Z=0.0, rho=1.0, alpha=0.0),
}


def states(sleigh: Sleigh, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Random states, rest, an undefined (NaN) one, the edges of h0 and a point on ell."""
    rng = np.random.default_rng(seed)
    omega, v1 = rng.uniform(-1, 1, 24), rng.uniform(-1, 1, 24)
    omega[0] = v1[0] = 0.0
    omega[1] = v1[1] = np.nan
    if sleigh.E > 0 and sleigh.rho_alpha != 0:
        for j, f in enumerate([1e-12, 1 - 1e-12, 1 - 1e-6, 1.0, 1 + 1e-12]):
            s = state_at_energy(sleigh, f * sleigh.h0, 0.3 + j)
            omega[2 + j], v1[2 + j] = s.omega, s.v1
    if sleigh.Z != 0:
        omega[8], v1[8] = 0.3, -(sleigh.L1 * 0.3 + sleigh.rho_alpha) / sleigh.Z
    return omega, v1


def assert_same(sleigh: Sleigh, omega, v1) -> None:
    reference = quantities._per_point(quantities.analyze)(sleigh, omega, v1, NAMES)
    compiled = quantities.evaluate(sleigh, omega, v1, NAMES)
    dz = np.hypot(reference["delta_x"], reference["delta_y"])  # errors are relative to |dz|
    for name in ("delta_x", "delta_y"):
        np.testing.assert_array_less(np.abs(compiled[name] - reference[name]), 1e-12 * dz + 1e-300,
                                     err_msg=name)  # fmt: skip
        assert np.array_equal(np.isnan(compiled[name]), np.isnan(reference[name])), name
    for name in ("r_plus", "r_minus"):  # as directions: r is ill-conditioned near h1
        got, want = np.arctan(compiled[name]), np.arctan(reference[name])
        assert np.array_equal(np.isnan(got), np.isnan(want)), name
        gap = np.nan_to_num(np.abs(got - want))
        assert np.all(np.fmin(gap, np.pi - gap) <= 1e-13), name
    scale = np.fmax(1.0, np.nan_to_num(reference["centre_distance"]))
    for r in (reference["r_plus"], reference["r_minus"]):
        scale = np.fmax(scale, np.where(np.isfinite(r), np.abs(r), 0.0))
    np.testing.assert_allclose(compiled["centre_distance"], reference["centre_distance"], rtol=0,
                               atol=1e-10 * scale.max())  # fmt: skip
    for name in set(NAMES) - {"delta_x", "delta_y", "r_plus", "r_minus", "centre_distance"}:
        if reference[name].dtype.kind == "f":
            np.testing.assert_allclose(compiled[name], reference[name], rtol=1e-12, atol=1e-15,
                                       err_msg=name)  # fmt: skip
        else:
            np.testing.assert_array_equal(compiled[name], reference[name], err_msg=name)


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_every_sign(case):
    sleigh = sleigh_for(case)
    assert_same(sleigh, *states(sleigh, 0))


@pytest.mark.parametrize("name", DEGENERATE)
def test_degenerate_sleighs(name):
    assert_same(DEGENERATE[name], *states(DEGENERATE[name], 1))


@given(sleigh=sleighs(), seed=st.integers(0, 2**16))
def test_random_sleighs(sleigh, seed):
    assert_same(sleigh, *states(sleigh, seed))


def test_the_seam_is_the_compiled_path(monkeypatch):
    """The compiled closed forms give these quantities, and analyze is not called for them."""
    groups = {quantities.QUANTITIES[q].group for q in quantities.VECTORISED}
    assert groups == {"region", "analysis"}

    def refuse(*args):
        raise AssertionError("the per-point path was called")

    monkeypatch.setattr(quantities, "analyze", refuse)
    monkeypatch.setattr(quantities, "region", refuse)
    out = quantities.evaluate(DEGENERATE["Z=0"], np.array([0.1]), np.array([0.2]),
                              list(quantities.VECTORISED))  # fmt: skip
    assert set(out) == set(quantities.VECTORISED)
