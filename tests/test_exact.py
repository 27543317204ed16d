"""The closed-form solution of the reduced system against DOP853 (rtol 1e-12)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from cases import SIGN_CASES, case_id, numerical, sleigh_for, tolerance_units
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st

from hydrosleigh import Sleigh, State, simulate
from hydrosleigh.analysis import Regime, exact_solution, state_at_energy

NAMES = ("omega", "v1", "theta", "x", "y")
ENERGY_FACTORS = (0.05, 0.6, 1 - 1e-9, 1.0, 1 + 1e-9, 1.3, 4.0)


def _compare(sleigh, state, t_end=25.0, n=251, **tolerances):
    t = np.linspace(0.0, t_end, n)
    exact = exact_solution(sleigh, state).evaluate(t)
    num = numerical(sleigh, state, t, **tolerances)
    return max(tolerance_units(exact[i], getattr(num, k)) for i, k in enumerate(NAMES))


@pytest.mark.parametrize("case", SIGN_CASES, ids=case_id)
@pytest.mark.parametrize("factor", ENERGY_FACTORS)
def test_closed_form_matches_integration(case, factor):
    sleigh = sleigh_for(case)
    for angle in (0.4, 2.2, -2.0):
        base = state_at_energy(sleigh, factor * sleigh.h0, angle)
        state = State(base.omega, base.v1, theta=0.3, x=-0.2, y=0.5)
        assert _compare(sleigh, state) <= 1.0


@pytest.mark.parametrize("case", SIGN_CASES[::3], ids=case_id)
def test_closed_form_backwards_in_time(case):
    sleigh = sleigh_for(case)
    state = state_at_energy(sleigh, 1.6 * sleigh.h0, 1.0)
    t = np.linspace(0.0, -20.0, 201)
    exact = exact_solution(sleigh, state).evaluate(t)
    num = simulate(sleigh, state, (0.0, -20.0), t_eval=t)
    assert max(tolerance_units(exact[i], getattr(num, k)) for i, k in enumerate(NAMES)) <= 1.0


def _signed(zero: bool = True):
    """Either sign, magnitude in [0.05, 2], or exactly 0 (a degenerate case)."""
    mag = st.floats(0.05, 2.0)
    out = st.one_of(mag, mag.map(lambda x: -x))
    return st.one_of(st.just(0.0), out) if zero else out


@settings(max_examples=60)
@given(
    J=st.floats(0.3, 3.0), M=st.floats(0.3, 3.0), L2r=st.floats(-0.9, 0.9),
    L1=_signed(), Z=_signed(), alpha=_signed(),
    factor=st.one_of(st.floats(0.01, 5.0), st.sampled_from([1 - 1e-9, 1.0, 1 + 1e-9])),
    angle=st.floats(-math.pi, math.pi),
)  # fmt: skip
# found by a local run: DOP853 off by 6.5e-8 next to the equilibria (tests/cases.numerical)
@example(J=0.3125, M=0.3125, L2r=-0.875, L1=1.0, Z=-1.0, alpha=0.0, factor=4.0, angle=0.0)
def test_closed_form_random_parameters(J, M, L2r, L1, Z, alpha, factor, angle):
    sleigh = Sleigh(J=J, M=M, L1=L1, L2=L2r * math.sqrt(J * M), Z=Z, rho=1.0, alpha=alpha)
    h = factor * sleigh.h0 if 0 < sleigh.h0 < math.inf else factor / 4
    state = state_at_energy(sleigh, h, angle)
    # DOP853 cannot follow a start within ~1e-6 of an unstable equilibrium (its own local
    # errors outgrow the offset); the closed form can (test_states_next_to_equilibria...)
    s0 = sleigh.L1 * state.omega + sleigh.Z * state.v1 + sleigh.rho_alpha
    size = (abs(sleigh.L1) + abs(sleigh.Z)) * (abs(state.omega) + abs(state.v1))
    assume(abs(s0) > 1e-6 * (size + abs(sleigh.rho_alpha)))
    assert _compare(sleigh, state, t_end=10.0, n=51) <= 1.0


def test_near_degenerate_parameters_stay_accurate():
    """``L1, Z ~ 1e-9``: the primitive of omega is ill-conditioned; quadrature takes over."""
    sleigh = Sleigh(J=1.0, M=1.5, L1=1e-9, L2=1e-9, Z=1e-9, rho=1.0, alpha=0.0)
    assert _compare(sleigh, state_at_energy(sleigh, 4.0, 0.0), t_end=10.0, n=51) <= 1.0
    sleigh = Sleigh(J=1.0, M=1.5, L1=0.0, L2=0.0, Z=1e-9, rho=1.0, alpha=-0.7)
    assert _compare(sleigh, state_at_energy(sleigh, 0.3, 0.5), t_end=10.0, n=51) <= 1.0


@pytest.mark.parametrize(
    "params",
    [
        {"alpha": 0.0},  # no circulation: h0 = h1 = h2 = 0
        {"Z": 0.0},  # h1 infinite
        {"L1": 0.0},  # h2 infinite
        {"Z": 0.0, "L1": 0.0},  # no line of equilibria: harmonic motion
    ],
    ids=["alpha=0", "Z=0", "L1=0", "Z=L1=0"],
)
@pytest.mark.parametrize("L2", [0.0, 0.3])
def test_degenerate_parameters(params, L2):
    base = {"J": 2.5, "M": 1.2, "L1": 0.4, "L2": L2, "Z": -0.6, "rho": 1.0, "alpha": -0.9}
    sleigh = Sleigh(**{**base, **params})
    for state in (State(0.3, -0.7), State(-1.1, 0.2), State(0.0, 2.0)):
        assert _compare(sleigh, state) <= 1.0


def test_rest_equilibrium_and_uniform_cases():
    sleigh = sleigh_for((1.0, 1.0, 1.0, 0.3))
    rest = exact_solution(sleigh, State(0.0, 0.0, theta=0.4, x=1.0, y=2.0))
    assert rest.kind == "rest"
    np.testing.assert_array_equal(rest.evaluate([0.0, 5.0])[3:], [[1.0, 1.0], [2.0, 2.0]])
    # a point of ell: the contact point runs on a circle of radius |v1/omega|
    omega = 0.5
    v1 = -(sleigh.L1 * omega + sleigh.rho_alpha) / sleigh.Z
    eq = exact_solution(sleigh, State(omega, v1))
    assert eq.kind == "equilibrium"
    assert _compare(sleigh, State(omega, v1), t_end=5.0) <= 1.0
    x, y = eq.contact_point(np.linspace(0, 30, 300))
    centre = 1j * v1 / omega
    assert np.allclose(np.abs(x + 1j * y - centre), abs(v1 / omega), rtol=1e-12)
    uniform = Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.3, Z=0.0, rho=1.0, alpha=0.0)
    assert exact_solution(uniform, State(0.2, 0.9)).kind == "uniform"
    assert _compare(uniform, State(0.2, 0.9)) <= 1.0


@pytest.mark.parametrize("factor", [1 - 1e-12, 1 + 1e-12])
def test_within_1e_12_of_h0(factor):
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.2))
    state = state_at_energy(sleigh, factor * sleigh.h0, 2.5)
    sol = exact_solution(sleigh, state)
    assert sol.regime in (Regime.SUBCRITICAL, Regime.SUPERCRITICAL)
    assert _compare(sleigh, state, t_end=40.0) <= 1.0


def test_exactly_critical_is_critical():
    sleigh = sleigh_for((1.0, -1.0, 1.0, 0.0))
    state = state_at_energy(sleigh, sleigh.h0, 0.5)
    assert exact_solution(sleigh, state).regime is Regime.CRITICAL


def test_initial_point_close_to_an_equilibrium():
    """The heteroclinic through a point 1e-4 from the repeller (it lingers there)."""
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.3))
    from hydrosleigh.analysis import equilibria

    h = 2.0 * sleigh.h0
    _, repeller = equilibria(sleigh, h)
    state = State(repeller.omega * (1 + 1e-4), repeller.v1)
    assert _compare(sleigh, state, t_end=60.0, n=601) <= 1.0


def test_heading_is_continuous():
    sleigh = sleigh_for((-1.0, 1.0, -1.0, 0.3))
    sol = exact_solution(sleigh, state_at_energy(sleigh, 0.9 * sleigh.h0, 1.0))
    t = np.linspace(0.0, 200.0, 200001)
    theta = sol.heading(t)
    om, _ = sol.velocities(t)
    assert np.max(np.abs(np.diff(theta))) <= 1.01 * np.max(np.abs(om)) * (t[1] - t[0])


def test_simulate_exact_method_returns_the_same_type():
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.2))
    t = np.linspace(0.0, 20.0, 101)
    ex = simulate(sleigh, (0.1, 0.8), (0.0, 20.0), method="exact", t_eval=t)
    num = simulate(sleigh, (0.1, 0.8), (0.0, 20.0), t_eval=t)
    assert type(ex) is type(num) and ex.method == "exact"
    for k in NAMES:
        assert tolerance_units(getattr(ex, k), getattr(num, k)) <= 1.0
    assert tolerance_units(ex.evaluate([3.3])[:, 0], num.evaluate([3.3])[:, 0]) <= 1.0
    with pytest.raises(ValueError, match="events"):
        simulate(sleigh, (0.1, 0.8), (0.0, 1.0), method="exact", events=["v1_zero"])
    with pytest.raises(ValueError, match="reduced"):
        simulate(sleigh, (0.1, 0.8), (0.0, 1.0), method="exact", system="constrained")


@pytest.mark.parametrize("factor", [1 - 1e-14, 1 - 1e-12, 1.0, 1 + 1e-14, 1 + 1e-12])
def test_heading_starts_at_theta0_and_matches_the_integral_of_omega(factor):
    """Near h0 the primitive is checked against Gauss-Legendre quadrature of omega itself."""
    from hydrosleigh.analysis.exact import integrate_along

    sleigh = Sleigh(J=1.3, M=0.8, L1=0.7, L2=0.3, Z=-0.5, rho=1.0, alpha=-0.4)
    t = np.linspace(-60.0, 60.0, 121)
    for angle in np.linspace(-3.0, 3.0, 13):
        base = state_at_energy(sleigh, factor * sleigh.h0, angle)
        state = State(base.omega, base.v1, theta=0.7, x=-1.0, y=2.0)
        sol = exact_solution(sleigh, state)
        assert sol.heading(np.zeros(1))[0] == pytest.approx(0.7, abs=1e-15)
        assert sol.contact_point(np.zeros(1)) == (pytest.approx(-1.0), pytest.approx(2.0))
        by_quadrature = 0.7 + integrate_along(sol, 0.0, t, sol._omega).real
        # 1e-9 relative to the size of the turn (the passage time through the fast excursion
        # is conditioned like 1/s near h0, which limits both routes alike)
        scale = np.max(np.abs(by_quadrature))
        np.testing.assert_allclose(sol.heading(t), by_quadrature, rtol=0, atol=1e-9 * scale)


def test_states_next_to_equilibria_are_finite():
    """A subnormal distance to ell, and 1e-10 from the double equilibrium at h0."""
    sleigh = Sleigh(J=1.0, M=1.0, L1=0.0, L2=0.0, Z=1.0, rho=1.0, alpha=0.0)
    sol = exact_solution(sleigh, State(1.0, 1e-309))
    assert np.all(np.isfinite(sol.evaluate(np.array([0.0, 1.0, 50.0]))))
    sleigh = sleigh_for((-1.0, -1.0, 1.0, 0.3))
    from hydrosleigh.analysis import equilibria

    (star,) = equilibria(sleigh, sleigh.h0)
    sol = exact_solution(sleigh, State(star.omega * (1 + 1e-10), star.v1))
    assert sol.heading(np.zeros(1))[0] == pytest.approx(0.0, abs=1e-15)
    assert np.all(np.isfinite(sol.evaluate(np.linspace(-100, 100, 11))))


def _mpmath_reference(sleigh, state, t_end):
    """25-digit Taylor integration (mpmath.odefun) of the reduced system with reconstruction."""
    import mpmath as mp

    mp.mp.dps = 25
    J, M, L1, L2, Z, a = (mp.mpf(x) for x in sleigh.reduced_args)
    D = J * M - L2**2

    def f(t, y):
        s = (L1 * y[0] + Z * y[1] + a) / D
        return [s * (L2 * y[0] - M * y[1]), s * (J * y[0] - L2 * y[1]), y[0],
                y[1] * mp.cos(y[2]), y[1] * mp.sin(y[2])]  # fmt: skip

    sol = mp.odefun(f, 0, [mp.mpf(state.omega), mp.mpf(state.v1), 0, 0, 0])
    return np.array([float(v) for v in sol(t_end)])


NEAR = {"J": 1.3, "M": 0.8, "L1": 0.7, "L2": 0.3, "Z": -0.5}


@pytest.mark.parametrize(
    ("params", "factor", "angle", "t_end"),
    [
        ({**NEAR, "alpha": -0.4}, 1 - 1e-14, -3.0, 10.0),
        ({**NEAR, "alpha": 0.4}, 1 - 1e-14, 1.0, 10.0),
        ({**NEAR, "alpha": -0.4}, 1 + 1e-14, 2.0, 10.0),
        ({"J": 1.7, "M": 0.14, "L1": -2.55, "L2": -0.42, "Z": 4.28, "alpha": 0.0}, 3.0, 2.2, 1.0),
    ],
)
def test_closed_form_against_25_digit_integration(params, factor, angle, t_end):
    """Beyond DOP853's reach: within 1e-14 of h0 the closed form is right to ~1e-14."""
    sleigh = Sleigh(rho=1.0, **params)
    h = factor * sleigh.h0 if sleigh.h0 > 0 else factor
    state = state_at_energy(sleigh, h, angle)
    exact = exact_solution(sleigh, state).evaluate(np.array([t_end]))[:, 0]
    reference = _mpmath_reference(sleigh, state, t_end)
    np.testing.assert_allclose(exact, reference, rtol=0, atol=2e-14)
