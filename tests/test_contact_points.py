"""analysis.vectorised.contact_points against the scalar contact point, DOP853 and bad input.

The scalar :meth:`~hydrosleigh.analysis.ExactSolution.contact_point` (Gauss-Legendre panels,
guiding-centre series, monodromy) and the compiled Chebyshev panels are different methods;
DOP853 at rtol 1e-12 integrates ``(omega, v1, theta, x, y)`` independently of both.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, numerical, sleigh_for, tolerance_units
from conftest import sleighs
from hypothesis import given
from hypothesis import strategies as st

from hydrosleigh import Sleigh
from hydrosleigh.analysis import exact_solution, state_at_energy
from hydrosleigh.analysis import vectorised as vec

RTOL = 1e-13
"""``|z - z_scalar|`` over ``max(1, max |z_scalar|)`` (measured: 3.5e-14 at worst)."""
TIMES = np.linspace(0.0, 30.0, 301)
FRACTIONS = (1e-6, 0.3, 0.9, 0.999, 1 - 1e-9, 1.0, 1.5, 3.0)
DEGENERATE = {
    "alpha=0": sleigh_for(SIGN_CASES[0], alpha=0.0),
    "Z=0": sleigh_for(SIGN_CASES[3], Z=0.0),
    "L1=0": sleigh_for(SIGN_CASES[6], L1=0.0),
    "harmonic": sleigh_for(SIGN_CASES[1], Z=0.0, L1=0.0),
    "uniform": sleigh_for(SIGN_CASES[1], alpha=0.0, Z=0.0, L1=0.0),
}


def states_of(sleigh: Sleigh, fractions=FRACTIONS, angle=0.7) -> np.ndarray:
    h0 = sleigh.h0
    unit = h0 if 0.0 < h0 < math.inf else 1.0
    rows = [state_at_energy(sleigh, f * unit, angle + f) for f in fractions]
    rows = [(s.omega, s.v1) for s in rows]
    if sleigh.L1 * sleigh.L1 + sleigh.Z * sleigh.Z > 0:  # a point of ell: a circle
        n2 = sleigh.L1**2 + sleigh.Z**2
        rows.append((-sleigh.rho_alpha * sleigh.L1 / n2, -sleigh.rho_alpha * sleigh.Z / n2))
    return np.array([*rows, (0.0, 0.0)])


def worst(sleigh: Sleigh, states: np.ndarray, times=TIMES) -> float:
    got = vec.contact_points(sleigh, states[:, 0], states[:, 1], times)
    out = 0.0
    for i, (w, v) in enumerate(states):
        x, y = exact_solution(sleigh, (w, v, 0.0, 0.0, 0.0)).contact_point(times)
        scale = max(1.0, float(np.hypot(x, y).max()))
        out = max(out, float(np.hypot(got.x[i] - x, got.y[i] - y).max()) / scale)
    return out


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_every_sign_matches_the_scalar_contact_point(case):
    sleigh = sleigh_for(case)
    assert worst(sleigh, states_of(sleigh)) <= RTOL


@pytest.mark.parametrize("name", DEGENERATE)
def test_degenerate_sleighs(name):
    sleigh = DEGENERATE[name]
    assert worst(sleigh, states_of(sleigh, fractions=(1e-6, 0.3, 0.9, 1.5))) <= RTOL


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_matches_dop853(case):
    sleigh = sleigh_for(case)
    states = states_of(sleigh, fractions=(0.5, 0.99, 1.0, 1.6))
    got = vec.contact_points(sleigh, states[:, 0], states[:, 1], TIMES)
    for i, (w, v) in enumerate(states):
        tr = numerical(sleigh, (w, v, 0.0, 0.0, 0.0), TIMES)
        assert tolerance_units(got.x[i], tr.x, rtol=1e-9, atol=1e-9) <= 1.0
        assert tolerance_units(got.y[i], tr.y, rtol=1e-9, atol=1e-9) <= 1.0


def test_times_per_state_long_spans_and_repeated_times():
    sleigh = sleigh_for(SIGN_CASES[5])
    states = states_of(sleigh, fractions=(0.2, 0.95, 2.0))
    rng = np.random.default_rng(1)
    times = np.sort(rng.uniform(0.0, 400.0, (len(states), 50)), axis=1)
    times[:, :3] = 0.0  # repeated times, and t = 0 itself
    times[0, 10:12] = times[0, 10]
    got = vec.contact_points(sleigh, states[:, 0], states[:, 1], times)
    assert np.all(got.x[:, :3] == 0.0) and np.all(got.y[:, :3] == 0.0)
    for i, (w, v) in enumerate(states):
        x, y = exact_solution(sleigh, (w, v, 0.0, 0.0, 0.0)).contact_point(times[i])
        scale = max(1.0, float(np.hypot(x, y).max()))
        assert float(np.hypot(got.x[i] - x, got.y[i] - y).max()) <= 1e-12 * scale


def test_rows_beyond_the_reduced_angle_fall_back():
    """A heading past 2^30 rad (a fast circle for a long time) goes to the scalar path."""
    sleigh = sleigh_for(SIGN_CASES[0])
    states = states_of(sleigh, fractions=(0.5, 3.0))
    times = np.array([0.0, 1.0, 2e9])
    got = vec.contact_points(sleigh, states[:, 0], states[:, 1], times)
    assert got.scalar.any()
    for i in np.flatnonzero(got.scalar):
        x, y = exact_solution(sleigh, (*states[i], 0.0, 0.0, 0.0)).contact_point(times)
        assert np.array_equal(got.x[i], x) and np.array_equal(got.y[i], y)


@given(sleighs(), st.lists(st.floats(0.0, 2.5), min_size=1, max_size=4), st.floats(-3.0, 3.0))
def test_random_sleighs(sleigh, fractions, angle):
    assert worst(sleigh, states_of(sleigh, fractions, angle), np.linspace(0, 15, 61)) <= RTOL


@pytest.mark.parametrize(
    ("t", "error", "match"),
    [
        (np.array([0.0, 2.0, 1.0]), ValueError, "sorted"),
        (np.array([-1.0, 0.0]), ValueError, ">= 0"),
        (np.array([0.0, np.nan]), ValueError, "t must be finite"),
        (np.array([[0.0, 1.0]] * 2), ValueError, "one row per state"),
        (np.array(["a"]), TypeError, "t must be a 1-D or 2-D real array"),
        (np.zeros((1, 1, 1)), TypeError, "t must be a 1-D or 2-D real array"),
    ],
)
def test_bad_times_are_refused_by_name(t, error, match):
    sleigh = sleigh_for(SIGN_CASES[0])
    with pytest.raises(error, match=match):
        vec.contact_points(sleigh, np.array([0.1, 0.2, 0.3]), np.array([0.3, 0.2, 0.1]), t)


def test_empty_input():
    sleigh = sleigh_for(SIGN_CASES[0])
    got = vec.contact_points(sleigh, np.empty(0), np.empty(0), TIMES)
    assert got.x.shape == (0, TIMES.size)
    got = vec.contact_points(sleigh, np.array([0.1]), np.array([0.2]), np.empty(0))
    assert got.x.shape == (1, 0)


def test_scalar_path_without_a_resolved_window_regression():
    """Half a period within a few spans of the passage: the scalar path once took the
    guiding-centre window over the whole period (its error bound saw two grid points), and
    was 2e8 off here; the two methods and DOP853 now agree."""
    J, M = 1.5060504013266962, 1.1126539744168567
    sleigh = Sleigh(J=J, M=M, L1=0.69921875, L2=-0.6 * math.sqrt(J * M), Z=0.0, rho=1.0,
                    alpha=0.8)  # fmt: skip
    state = state_at_energy(sleigh, 0.5 * sleigh.h0, -1.3059331465536628)
    sol = exact_solution(sleigh, (state.omega, state.v1, 0.0, 0.0, 0.0))
    t = np.linspace(0.0, sol.period, 401)
    x, y = sol.contact_point(t)
    got = vec.contact_points(sleigh, np.array([state.omega]), np.array([state.v1]), t)
    tr = numerical(sleigh, (state.omega, state.v1, 0.0, 0.0, 0.0), t)
    assert np.abs(x + 1j * y - (got.x[0] + 1j * got.y[0])).max() <= 1e-13
    assert tolerance_units(x, tr.x, rtol=1e-9, atol=1e-9) <= 1.0
    assert tolerance_units(y, tr.y, rtol=1e-9, atol=1e-9) <= 1.0
