"""analysis.vectorised.limit_radii and centre_distances against region, limit_circles
(the scalar analysis: path quadrature and QAWF tails) and DOP853.

Radii are compared as directions ``arctan r`` of the limit point ``(omega, v1)``: near ``h1``
the limit has ``omega ~ 0`` and ``r`` is ill-conditioned in any method, near ``h2`` its
curvature ``1 / r`` is; the direction is neither.
"""

from __future__ import annotations

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, numerical, sleigh_for
from conftest import sleighs
from hypothesis import given
from hypothesis import strategies as st
from test_vectorised import DEGENERATE, spread_states

from hydrosleigh.analysis import analyze, region, state_at_energy
from hydrosleigh.analysis import vectorised as vec

FRACTIONS = (0.5, 1.0, 1.0 + 1e-12, 1.3, 2.0, 5.0)


def curvature(r):
    with np.errstate(divide="ignore"):
        return 1.0 / np.asarray(r, dtype=float)


def direction_gap(r, s) -> float:
    """Angle between the lines of slopes ``r`` and ``s`` (``v1 / omega``), in ``[0, pi/2]``."""
    d = abs(float(np.arctan(r) - np.arctan(s)))
    return min(d, np.pi - d)


def assert_as_region(sleigh, states):
    got = vec.limit_radii(sleigh, states[:, 0], states[:, 1])
    for i, (w, v) in enumerate(states):
        reg = region(sleigh, (w, v))
        for value, want in ((got.r_plus[i], reg.r_plus), (got.r_minus[i], reg.r_minus)):
            if want is None:
                assert np.isnan(value)
            elif got.scalar[i] or np.isinf(want) or want == 0.0:
                assert value == want
            else:
                assert direction_gap(value, want) <= 1e-13


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_every_sign(case):
    sleigh = sleigh_for(case)
    states = [spread_states(sleigh, fractions=FRACTIONS)]
    for level in (sleigh.h1, sleigh.h2):  # a limit on an axis: exactly, by region
        states.append([[s.omega, s.v1] for s in (state_at_energy(sleigh, f * level, 0.4)
                                                 for f in (1.0, 1.0 + 1e-9))])  # fmt: skip
    assert_as_region(sleigh, np.vstack(states))


@pytest.mark.parametrize("name", DEGENERATE)
def test_degenerate_sleighs(name):
    sleigh = DEGENERATE[name]
    assert_as_region(sleigh, spread_states(sleigh, fractions=FRACTIONS))


@given(sleighs(), st.lists(st.floats(0.0, 6.0), min_size=1, max_size=5), st.floats(-3, 3))
def test_random_sleighs(sleigh, fractions, angle):
    unit = sleigh.h0 if 0.0 < sleigh.h0 < np.inf else 1.0
    rows = [state_at_energy(sleigh, f * unit, angle + f) for f in fractions]
    assert_as_region(sleigh, np.array([[s.omega, s.v1] for s in rows]))


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_the_limit_of_an_integration(case):
    """DOP853 run long enough for the state to settle: ``omega / v1`` there is ``1 / r+``."""
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, 1.6 * sleigh.h0, 0.9)
    got = vec.limit_radii(sleigh, np.array([state.omega]), np.array([state.v1]))
    t = np.linspace(0.0, 80.0, 161)
    tr = numerical(sleigh, (state.omega, state.v1, 0.0, 0.0, 0.0), t)
    assert tr.omega[-1] / tr.v1[-1] == pytest.approx(curvature(got.r_plus[0]), abs=1e-9)


def assert_distances_as_analyze(sleigh, states):
    got = vec.centre_distances(sleigh, states[:, 0], states[:, 1])
    radii = vec.limit_radii(sleigh, states[:, 0], states[:, 1])
    for i, (w, v) in enumerate(states):
        want = analyze(sleigh, (w, v))["centre_distance"]
        if want is None:
            assert np.isnan(got.distance[i])
            continue
        scale = max(1.0, want, *(abs(r) for r in (radii.r_plus[i], radii.r_minus[i])
                                 if np.isfinite(r)))  # fmt: skip
        assert abs(got.distance[i] - want) <= 1e-10 * scale


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_centre_distances_every_sign(case):
    sleigh = sleigh_for(case)
    assert_distances_as_analyze(sleigh, spread_states(sleigh, fractions=(0.5, 1.0, 1.3, 2.0)))


@pytest.mark.parametrize("name", DEGENERATE)
def test_centre_distances_degenerate_sleighs(name):
    sleigh = DEGENERATE[name]
    assert_distances_as_analyze(sleigh, spread_states(sleigh, fractions=(0.5, 1.3, 3.0)))


@given(sleighs(), st.lists(st.floats(1.05, 6.0), min_size=1, max_size=3), st.floats(-3, 3))
def test_centre_distances_random_sleighs(sleigh, fractions, angle):
    unit = sleigh.h0 if 0.0 < sleigh.h0 < np.inf else 1.0
    rows = [state_at_energy(sleigh, f * unit, angle + f) for f in fractions]
    assert_distances_as_analyze(sleigh, np.array([[s.omega, s.v1] for s in rows]))


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_centre_distance_of_an_integration(case):
    """The osculating centres of a DOP853 run forwards and backwards, against the distance."""
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, 1.6 * sleigh.h0, 0.9)
    got = vec.centre_distances(sleigh, np.array([state.omega]), np.array([state.v1]))
    centres = []
    for end in (60.0, -60.0):
        t = np.linspace(0.0, end, 241)
        tr = numerical(sleigh, (state.omega, state.v1, 0.0, 0.0, 0.0), t)
        z = tr.x[-1] + 1j * tr.y[-1]
        centres.append(z + 1j * (tr.v1[-1] / tr.omega[-1]) * np.exp(1j * tr.theta[-1]))
    assert abs(centres[0] - centres[1]) == pytest.approx(got.distance[0], rel=1e-8)


def test_bad_input_is_refused_by_name():
    sleigh = sleigh_for(SIGN_CASES[0])
    for fn in (vec.limit_radii, vec.centre_distances):
        with pytest.raises(ValueError, match="omega must be finite"):
            fn(sleigh, np.array([np.nan]), np.array([0.1]))
        with pytest.raises(TypeError, match="params"):
            fn(np.zeros((2, 5)), np.array([0.1]), np.array([0.1]))
