"""The contact point in bounded work (analysis/path.py): against DOP853, at any time, and
the work budget."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, numerical, sleigh_for
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hydrosleigh import Sleigh, State
from hydrosleigh.analysis import exact_solution, monodromy, state_at_energy
from hydrosleigh.analysis import path as path_module
from hydrosleigh.dynamics import energy

NEAR = (1 - 1e-12, 1 - 1e-9, 1.0, 1 + 1e-9, 1 + 1e-12)


def _signed(zero: bool = True):
    mag = st.floats(0.05, 2.0)
    out = st.one_of(mag, mag.map(lambda x: -x))
    return st.one_of(st.just(0.0), out) if zero else out


def _away_from_equilibria(sleigh, state):
    """DOP853 cannot follow a start within ~1e-6 of an unstable equilibrium."""
    s0 = sleigh.L1 * state.omega + sleigh.Z * state.v1 + sleigh.rho_alpha
    size = (abs(sleigh.L1) + abs(sleigh.Z)) * (abs(state.omega) + abs(state.v1))
    return abs(s0) > 1e-6 * (size + abs(sleigh.rho_alpha))


@settings(max_examples=40)
@given(
    J=st.floats(0.3, 3.0), M=st.floats(0.3, 3.0), L2r=st.floats(-0.9, 0.9),
    L1=_signed(), Z=_signed(), alpha=_signed(),
    factor=st.one_of(st.floats(0.01, 5.0), st.sampled_from(NEAR)),
    angle=st.floats(-math.pi, math.pi),
)  # fmt: skip
def test_contact_point_matches_integration(J, M, L2r, L1, Z, alpha, factor, angle):
    """Generated parameters of every sign, with and without L2, in every regime; the times
    reach well into the guiding-centre windows."""
    sleigh = Sleigh(J=J, M=M, L1=L1, L2=L2r * math.sqrt(J * M), Z=Z, rho=1.0, alpha=alpha)
    h = factor * sleigh.h0 if 0 < sleigh.h0 < math.inf else factor / 4
    base = state_at_energy(sleigh, h, angle)
    state = State(base.omega, base.v1, theta=0.4, x=-1.0, y=0.5)
    assume(_away_from_equilibria(sleigh, state))
    t = np.linspace(0.0, 120.0, 241)
    x, y = exact_solution(sleigh, state).contact_point(t)
    tr = numerical(sleigh, state, t, rtol=1e-13, atol=1e-15)
    err = np.abs(x + 1j * y - (tr.x + 1j * tr.y))
    # DOP853's own error over 120 time units reaches a few 1e-10 on fast sleighs (small D)
    assert np.max(err) <= 1e-9 * (1.0 + np.max(np.abs(tr.x + 1j * tr.y)))


def complex_point(sol, t):
    """The contact point ``x + i y`` of an exact solution at the times ``t``."""
    x, y = sol.contact_point(t)
    return x + 1j * y


@pytest.mark.slow
@pytest.mark.parametrize("factor", NEAR)
def test_contact_point_deep_in_the_windows(factor):
    """Near h0, 2000 time units (a hundred turns beyond the quadrature) against DOP853.

    Here DOP853 is the side that is off: against an mpmath Taylor-series integration (32
    digits) of the same start, the closed form is within 3.5e-13 of ``max |z|`` at
    ``h0 (1 - 1e-12)`` and DOP853 (rtol 1e-13 or 2.3e-14 alike) 1.2e-9. Near h0 the motion
    shears: ``|dz/dh|`` reaches 6e5 by t = 2000, so the energy DOP853 loses to rounding (20
    to 50 eps) moves its path by up to ``max |H - H0| max |dz/dh|`` (9e-9 here), whatever the
    CPU's rounding. The bound is that, measured, plus DOP853's tolerance-level 1e-9.
    """
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.3))
    h = factor * sleigh.h0
    state = state_at_energy(sleigh, h, 1.1)
    sol = exact_solution(sleigh, state)
    assert sol.path.windows  # the far part is the series, not quadrature
    t = np.linspace(0.0, 2000.0, 401)
    z = complex_point(sol, t)
    tr = numerical(sleigh, state, t, rtol=1e-13, atol=1e-15)
    H = energy(tr.omega, tr.v1, sleigh.J, sleigh.M, sleigh.L2)
    drift = np.max(np.abs(H - H[0]))
    dh = 1e-13 * h  # ~500 eps: far above the rounding of state_at_energy, still linear
    shear = max(np.max(np.abs(complex_point(exact_solution(sleigh, state_at_energy(
        sleigh, h + d, 1.1)), t) - z)) / dh for d in (dh, -dh))  # fmt: skip
    zn = tr.x + 1j * tr.y
    assert np.max(np.abs(z - zn)) < 1e-9 * np.max(np.abs(zn)) + drift * shear


@pytest.mark.parametrize("case", SIGN_CASES[::2], ids=case_id)
@pytest.mark.parametrize("factor", [1e-12, 0.7, *NEAR, 3.0])
def test_work_does_not_grow_with_time(case, factor):
    """The path's panels are fixed when it is built: far times cost no quadrature."""
    sleigh = sleigh_for(case)
    sol = exact_solution(sleigh, state_at_energy(sleigh, factor * sleigh.h0, 2.0))
    panels = sol.path.edges.size - 1
    assert panels < 2000
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(path_module, "MAX_PANELS", 0)  # any further quadrature would raise
        far = np.array([-1e12, -3e7, 5e6, 1e12])
        x, y = sol.contact_point(far)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y))


