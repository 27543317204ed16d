"""Period, Delta theta, monodromy and limit circles against DOP853 integration."""

from __future__ import annotations

import cmath
import math

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, sleigh_for, tolerance_units

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis import (
    PlanarMotion,
    delta_theta,
    energies_with_rotation,
    exact_solution,
    limit_circles,
    monodromy,
    period,
    state_at_energy,
    zero_circulation_distance,
)


def measured_period(sleigh, state, guess):
    """First return of ``(omega, v1)`` to the ray through the initial point (DOP853)."""

    def cross(t, y):
        return state.omega * y[1] - state.v1 * y[0]

    tr = simulate(sleigh, state, (0.0, 1.5 * guess), events=[cross], dense_output=True)
    for te in tr.events["cross"]:
        om, v1 = tr.evaluate([te])[:2, 0]
        if te > 1e-6 * guess and om * state.omega + v1 * state.v1 > 0:
            return float(te)
    raise AssertionError("no return found")


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
@pytest.mark.parametrize("factor", [0.1, 0.7, 0.99])
def test_period_and_shift_match_integration(case, factor):
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, factor * sleigh.h0, 0.9)
    m = monodromy(sleigh, state)
    assert m.period == pytest.approx(float(period(sleigh, factor * sleigh.h0)), rel=1e-12)
    assert measured_period(sleigh, state, m.period) == pytest.approx(m.period, rel=1e-9)
    end = simulate(sleigh, state, (0.0, m.period), t_eval=[m.period])
    scale = max(1.0, abs(m.delta_theta), math.hypot(m.delta_x, m.delta_y))  # motion's size
    got = [m.delta_theta, m.delta_x, m.delta_y]
    assert tolerance_units(got, [end.theta[0], end.x[0], end.y[0]], atol=1e-9 * scale) <= 1.0
    assert (end.omega[0], end.v1[0]) == pytest.approx((state.omega, state.v1), rel=1e-9, abs=1e-9)


def test_delta_theta_does_not_depend_on_the_initial_point_but_the_shift_does():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.3))
    h = 0.6 * sleigh.h0
    a, b = (monodromy(sleigh, state_at_energy(sleigh, h, ang)) for ang in (0.2, 2.9))
    assert a.delta_theta == pytest.approx(b.delta_theta, rel=1e-13)
    assert math.hypot(a.delta_x - b.delta_x, a.delta_y - b.delta_y) > 1e-2


def test_periodic_motion_closes_after_q_periods():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.0))
    (h,) = energies_with_rotation(sleigh, 3 / 7, delta=0.3 * sleigh.h0, count=1)
    state = state_at_energy(sleigh, float(h), 1.0)
    m = monodromy(sleigh, state)
    assert m.motion is PlanarMotion.ANNULUS_PERIODIC and m.rotation.denominator == 7
    t = 7 * m.period
    end = simulate(sleigh, state, (0.0, t), t_eval=[t])
    assert math.hypot(end.x[0], end.y[0]) < 1e-7
    assert end.theta[0] == pytest.approx(2 * math.pi * m.rotation.numerator, abs=1e-7)


def test_dense_motion_stays_in_the_annulus_about_q():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.3))
    state = state_at_energy(sleigh, 0.5 * sleigh.h0, 1.0)
    m = monodromy(sleigh, state)
    assert m.motion is PlanarMotion.ANNULUS_DENSE
    tr = simulate(sleigh, state, (0.0, 12 * m.period), t_eval=np.linspace(0, 12 * m.period, 6001))
    r = np.abs(tr.x + 1j * tr.y - complex(*m.fixed_point))
    r_in, r_out = m.annulus
    assert r.min() >= r_in - 1e-6 and r.max() <= r_out + 1e-6
    assert r.min() < r_in + 0.05 * (r_out - r_in) and r.max() > r_out - 0.05 * (r_out - r_in)


def test_integer_rotation_drifts_by_the_same_shift_each_period():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.0))
    (h,) = energies_with_rotation(sleigh, 0, delta=0.3 * sleigh.h0, count=1)
    state = state_at_energy(sleigh, float(h), 0.4)
    m = monodromy(sleigh, state)
    assert m.motion is PlanarMotion.UNBOUNDED
    ts = m.period * np.arange(1, 4)
    tr = simulate(sleigh, state, (0.0, ts[-1]), t_eval=ts)
    drift = complex(m.delta_x, m.delta_y) * np.arange(1, 4)
    assert np.max(np.abs(tr.x + 1j * tr.y - drift)) < 1e-7 * abs(drift[-1])


def osculating_centres(sleigh, state, span):
    """Centres ``(x, y) + (v1/omega) (-sin theta, cos theta)`` after ``+-span`` (DOP853)."""
    out = []
    for t in (span, -span):
        tr = simulate(sleigh, state, (0.0, t), t_eval=[t])
        z = tr.x[0] + 1j * tr.y[0]
        out.append((z + 1j * tr.v1[0] / tr.omega[0] * cmath.exp(1j * tr.theta[0]),
                    tr.v1[0] / tr.omega[0], tr.omega[0]))  # fmt: skip
    return out


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
@pytest.mark.parametrize("factor", [1.3, 4.0])
def test_limit_circles_match_long_integration(case, factor):
    sleigh = sleigh_for(case)
    for angle in (0.3, 2.6):
        state = state_at_energy(sleigh, factor * sleigh.h0, angle)
        lc = limit_circles(sleigh, state)
        mu = exact_solution(sleigh, state).consts["mu"]
        (cp, rp, op), (cm, rm, om) = osculating_centres(sleigh, state, 30.0 / mu)
        assert lc.r_plus == pytest.approx(rp, rel=1e-9)
        assert lc.r_minus == pytest.approx(rm, rel=1e-9)
        assert lc.same_direction == (np.sign(op) == np.sign(om))
        assert abs(complex(*lc.centre_plus) - cp) < 1e-8 * max(1.0, lc.distance)
        assert abs(complex(*lc.centre_minus) - cm) < 1e-8 * max(1.0, lc.distance)
        assert lc.distance == pytest.approx(abs(cp - cm), rel=1e-8)


