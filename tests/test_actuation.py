"""The actuated, dissipative reduced system: today's trajectory without terms, the energy
balance, the equations derived with sympy, and bad input."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
import sympy as sp
from conftest import sleighs
from hypothesis import given
from hypothesis import strategies as st

from hydrosleigh import Sleigh, simulate
from hydrosleigh.analysis.swimming import energy_balance
from hydrosleigh.dynamics import Actuation, Drag, MovingMass, actuated_rhs

START = (0.3, -0.2, 0.1, 0.0, 0.0)
MASS = MovingMass(0.5, centre=(0.3, 0.1), stroke=(0.1, 0.4), frequency=0.5, phase=0.7)
GAIT = {"rotor_inertia": 0.3, "amplitude": 1.0, "frequency": 0.5}


def test_no_terms_give_todays_trajectory(reference_sleigh):
    plain = simulate(reference_sleigh, START, (0.0, 30.0))
    for actuation, drag in [(Actuation(), None), (Actuation(rotor_inertia=0.3), Drag()),
                            (Actuation(rotor_inertia=0.3, law="sine", amplitude=0.0,
                                       frequency=1.0, bias=2.0), None),
                            (Actuation(moving_mass=MovingMass(0.0, stroke=(1, 1))),
                             None)]:  # fmt: skip
        run = simulate(reference_sleigh, START, (0.0, 30.0), actuation=actuation, drag=drag,
                       t_eval=plain.t)  # fmt: skip
        for name in ("omega", "v1", "theta", "x", "y"):
            np.testing.assert_allclose(getattr(run, name), getattr(plain, name), rtol=0,
                                       atol=1e-11, err_msg=name)  # fmt: skip
        assert np.all(run.extra["actuator_power"] == 0.0)


@pytest.mark.parametrize("drag", [Drag(0.3, 0.8), Drag(0.0, 0.5, c_omega2=0.2, c_v2=0.4,
                                                       c_rotor=0.5)])  # fmt: skip
def test_drag_alone_dissipates_the_energy(reference_sleigh, drag):
    run = simulate(reference_sleigh, START, (0.0, 40.0), drag=drag)
    balance = energy_balance(run)
    energy0 = run.extra["energy"][0]
    assert balance["max_residual"] <= 1e-10 * energy0
    assert balance["actuator_work"] == 0.0
    assert run.extra["energy"][-1] < 0.5 * energy0  # it decays, as much as dissipated
    assert balance["dissipated_energy"] == pytest.approx(energy0 - run.extra["energy"][-1],
                                                         rel=1e-9)  # fmt: skip


def _samples(n: int = 16, period: float = 2.0) -> np.ndarray:
    t = np.linspace(0.0, period, n + 1)
    w = 2 * math.pi / period
    return np.c_[t, np.sin(w * t) + 0.3 * np.cos(2 * w * t) - 0.3]


@pytest.mark.parametrize(
    "actuation",
    [
        Actuation(law="sine", **GAIT),
        pytest.param(
            Actuation(law="square", sharpness=2.0, thrust=0.05, **GAIT), marks=pytest.mark.slow
        ),
        pytest.param(
            Actuation(rotor_inertia=0.3, law="samples", samples=_samples()), marks=pytest.mark.slow
        ),
        Actuation(law="sine", moving_mass=MASS, **GAIT),
    ],
    ids=["sine", "square+thrust", "samples", "sine+moving mass"],
)
def test_actuated_balance_closes_over_100_periods(reference_sleigh, actuation):
    run = simulate(reference_sleigh, START, (0.0, 100 * 2.0), actuation=actuation,
                   drag=Drag(0.3, 0.8, c_v2=0.1, c_rotor=0.05), rtol=1e-11, atol=1e-13)  # fmt: skip
    balance = energy_balance(run)
    assert balance["max_relative_residual"] <= 1e-9
    assert balance["dissipated_energy"] > np.max(run.extra["energy"])  # it is driven


@given(sleighs(), st.floats(0.05, 0.9), st.floats(-2.0, 2.0), st.floats(0.2, 2.0),
       st.floats(0.0, 1.0), st.floats(0.0, 1.0))  # fmt: skip
def test_balance_closes_on_random_sleighs(sleigh, share, amplitude, frequency, c_omega, c_v):
    """Any sleigh, a rotor of any share of ``D/M``, any sine gait and drag: 10 periods."""
    gait = Actuation(rotor_inertia=share * sleigh.D / sleigh.M, law="sine",
                     amplitude=amplitude, frequency=frequency)  # fmt: skip
    run = simulate(sleigh, START, (0.0, 10.0 / frequency), actuation=gait,
                   drag=Drag(c_omega, c_v), rtol=1e-11, atol=1e-13)  # fmt: skip
    assert energy_balance(run)["max_relative_residual"] <= 1e-9


def test_samples_law_reproduces_its_samples():
    rows = _samples()
    law = Actuation(rotor_inertia=0.1, law="samples", samples=rows)
    phi = law.time_law(rows[:, 0])[0]
    np.testing.assert_allclose(phi, rows[:, 1], atol=1e-13)
    t = np.linspace(0, 2, 7)
    w = math.pi
    exact = (w * np.cos(w * t) - 0.6 * w * np.sin(2 * w * t),
             -w * w * np.sin(w * t) - 1.2 * w * w * np.cos(2 * w * t))  # fmt: skip
    np.testing.assert_allclose(law.time_law(t)[1:], exact, atol=1e-12)


@pytest.mark.parametrize("law", [Actuation(law="square", sharpness=3.0, **GAIT),
                                 Actuation(law="sine", skew=0.4, **GAIT)],
                         ids=["square", "skewed sine"])  # fmt: skip
def test_law_derivatives(law):
    t = np.linspace(0.0, 2.0, 41)
    h = 1e-5
    phi = [law.time_law(t + d)[0] for d in (-h, 0, h)]
    rate = [law.time_law(t + d)[1] for d in (-h, 0, h)]
    np.testing.assert_allclose(law.time_law(t)[1], (phi[2] - phi[0]) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(law.time_law(t)[2], (rate[2] - rate[0]) / (2 * h), atol=1e-6)
    if law.law == "square":
        assert np.max(law.time_law(t)[0]) == pytest.approx(1.0)
    else:  # sin(2 pi f t) + skew cos(4 pi f t) at t = 0 and a quarter period
        np.testing.assert_allclose(law.time_law(np.array([0.0, 0.5]))[0], [0.4, 0.6])


def test_angle_bias_leaves_the_motion_alone(reference_sleigh):
    """The rotor is balanced: its angle is cyclic, only ``phi''`` acts on the body."""
    runs = [simulate(reference_sleigh, START, (0.0, 10.0), actuation=Actuation(
        law="sine", bias=bias, **GAIT), drag=Drag(0.3, 0.8), t_eval=np.linspace(0, 10, 11))
        for bias in (0.0, 1.5)]  # fmt: skip
    np.testing.assert_allclose(runs[1].v1, runs[0].v1, atol=1e-11)
    np.testing.assert_allclose(runs[1].extra["rotor_angle"] - runs[0].extra["rotor_angle"], 1.5)


@functools.cache
def _derived_rhs():
    """The reduced equations from the Chaplygin-Lamb equations with circulation
    (E:Kirchhoff_1_2D_circulation) for the impulses of ``T = xi^T I xi / 2 + J_r omega phi' +
    J_r phi'^2 / 2 + m |v_p|^2 / 2`` (a mass at ``(a, b)`` of the body), the fin's multiplier
    on ``p2`` and the generalized forces."""
    J, M, L1, L2, Z, N, rho, al, be, ka, jr = sp.symbols("J M L1 L2 Z N rho alpha beta kappa J_r")
    cw, cv, cw2, cv2, cr, F = sp.symbols("c_omega c_v c_omega2 c_v2 c_rotor F")
    w, v1, v2, rate, acc = sp.symbols("omega v1 v2 phidot phiddot")
    dw, dv1, lam = sp.symbols("domega dv1 lambda")
    m, a, b, da, db, dda, ddb = sp.symbols("m a b adot bdot addot bddot")
    inertia = sp.Matrix([[J, -L2, L1], [-L2, M, Z], [L1, Z, N]])
    xi = sp.Matrix([w, v1, v2])
    px, py = v1 - w * b + da, v2 + w * a + db  # the mass's velocity, body frame
    T = (xi.T * inertia * xi)[0] / 2 + jr * w * rate + jr * rate**2 / 2
    T += m * (px**2 + py**2) / 2
    mu = sp.Matrix([sp.diff(T, q) for q in (w, v1, v2)])
    _, p1, p2 = mu
    q_w = -(cw + cw2 * sp.Abs(w)) * w
    q_v = -(cv + cv2 * sp.Abs(v1)) * v1 + F
    forces = sp.Matrix([v2 * p1 - v1 * p2 - rho * (al * v1 + be * v2) + q_w,
                        w * p2 - ka * rho * v2 + rho * al * w + q_v,
                        -w * p1 + ka * rho * v1 + rho * be * w + lam])  # fmt: skip
    # d/dt mu along v2 = 0, v2' = 0, phi'' = acc
    rates = {w: dw, v1: dv1, v2: 0, rate: acc, a: da, b: db, da: dda, db: ddb}
    dmu = sp.Matrix([sum(sp.diff(m, q) * r for q, r in rates.items()) for m in mu])
    eqs = (dmu - forces).subs(v2, 0)  # the third only gives the multiplier lambda
    matrix, right = sp.linear_eq_to_matrix(list(eqs[:2]), [dw, dv1])
    sol = dict(zip((dw, dv1), matrix.adjugate() * right / matrix.det(), strict=True))
    tau = jr * (sol[dw] + acc) + cr * rate  # the rotor: d/dt dT/dphi' = tau - c_rotor phi'
    dT = sum(sp.diff(T, q) * r for q, r in rates.items()).subs(v2, 0).subs(sol)
    dissipated = -q_w * w - (q_v - F) * v1 + cr * rate**2
    # the force that moves the mass: m times its acceleration, d/dt v_p + omega x v_p
    fx = m * (sol[dv1] - sol[dw] * b - w * db + dda - w * py.subs(v2, 0))
    fy = m * (sol[dw] * a + w * da + ddb + w * px)
    power = tau * rate + F * v1 + fx * da + fy * db
    balance = sp.together(dT - (power - dissipated))
    assert sp.expand(sp.numer(balance)) == 0  # dT/dt = tau phi' + F v1 + f.r' - P_d, exactly
    names = (J, M, L1, L2, Z, N, rho, al, jr, cw, cv, cw2, cv2, cr, F, w, v1, rate, acc,
             m, a, b, da, db, dda, ddb)  # fmt: skip
    return sp.lambdify(names, [sol[dw], sol[dv1], power, dissipated], "math")


@given(st.integers(0, 2**32 - 1))
def test_equations_derived_with_sympy(seed):
    derived = _derived_rhs()
    rng = np.random.default_rng(seed)
    J, M, N = rng.uniform(1.5, 3.0, 3)
    L1, L2, Z, rho_alpha = rng.uniform(-0.5, 0.5, 4)
    jr, cw, cv, cw2, cv2, cr = rng.uniform(0.0, 0.5, 6)
    F, w, v1, rate, acc, t = rng.uniform(-1.0, 1.0, 6)
    mover = MovingMass(rng.uniform(0.0, 1.0), centre=tuple(rng.uniform(-1, 1, 2)),
                       stroke=tuple(rng.uniform(-1, 1, 2)), frequency=rng.uniform(0.2, 2.0),
                       phase=rng.uniform(0, 6))  # fmt: skip
    law = Actuation(rotor_inertia=jr, law=lambda t: (0.0, rate, acc), thrust=F,
                    moving_mass=mover)  # fmt: skip
    y = np.array([w, v1, 0.4, 0.0, 0.0, 0, 0, 0, 0, 0.0])
    got = actuated_rhs(t, y, J, M, L1, L2, Z, rho_alpha, law, Drag(cw, cv, cw2, cv2, cr))
    want = derived(J, M, L1, L2, Z, N, 1.0, rho_alpha, jr, cw, cv, cw2, cv2, cr, F, w, v1,
                   rate, acc, mover.mass, *mover.path(t))  # fmt: skip
    # omega', v1', the actuator's power and the dissipated power
    np.testing.assert_allclose(got[[0, 1, 8, 9]], want, rtol=1e-12, atol=1e-14)


def test_rotor_inertia_bounded_by_the_body(reference_sleigh):
    limit = reference_sleigh.D / reference_sleigh.M
    with pytest.raises(ValueError, match="rotor_inertia"):
        simulate(reference_sleigh, START, (0, 1), actuation=Actuation(rotor_inertia=1.01 * limit))
    with pytest.raises(ValueError, match="reduced system"):
        simulate(reference_sleigh, START, (0, 1), drag=Drag(0.1), method="exact")
    with pytest.raises(TypeError, match="drag"):
        simulate(reference_sleigh, START, (0, 1), drag=0.3)


negative = st.floats(max_value=-1e-300, allow_nan=False, allow_infinity=False)


@given(negative, st.sampled_from(["rotor_inertia", "kp", "ki"]))
def test_negative_actuation_parameters(value, name):
    with pytest.raises(ValueError, match=name):
        Actuation(**{name: value})


@given(negative, st.sampled_from(["c_omega", "c_v", "c_omega2", "c_v2", "c_rotor"]))
def test_negative_drag(value, name):
    with pytest.raises(ValueError, match=name):
        Drag(**{name: value})


@given(st.sampled_from(["sine", "square"]), st.floats(max_value=0.0, allow_nan=False) |
       st.none())  # fmt: skip
def test_periodic_law_needs_a_frequency(law, frequency):
    with pytest.raises(ValueError, match="frequency"):
        Actuation(rotor_inertia=0.1, law=law, amplitude=1.0, frequency=frequency)


@given(st.one_of(st.integers(), st.floats(), st.lists(st.integers()), st.text(min_size=1)))
def test_law_not_a_function(law):
    error = ValueError if isinstance(law, str) else TypeError
    with pytest.raises(error, match="law"):
        Actuation(rotor_inertia=0.1, law=law)


@pytest.mark.parametrize("law", [lambda: 0.0, lambda t: 1.0, lambda t: (1.0, 2.0),
                                 lambda t: (math.nan, 0.0, 0.0)])  # fmt: skip
def test_callable_law_of_the_wrong_form(law):
    with pytest.raises(TypeError, match="law"):
        Actuation(law=law)


@given(st.sampled_from([
    {"samples": [[0, 0], [1, 1], [2, 0]]},
    {"samples": [[0, 0], [1, 1], [2, 2], [3, 1]]},
    {"samples": [[0, 0], [1, 1], [3, -1], [4, 0]]},
    {"samples": [[0.5, 0], [1, 1], [2, -1], [3, 0]]},
    {"samples": [[0, 0], [1, math.inf], [2, -1], [3, 0]]},
    {"samples": None},
]))  # fmt: skip
def test_bad_samples(kwargs):
    with pytest.raises(ValueError, match="samples"):
        Actuation(rotor_inertia=0.1, law="samples", **kwargs)


def test_waypoints_need_points():
    with pytest.raises(ValueError, match="waypoints"):
        Actuation(law="waypoints")
    with pytest.raises(ValueError, match="waypoints"):
        Actuation(law="waypoints", waypoints=[1.0, 2.0])
    with pytest.raises(ValueError, match="waypoints"):
        Actuation(law="sine", frequency=1.0, waypoints=[[1.0, 2.0]])


def test_dry_sleigh_swims_forward():
    """``v1' = a omega^2 - ...``: a shaken dry sleigh goes forward along its fin."""
    dry = Sleigh(J=1.5, M=1.0, L1=0.5, L2=0.0, Z=0.0, rho=1.0, alpha=0.0)
    run = simulate(dry, (0.0, 0.0, 0.0, 0.0, 0.0), (0.0, 20.0),
                   actuation=Actuation(law="sine", **GAIT), drag=Drag(0.3, 0.8))  # fmt: skip
    assert np.mean(run.v1[run.t > 10.0]) > 0.05  # forward along its fin (L1 > 0)


def test_moving_mass_input():
    with pytest.raises(ValueError, match="mass"):
        MovingMass(-0.1)
    with pytest.raises(ValueError, match="frequency"):
        MovingMass(0.1, frequency=0.0)
    with pytest.raises(TypeError, match="stroke"):
        MovingMass(0.1, stroke=1.0)
    with pytest.raises(TypeError, match="moving_mass"):
        Actuation(moving_mass=0.5)
    with pytest.raises(ValueError, match=r"moving_mass\.frequency"):
        Actuation(law="sine", moving_mass=MovingMass(0.1, frequency=1.0), **GAIT)
    assert Actuation(moving_mass=MASS).period == pytest.approx(2.0)