def _needed(message: str) -> int:
    return int(re.search(r"needs (\d+) Gauss-Legendre panels", message).group(1))


@settings(max_examples=25)
@given(
    case=st.sampled_from(SIGN_CASES),
    factor=st.one_of(st.floats(1e-9, 6.0), st.sampled_from(NEAR)),
    budget=st.integers(0, 400),
)
def test_budget_refusal_names_the_budget_and_is_exact(case, factor, budget):
    """Below the work it needs, a path is refused before any quadrature, with the count and
    the name of the budget; at exactly that count it is built."""
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, factor * sleigh.h0, 1.3)
    needed = exact_solution(sleigh, state).path.edges.size - 1
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(path_module, "MAX_PANELS", budget)
        if needed > budget:
            with pytest.raises(ValueError, match="MAX_PANELS") as err:
                exact_solution(sleigh, state).contact_point([0.0])
            assert _needed(str(err.value)) in (needed - 1, needed)  # t = 0 may split one
        mp.setattr(path_module, "MAX_PANELS", needed)
        x, _ = exact_solution(sleigh, state).contact_point([0.0, 1e9])
        assert np.all(np.isfinite(x))


@settings(max_examples=25)
@given(span=st.floats(1.0, 1e9), sign=st.sampled_from([1.0, -1.0]))
def test_budget_refusal_over_spans_when_the_heading_is_a_quadrature(span, sign):
    """Z and L1 ~ 1e-9: no accurate primitive, so the work grows with the span, and a span
    past the budget is refused (before the quadrature that would exceed it) rather than
    integrated for hours. The work: ``needed`` panels of the path, and the heading at their
    12 nodes each, one quadrature of as many panels again plus a panel per node (its grid
    takes the nodes as edges; one fewer if the last node rounds below a panel's end)."""
    sleigh = Sleigh(J=1.0, M=1.5, L1=1e-9, L2=1e-9, Z=1e-9, rho=1.0, alpha=0.0)
    sol = exact_solution(sleigh, state_at_energy(sleigh, 4.0, 0.0))
    assert not sol.primitive_is_accurate
    needed = math.ceil(span * 8.0 * sol.rates() / math.pi)
    work = needed * (1 + path_module.GL_NODES.size)
    assume(work != 10_001)  # refused or not as the last node rounds
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(path_module, "MAX_PANELS", 10_000)
        if work > 10_000:
            with pytest.raises(ValueError, match=r"MAX_PANELS = 10000; raise it"):
                sol.contact_point([sign * span])
        else:
            assert np.isfinite(sol.contact_point([sign * span])[0][0])


def test_non_finite_times_are_refused():
    sol = exact_solution(sleigh_for((1.0, 1.0, 1.0, 0.0)), (0.3, 0.2))
    for bad in (math.inf, -math.inf, math.nan):
        with pytest.raises(ValueError, match="finite"):
            sol.contact_point([0.0, bad])


@pytest.mark.parametrize("L2", [0.0, 0.3, -0.5])
@pytest.mark.parametrize("h", [0.3, 40.0])
def test_zero_coupling_shift_in_closed_form(L2, h):
    """Z = L1 = 0: the Bessel form of the shift per period against DOP853 and quadrature."""
    sleigh = Sleigh(J=2.5, M=1.2, L1=0.0, L2=L2, Z=0.0, rho=1.0, alpha=-0.9)
    state = state_at_energy(sleigh, h, 0.4)
    sol = exact_solution(sleigh, state)
    T = sol.period
    tr = numerical(sleigh, state, np.linspace(0.0, T, 2001), rtol=1e-13, atol=1e-15)
    dz = sol.period_shift
    assert abs(dz - complex(tr.x[-1], tr.y[-1])) < 1e-11 * abs(dz)
    assert abs(dz - sol.path.period_shift) < 1e-13 * abs(dz)


def test_zero_coupling_monodromy_costs_nothing_at_huge_energy():
    sleigh = Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.3, Z=0.0, rho=1.0, alpha=-0.9)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(path_module, "MAX_PANELS", 0)
        m = monodromy(sleigh, state_at_energy(sleigh, 1e14, 0.3))
    assert m.delta_theta == 0.0 and math.isfinite(m.delta_x) and m.annulus is None


def test_relative_equilibria_and_rest_in_closed_form_at_any_time():
    sleigh = sleigh_for((1.0, -1.0, 1.0, 0.3))
    omega = 0.5
    v1 = -(sleigh.L1 * omega + sleigh.rho_alpha) / sleigh.Z
    sol = exact_solution(sleigh, State(omega, v1, theta=0.3, x=1.0, y=-2.0))
    t = np.array([0.0, 1e-9, 3.0, 1e8])
    x, y = sol.contact_point(t)
    centre = complex(1.0, -2.0) + 1j * (v1 / omega) * np.exp(0.3j)
    np.testing.assert_allclose(np.abs(x + 1j * y - centre), abs(v1 / omega), rtol=1e-14)
    tr = numerical(sleigh, State(omega, v1, theta=0.3, x=1.0, y=-2.0), t[:3])
    np.testing.assert_allclose(x[:3] + 1j * y[:3], tr.x + 1j * tr.y, atol=1e-12)
    rest = exact_solution(sleigh, State(0.0, 0.0, x=2.0, y=3.0))
    assert rest.contact_point([1e300]) == (2.0, 3.0)