@pytest.mark.slow
@pytest.mark.parametrize("case", SIGN_CASES[::2], ids=case_id)
def test_critical_limit_circles_have_equal_radii_and_match_long_integration(case):
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, sleigh.h0, 2.0)
    lc = limit_circles(sleigh, state)
    assert lc.r_plus == lc.r_minus and lc.same_direction
    # the osculating centre converges like 1/t: average it over its last oscillations
    ends = []
    for t in (4000.0, -4000.0):
        ts = np.linspace(0.9 * t, t, 40001)
        tr = simulate(sleigh, state, (0.0, t), t_eval=ts)
        ends.append(np.mean(tr.x + 1j * tr.y + 1j * lc.r_plus * np.exp(1j * tr.theta)))
    assert lc.distance == pytest.approx(abs(ends[0] - ends[1]), rel=2e-4)
    assert abs(complex(*lc.centre_plus) - ends[0]) < 2e-4 * lc.distance
    assert abs(complex(*lc.centre_minus) - ends[1]) < 2e-4 * lc.distance
    other = limit_circles(sleigh, state_at_energy(sleigh, sleigh.h0, 0.7))
    assert other.distance == pytest.approx(lc.distance, rel=1e-9)  # one homoclinic orbit


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
def test_zero_circulation_closed_form(case):
    sleigh = sleigh_for(case, alpha=0.0)
    expected = zero_circulation_distance(sleigh)
    for h in (0.2, 3.0):  # independent of the energy
        state = state_at_energy(sleigh, h, 0.4 + (case[0] > 0))
        lc = limit_circles(sleigh, state)
        assert lc.distance == pytest.approx(expected, rel=1e-10)
    mu = exact_solution(sleigh, state).consts["mu"]
    (cp, _, _), (cm, _, _) = osculating_centres(sleigh, state, 30.0 / mu)
    assert abs(cp - cm) == pytest.approx(expected, rel=1e-8)


def test_degenerate_limit_circles():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.0))
    # on ell: a relative equilibrium, one circle
    omega = 0.3
    v1 = -(sleigh.L1 * omega + sleigh.rho_alpha) / sleigh.Z
    lc = limit_circles(sleigh, State(omega, v1))
    assert lc.distance == 0.0 and lc.r_plus == lc.r_minus == pytest.approx(v1 / omega)
    # h = h1: one limit motion is straight, no centre
    state = state_at_energy(sleigh, sleigh.h1, -1.0)
    lc = limit_circles(sleigh, state)
    assert lc.distance is None and (math.isinf(lc.r_plus) or math.isinf(lc.r_minus))
    with pytest.raises(ValueError, match="subcritical"):
        limit_circles(sleigh, state_at_energy(sleigh, 0.5 * sleigh.h0, 0.0))
    with pytest.raises(ValueError, match="h < h0"):
        monodromy(sleigh, state_at_energy(sleigh, 2 * sleigh.h0, 0.0))
    assert zero_circulation_distance(Sleigh(J=1, M=1, L1=1, L2=0, Z=0, rho=1, alpha=0)) is None


def test_delta_theta_and_period_refuse_supercritical_energies():
    sleigh = sleigh_for((1.0, 1.0, 1.0, 0.0))
    with pytest.raises(ValueError, match="h0"):
        delta_theta(sleigh, 2 * sleigh.h0)
    with pytest.raises(ValueError, match="h0"):
        period(sleigh, -1.0)


def test_coinciding_critical_energies():
    """h0 = h1 (M L1 + L2 Z = 0) and h0 = h2 (L2 L1 + J Z = 0) are cases, not crashes."""
    s = Sleigh(J=2.5, M=1.2, L1=0.15, L2=0.3, Z=-0.6, rho=1.0, alpha=-0.9)
    assert s.h0 == pytest.approx(s.h1, rel=1e-14)
    lc = limit_circles(s, state_at_energy(s, s.h0, 1.0))
    assert math.isinf(lc.r_plus) and lc.distance is None  # the limit motion is straight
    assert float(delta_theta(s, 0.5 * s.h0)) == 0.0  # and Delta theta vanishes for every h
    s = Sleigh(J=2.5, M=1.2, L1=0.4, L2=0.3, Z=-0.048, rho=1.0, alpha=-0.9)
    assert s.h0 == pytest.approx(s.h2, rel=1e-14)
    state = state_at_energy(s, s.h0, 1.0)
    lc = limit_circles(s, state)
    assert lc.r_plus == lc.r_minus == 0.0  # spinning about the contact point at both ends
    ends = []
    for t in (4000.0, -4000.0):
        tr = simulate(s, state, (0.0, t), t_eval=np.linspace(0.9 * t, t, 40001))
        ends.append(np.mean(tr.x + 1j * tr.y))
    assert lc.distance == pytest.approx(abs(ends[0] - ends[1]), rel=2e-4)
