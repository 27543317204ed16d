"""The paper's checkable claims, each asserted against integration or the closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, sleigh_for

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis import (
    delta_theta,
    equilibria,
    limit_circles,
    period,
    state_at_energy,
    zero_circulation_distance,
)


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_critical_energies_order(case):
    """Section 3: h1, h2 >= h0 (the equilibria on the axes lie on ell)."""
    s = sleigh_for(case)
    assert s.h1 >= s.h0 and s.h2 >= s.h0


@pytest.mark.parametrize("case", SIGN_CASES[::3], ids=case_id)
def test_period_and_delta_theta_diverge_like_inverse_sqrt(case):
    """Section 4: T -> inf and Delta theta = O((h0 - h)^(-1/2)) as h -> h0-, measured by
    integration: T sqrt(h0 - h) and Delta theta sqrt(h0 - h) settle to constants."""
    from test_planar import measured_period

    s = sleigh_for(case)
    gaps = s.h0 * np.array([1e-3, 1e-4, 1e-5])
    T, dth = [], []
    for gap in gaps:
        state = state_at_energy(s, s.h0 - gap, 1.0)
        T.append(measured_period(s, state, float(period(s, s.h0 - gap))))
        dth.append(simulate(s, state, (0.0, T[-1]), t_eval=[T[-1]]).theta[0])
    T, dth = np.array(T), np.array(dth)
    assert np.all(np.diff(T) > 0) and np.all(np.diff(np.abs(dth)) > 0)
    np.testing.assert_allclose(T * np.sqrt(gaps), math.sqrt(2) * math.pi * s.D / math.sqrt(s.E),
                               rtol=1e-8)  # fmt: skip
    scaled = dth * np.sqrt(gaps / s.h0)  # -> -2 pi sign(rho alpha) sqrt(D) P / E
    steps = np.abs(np.diff(scaled))
    assert steps[1] < 0.35 * steps[0]
    slope = np.diff(np.log(np.abs(dth)))[-1] / np.diff(np.log(gaps))[-1]
    assert slope == pytest.approx(-0.5, abs=0.01)


@pytest.mark.parametrize("case", SIGN_CASES[::3], ids=case_id)
def test_three_types_of_reduced_motion(case):
    """Section 3: periodic below h0, homoclinic at h0, heteroclinic above."""
    s = sleigh_for(case)
    below = state_at_energy(s, 0.5 * s.h0, 1.0)
    T = float(period(s, 0.5 * s.h0))
    tr = simulate(s, below, (0.0, T), t_eval=[T])
    assert (tr.omega[0], tr.v1[0]) == pytest.approx((below.omega, below.v1), abs=1e-10)
    (star,) = equilibria(s, s.h0)
    at = state_at_energy(s, s.h0, 1.0)
    for t in (3000.0, -3000.0):
        tr = simulate(s, at, (0.0, t), t_eval=[t])
        assert math.hypot(tr.omega[0] - star.omega, tr.v1[0] - star.v1) < 0.01
    stable, unstable = equilibria(s, 2 * s.h0)
    above = state_at_energy(s, 2 * s.h0, 1.0)
    for t, eq in ((60.0, stable), (-60.0, unstable)):
        tr = simulate(s, above, (0.0, t), t_eval=[t])
        assert math.hypot(tr.omega[0] - eq.omega, tr.v1[0] - eq.v1) < 1e-6


@pytest.mark.parametrize("case", SIGN_CASES[::3], ids=case_id)
def test_critical_limit_circles_have_equal_radius_same_direction(case):
    """Section 4, h = h0: lim v1/omega is the same R at both ends; same direction."""
    s = sleigh_for(case)
    state = state_at_energy(s, s.h0, 2.0)
    lc = limit_circles(s, state)
    assert lc.r_plus == lc.r_minus
    for t in (4000.0, -4000.0):  # v1/omega -> R like 1/t at both ends, from the same side
        tr = simulate(s, state, (0.0, t), t_eval=[t / 4, t])
        err = np.abs(tr.v1 / tr.omega - lc.r_plus)
        assert err[1] < 0.35 * err[0] and err[1] < 1e-2 * abs(lc.r_plus)
        assert np.all(np.sign(tr.omega) == np.sign(lc.omega_plus))
    assert math.isfinite(lc.distance)  # Proposition: the motion at h = h0 is bounded


def test_supercritical_radii_differ():
    """Section 4, h > h0: 'the radii of the limit circles are different'."""
    s = sleigh_for((-1.0, -1.0, 1.0, 0.0))
    lc = limit_circles(s, state_at_energy(s, 3 * s.h0, 1.0))
    assert abs(abs(lc.r_plus) - abs(lc.r_minus)) > 0.1


def test_no_line_of_equilibria_is_harmonic():
    """Section 3: Z = L1 = 0 gives simple harmonic motion of period 2 pi sqrt(D)/|rho alpha|."""
    s = Sleigh(J=2.0, M=1.5, L1=0.0, L2=0.4, Z=0.0, rho=1.3, alpha=0.7)
    T = 2 * math.pi * math.sqrt(s.D) / abs(s.rho_alpha)
    t = np.linspace(0.0, 3 * T, 601)
    tr = simulate(s, State(0.8, -0.3), (0.0, t[-1]), t_eval=t)
    w = 2 * math.pi / T
    basis = np.column_stack([np.cos(w * t), np.sin(w * t)])
    for series in (tr.omega, tr.v1):
        coef = np.linalg.lstsq(basis, series, rcond=None)[0]
        assert np.max(np.abs(basis @ coef - series)) < 1e-10


def test_large_energy_tends_to_zero_circulation_distance():
    """Remark after (complex_deltas): h -> inf reduces to the zero-circulation formula."""
    s = sleigh_for((-1.0, 1.0, 1.0, 0.0))
    target = zero_circulation_distance(s)
    gaps = []
    for factor in (1e2, 1e4):
        d = limit_circles(s, state_at_energy(s, factor * s.h0, 1.0)).distance
        gaps.append(abs(d - target) / target)
    assert gaps[1] < gaps[0] / 5 and gaps[1] < 1e-2


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_sign_of_delta_theta(case):
    """Errata E23: Delta theta has the sign of -sign(rho alpha) (M L1 + L2 Z)."""
    s = sleigh_for(case)
    h = 0.5 * s.h0
    T = float(period(s, h))
    end = simulate(s, state_at_energy(s, h, 0.3), (0.0, T), t_eval=[T])
    expected = -np.sign(s.rho_alpha) * np.sign(s.M * s.L1 + s.L2 * s.Z)
    assert np.sign(end.theta[0]) == expected == np.sign(float(delta_theta(s, h)))
