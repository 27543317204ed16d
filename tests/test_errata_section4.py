"""Errata for section 4 of the paper: every printed closed form against DOP853 integration.

Each test asserts the correct statement and, where the paper is wrong, that the formula as
printed (``tests/paper_printed.py``) misses the numerics by a clear margin. See
``docs/errata.md`` (section 4) for the verdicts. These tests check the paper's printed
formulas and the corrected ones, retyped here, against integration; the library's own
implementations are tested in test_exact.py, test_planar.py and test_regions.py.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import paper_printed as pp
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.special import gamma as Gamma

from hydrosleigh import Sleigh, simulate
from hydrosleigh.dynamics.reduced import reduced_rhs

J, M, RHO = 2.0, 3.0, 1.3
L1_0, Z_0, ALPHA_0 = 0.7, 1.1, 0.8
TOL = 1e-9

SIGNS = list(itertools.product((1, -1), repeat=3))  # (sign alpha, sign Z, sign L1)
SIGN_IDS = [f"a{a:+d}Z{z:+d}L{ell:+d}" for a, z, ell in SIGNS]


def _args(signs):
    sa, sz, sl = signs
    return (J, M, sl * L1_0, sz * Z_0, RHO, sa * ALPHA_0)


def _consts(args, L2=0.0):
    J_, M_, L1, Z, rho, alpha = args
    D = J_ * M_ - L2**2
    E = J_ * Z**2 + 2 * Z * L1 * L2 + M_ * L1**2
    h0 = 0.5 * (rho * alpha) ** 2 * D / E
    return D, E, h0


def _rhs_args(args, L2=0.0):
    J_, M_, L1, Z, rho, alpha = args
    return (J_, M_, L1, L2, Z, rho * alpha)


def _integrate(args, y0, t_eval, L2=0.0):
    """DOP853 with rtol=1e-12 from t_eval[0] through t_eval (either direction)."""
    sol = solve_ivp(
        reduced_rhs, (t_eval[0], t_eval[-1]), [*y0, 0.0, 0.0, 0.0][:5], method="DOP853",
        rtol=1e-12, atol=1e-14, t_eval=t_eval, args=_rhs_args(args, L2),
    )  # fmt: skip
    assert sol.success
    return sol.y


def _max_rel(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _solves(fn, args, t_eval):
    """Relative max error between the closed form and integration from its value at t_eval[0]."""
    w, v = fn(t_eval)
    y = _integrate(args, (w[0], v[0]), t_eval)
    return max(_max_rel(w, y[0]), _max_rel(v, y[1]))


def _cquad(f, a, b):
    re = quad(lambda x: f(x).real, a, b, limit=4000, epsabs=1e-13, epsrel=1e-12)[0]
    im = quad(lambda x: f(x).imag, a, b, limit=4000, epsabs=1e-13, epsrel=1e-12)[0]
    return re + 1j * im


def _energy_point(args, h, psi0, L2=0.0):
    """A point (omega, v1) on H = h: sqrt(2h) I_c^{-1/2} (cos psi0, sin psi0)."""
    ic = np.array([[args[0], -L2], [-L2, args[1]]])
    ev, U = np.linalg.eigh(ic)
    return math.sqrt(2 * h) * (U @ np.diag(ev**-0.5) @ U.T) @ [math.cos(psi0), math.sin(psi0)]


def _centre(y):
    """Centre of the osculating circle: (x, y) + (v1/omega) i e^{i theta}."""
    w, v, th, x, yy = y
    return x + 1j * yy + (v / w) * 1j * np.exp(1j * th)


def _centre_displacement(args, y0, t_max, L2=0.0):
    """Centre of the forward limit circle minus centre of the backward one."""
    fwd = _integrate(args, y0, np.array([0.0, t_max]), L2)[:, -1]
    bwd = _integrate(args, y0, np.array([0.0, -t_max]), L2)[:, -1]
    return _centre(fwd) - _centre(bwd)


# ---- corrected closed forms --------------------------------------------------------------


def delta_theta_corrected(args, h, L2=0.0):
    """Delta theta = 2 pi sign(rho alpha) sqrt(D) P/E (1 - sqrt(h0/(h0-h))), P = M L1 + L2 Z."""
    _, M_, L1, Z, rho, alpha = args
    D, E, h0 = _consts(args, L2)
    P = M_ * L1 + L2 * Z
    return (
        2 * math.pi * np.sign(rho * alpha) * math.sqrt(D) * P / E * (1 - math.sqrt(h0 / (h0 - h)))
    )


def delta_theta_corrected_K(args, h):
    """(E:Deltaphi) with the branch of arctan taken into account: 2K1K2 -> -2|K1|K2."""
    gamma, K1, K2, _ = pp.coefficients(*args, h)
    num = K2 * (1 + K1**2 + K2**2) - 2 * abs(K1) * K2
    den = 4 * K1**2 * K2**2 + (1 + K2**2 - K1**2) ** 2
    return 2 * math.pi / gamma * math.sqrt(2 * h / args[0]) * num / den


def r_pm_corrected(args, h):
    """r_pm = sign(alpha Z) * (printed r_pm)."""
    s = np.sign(args[5] * args[3])
    rp, rm = pp.r_pm(*args, h)
    return s * rp, s * rm


def floating_velocity_corrected(t, args, h):
    """V_rho = v1 - rho omega and rho'(t) for (E:branch1) with the corrected r_pm:

    V_rho = s sqrt(2h/M) 4 K1^2/(K2^2-K1^2) / ([(K1-K2)^2+1] e^{2gt} + 2k + [(K1+K2)^2+1] e^{-2gt}),
    rho'  = -s sqrt(J/M) gamma K1 k / (2 (K2^2-K1^2) cosh^2(gamma t)),  s = sign(alpha Z),
    k = K2^2 - K1^2 + 1.
    """
    gamma, K1, K2, _ = pp.coefficients(*args, h)
    s = np.sign(args[5] * args[3])
    k = K2**2 - K1**2 + 1
    p, m = (K1 + K2) ** 2 + 1, (K1 - K2) ** 2 + 1
    den = m * np.exp(2 * gamma * t) + 2 * k + p * np.exp(-2 * gamma * t)
    V = s * math.sqrt(2 * h / args[1]) * 4 * K1**2 / (K2**2 - K1**2) / den
    drho = -s * math.sqrt(args[0] / args[1]) * gamma * K1 * k / (2 * (K2**2 - K1**2))
    return V, drho / np.cosh(gamma * t) ** 2


def centre_integral_corrected(args, h, t_max, with_drho=True):
    """Delta C = int (V_rho + i rho') e^{i theta} dt, theta the printed primitive (correct)."""
    th0 = pp.supercritical_theta(0.0, *args, h)

    def f(t):
        V, drho = floating_velocity_corrected(t, args, h)
        integrand = V + 1j * drho if with_drho else V
        return integrand * np.exp(1j * (pp.supercritical_theta(t, *args, h) - th0))

    return _cquad(f, -t_max, t_max)


def centre_integral_corrected_u(args, h, with_drho=True):
    """The same in the variable u (z = tan u) of (complex_deltas), valid for K1 > 0 (Z > 0):

    Delta C = s K1/(K2^2-K1^2) [ sqrt(2h/M)/gamma int_0^{pi/2} e^{i theta(u)} du
              / (1 + (k/2K1) sin 2u + (k/2K1)^2 cos^2 u)
              - i sqrt(J/M) k a0 int_0^{pi/2} e^{i theta(u)} du / (a0 sin u + cos u)^2 ],
    theta(u) = a1 ln(a0 tan u) + (a2/gamma) ln(tan^2 u + (k/K1) tan u + k^2/(4K1^2) + 1)
               + a3 arctan(tan u + k/(2K1)).
    """
    gamma, K1, K2, _ = pp.coefficients(*args, h)
    a0, a1, a2, a3, k = pp.complex_delta_coefficients(*args, h)
    a2 = a2 / gamma
    kk = k / (2 * K1)
    s = np.sign(args[5] * args[3])

    def theta(u):
        tu = np.tan(u)
        return (
            a1 * np.log(a0 * tu)
            + a2 * np.log(tu**2 + 2 * kk * tu + kk**2 + 1)
            + a3 * np.arctan(tu + kk)
        )

    iv = _cquad(
        lambda u: np.exp(1j * theta(u)) / (1 + kk * np.sin(2 * u) + kk**2 * np.cos(u) ** 2),
        0,
        math.pi / 2,
    )
    out = math.sqrt(2 * h / args[1]) / gamma * iv
    if with_drho:
        ir = _cquad(
            lambda u: np.exp(1j * theta(u)) / (a0 * np.sin(u) + np.cos(u)) ** 2, 0, math.pi / 2
        )
        out = out - 1j * math.sqrt(args[0] / args[1]) * k * a0 * ir
    return s * K1 / (K2**2 - K1**2) * out


def zero_circulation_constants(J_, M_, L1, L2, Z):
    D = J_ * M_ - L2**2
    E = J_ * Z**2 + 2 * Z * L1 * L2 + M_ * L1**2
    return D, D * Z / E, math.sqrt(D) * (M_ * L1 + L2 * Z) / E


def distance_sqd_general(J_, M_, L1, L2, Z):
    """(E:distance_sqd) for any L2: zeta = D Z/E, c1 = sqrt(D) (M L1 + L2 Z)/E."""
    D, zeta, c1 = zero_circulation_constants(J_, M_, L1, L2, Z)
    return (
        2 * math.pi * D / Z**2 * zeta / (c1**2 + zeta**2)
        * (math.cosh(zeta * math.pi) - math.cos(c1 * math.pi)) / math.sinh(zeta * math.pi)
    )  # fmt: skip


def zero_circulation_integral(J_, M_, L1, L2, Z):
    """Delta C e^{-i theta0} = (sqrt D/Z) int_{-pi/2}^{pi/2} e^{i c1 chi} cos(chi)^{i zeta} dchi
    = (sqrt D/Z) pi Gamma(1+i zeta) / (2^{i zeta} Gamma(1+(i zeta+c1)/2) Gamma(1+(i zeta-c1)/2))."""
    D, zeta, c1 = zero_circulation_constants(J_, M_, L1, L2, Z)
    return (
        math.sqrt(D) / Z * math.pi * Gamma(1 + 1j * zeta)
        / (2 ** (1j * zeta) * Gamma(1 + (1j * zeta + c1) / 2) * Gamma(1 + (1j * zeta - c1) / 2))
    )  # fmt: skip


# ---- item 1: (E:def-coeff) and the subcritical solution ----------------------------------


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_subcritical_solution_solves_system(signs):
    args = _args(signs)
    h = 0.5 * _consts(args)[2]
    K2 = pp.coefficients(*args, h)[2]
    T = pp.period(*args, h)
    t = np.linspace(0.0, 1.3 * T, 131)
    err = _solves(lambda tt: pp.subcritical_solution(tt, *args, h), args, t)
    assert err < TOL
    # it is the particular solution through this point at t = 0
    w0, v0 = pp.subcritical_solution(0.0, *args, h)
    sg = np.sign(args[5] * args[3])
    assert w0 == pytest.approx(2 * math.sqrt(2 * h / J) * K2 / (1 + K2**2), rel=1e-14)
    assert v0 == pytest.approx(sg * math.sqrt(2 * h / M) * (K2**2 - 1) / (1 + K2**2), rel=1e-14)
    assert 0.5 * (J * w0**2 + M * v0**2) == pytest.approx(h, rel=1e-14)


# ---- item 2: (E:Period) ------------------------------------------------------------------


@pytest.mark.parametrize("L2", [0.0, 0.5])
@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_period_is_return_time(signs, L2):
    args = _args(signs)
    D, E, h0 = _consts(args, L2)
    h = 0.37 * h0
    T = math.sqrt(2) * math.pi * D / (math.sqrt(E) * math.sqrt(h0 - h))
    if L2 == 0.0:
        assert pp.period(*args, h) == pytest.approx(T, rel=1e-14)
        assert math.pi / pp.coefficients(*args, h)[0] == pytest.approx(T, rel=1e-14)
    u0 = _energy_point(args, h, 0.4, L2)
    t = np.linspace(0.0, T, 401)
    y = _integrate(args, u0, t, L2)
    # the energy-ellipse angle psi turns by exactly one full turn in T: minimal period
    ic = np.array([[J, -L2], [-L2, M]])
    ev, U = np.linalg.eigh(ic)
    w = (U @ np.diag(ev**0.5) @ U.T) @ y[:2]
    psi = np.unwrap(np.arctan2(w[1], w[0]))
    assert abs(abs(psi[-1] - psi[0]) - 2 * math.pi) < 1e-9
    assert np.hypot(*(y[:2, -1] - u0)) / np.hypot(*u0) < TOL


# ---- item 3: (E:Deltaphi) and the subcritical theta(t) -----------------------------------


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_delta_theta_printed_only_for_Z_negative(signs):
    args = _args(signs)
    h = 0.5 * _consts(args)[2]
    T = pp.period(*args, h)
    w0, v0 = pp.subcritical_solution(0.0, *args, h)
    dth = _integrate(args, (w0, v0), np.array([0.0, T]))[2, -1]
    assert delta_theta_corrected(args, h) == pytest.approx(dth, rel=TOL)
    assert delta_theta_corrected_K(args, h) == pytest.approx(dth, rel=TOL)
    printed = pp.delta_theta(*args, h)
    if signs[1] < 0:  # Z < 0 (K1 < 0): printed is right
        assert printed == pytest.approx(dth, rel=TOL)
    else:  # Z > 0: printed is off by a factor ~5.8 here
        assert abs(printed / dth - 1) > 1.0


@pytest.mark.parametrize("L2", [0.5, -1.1])
@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_delta_theta_general_L2(signs, L2):
    args = _args(signs)
    D, E, h0 = _consts(args, L2)
    h = 0.37 * h0
    T = math.sqrt(2) * math.pi * D / (math.sqrt(E) * math.sqrt(h0 - h))
    sl = Sleigh(J=J, M=M, L1=args[2], L2=L2, Z=args[3], rho=RHO, alpha=args[5])
    u0 = _energy_point(args, h, 1.0, L2)
    tr = simulate(sl, (u0[0], u0[1], 0.0, 0.0, 0.0), (0.0, T), t_eval=np.array([0.0, T]))
    assert delta_theta_corrected(args, h, L2) == pytest.approx(tr.theta[-1], rel=TOL)


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_subcritical_theta_primitive_branch(signs):
    args = _args(signs)
    h = 0.5 * _consts(args)[2]
    gamma, K1, K2, _ = pp.coefficients(*args, h)
    T = pp.period(*args, h)
    w0, v0 = pp.subcritical_solution(0.0, *args, h)
    t = np.linspace(0.0, 0.49 * T, 50)
    y = _integrate(args, (w0, v0), np.r_[t, T])
    th = pp.subcritical_theta(t, *args, h)
    # a primitive on each branch of arctan(K1 tan(gamma t) + K2): fine on [0, T/2)
    assert _max_rel(th - th[0], y[2][:-1]) < TOL
    # naive theta(T) - theta(0) is wrong: arctan jumps by -pi sign(K1) at t = T/2
    naive = pp.subcritical_theta(T, *args, h) - th[0]
    assert abs(naive - y[2][-1]) > 1.0
    den = 4 * K1**2 * K2**2 + (1 + K2**2 - K1**2) ** 2
    jump = 2 / gamma * math.sqrt(2 * h / J) * (-2 * K1 * K2) * math.pi * np.sign(K1) / den
    assert naive + jump == pytest.approx(y[2][-1], rel=TOL)


# ---- item 4: h = h0 ----------------------------------------------------------------------


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_critical_solution_and_shift(signs):
    args = _args(signs)
    fn = lambda tt: pp.critical_solution(tt, *args)  # noqa: E731
    assert _solves(fn, args, np.linspace(0.0, 40.0, 81)) < TOL
    assert _solves(fn, args, np.linspace(0.0, -40.0, 81)) < TOL
    shifted = lambda tt: pp.critical_solution_shifted(tt, *args)  # noqa: E731
    assert _solves(shifted, args, np.linspace(-40.0, 40.0, 161)) < TOL
    t0 = pp.critical_t0(*args)
    t = np.linspace(-30.0, 30.0, 61)
    ws, vs = shifted(t)
    wp, vp = pp.critical_solution(t + t0, *args)  # the display is omega(t + t0) ...
    assert max(_max_rel(ws, wp), _max_rel(vs, vp)) < 1e-12
    wm, vm = pp.critical_solution(t - t0, *args)  # ... not omega(t - t0) as stated
    assert max(np.max(abs(ws - wm)), np.max(abs(vs - vm))) > 0.1


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_critical_radius_VC_theta(signs):
    args = _args(signs)
    w, v = pp.critical_solution(np.array([1e8, -1e8]), *args)
    R = pp.critical_radius(*args)
    assert v / w == pytest.approx([R, R], rel=1e-7)
    # the limit point is the tangency equilibrium on ell
    assert abs(args[2] * w[0] + args[3] * v[0] + args[4] * args[5]) < 1e-7
    t = np.linspace(-30.0, 30.0, 61)
    ws, vs = pp.critical_solution_shifted(t, *args)
    assert _max_rel(pp.critical_VC(t, *args), vs - R * ws) < 1e-12
    # theta_1 + theta_2 + theta_3 is a primitive of the shifted omega
    y = _integrate(args, (ws[30], vs[30]), t[30:])
    th = pp.critical_theta(t[30:], *args)
    assert _max_rel(th - th[0], y[2]) < TOL


# ---- item 5: h > h0 ----------------------------------------------------------------------


@pytest.mark.parametrize("branch", ["f1", "f2"])
@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_supercritical_branches_solve(signs, branch):
    args = _args(signs)
    h = 3.0 * _consts(args)[2]
    fn = pp.branch1 if branch == "f1" else pp.branch2
    sol = lambda tt: fn(tt, *args, h)  # noqa: E731
    assert _solves(sol, args, np.linspace(0.0, 15.0, 61)) < TOL
    assert _solves(sol, args, np.linspace(0.0, -15.0, 61)) < TOL


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_supercritical_half_planes(signs):
    """f1 lies in sign(s) = -sign(alpha): the printed 's > 0' holds only for alpha < 0."""
    args = _args(signs)
    h = 3.0 * _consts(args)[2]
    t = np.linspace(-20.0, 20.0, 201)
    for fn, side in ((pp.branch1, -1), (pp.branch2, 1)):
        w, v = fn(t, *args, h)
        s = args[2] * w + args[3] * v + args[4] * args[5]
        assert np.all(np.sign(s) == side * np.sign(args[5]))
    w, v = pp.branch1(t, *args, h)
    claim = np.all(args[2] * w + args[3] * v + args[4] * args[5] > 0)
    assert claim == (signs[0] < 0)


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_supercritical_theta_and_radii(signs):
    args = _args(signs)
    h = 3.0 * _consts(args)[2]
    gamma = pp.coefficients(*args, h)[0]
    for t in (np.linspace(0.0, 10.0, 41), np.linspace(0.0, -10.0, 41)):
        w, v = pp.branch1(t, *args, h)
        y = _integrate(args, (w[0], v[0]), t)
        th = pp.supercritical_theta(t, *args, h)
        assert _max_rel(th - th[0], y[2]) < TOL
    w, v = pp.branch1(np.array([40 / gamma, -40 / gamma]), *args, h)
    rp, rm = r_pm_corrected(args, h)
    assert v / w == pytest.approx([rp, rm], rel=TOL)
    prp, prm = pp.r_pm(*args, h)
    if signs[0] * signs[1] > 0:
        assert (prp, prm) == pytest.approx((rp, rm), rel=1e-14)
    else:  # sign(alpha Z) = -1: printed radii have the wrong sign
        assert prp == pytest.approx(-rp, rel=1e-14)
        assert prm == pytest.approx(-rm, rel=1e-14)
        assert abs(prp - rp) > 0.05


# ---- item 6: floating radius, (k_3), (complex_deltas) ------------------------------------


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_floating_radius_V_rho_and_k(signs):
    args = _args(signs)
    _, E, h0 = _consts(args)
    h1 = 0.5 * (RHO * args[5]) ** 2 * M / args[3] ** 2
    h = 3.0 * h0
    t = np.linspace(-8.0, 8.0, 81)
    w, v = pp.branch1(t, *args, h)
    rp, rm = r_pm_corrected(args, h)
    gamma = pp.coefficients(*args, h)[0]
    rho_t = (rp * np.exp(gamma * t) + rm * np.exp(-gamma * t)) / (2 * np.cosh(gamma * t))
    V, drho = floating_velocity_corrected(t, args, h)
    assert _max_rel(V, v - rho_t * w) < 1e-12
    assert _max_rel(drho, (rp - rm) * gamma / (2 * np.cosh(gamma * t) ** 2)) < 1e-12
    # printed V_rho (constant term 2[K2^2-K1^2-1]) is not v1 - rho omega for any sign
    assert np.max(abs(abs(pp.V_rho(t, *args, h)) - abs(v - rho_t * w))) > 0.5
    if signs[0] * signs[1] > 0:
        assert _max_rel(pp.floating_radius(t, *args, h), rho_t) < 1e-14
    # (k_3): the right-hand side lacks the factor 1/(J Z^2)
    lhs, rhs = pp.k_constant(*args, h)
    Z = args[3]
    correct = (E * h0 + J * Z**2 * (2 * math.sqrt(h * h1) + h1)) / (
        J * Z**2 * (math.sqrt(h1) + math.sqrt(h)) ** 2
    )
    assert lhs == pytest.approx(correct, rel=1e-13)
    assert rhs == pytest.approx(J * Z**2 * lhs, rel=1e-13)
    assert abs(rhs / lhs - 1) > 0.5
    # the z identity of the display after (k_3)
    _, K1, K2, _ = pp.coefficients(*args, h)
    z = pp.z_variable(t, *args, h)
    k = lhs
    m, p = (K1 - K2) ** 2 + 1, (K1 + K2) ** 2 + 1
    e2 = np.exp(2 * gamma * t)
    left = z**2 + k / K1 * z + k**2 / (4 * K1**2) + 1
    assert _max_rel(left, m / (4 * K1**2) * (m * e2**2 + 2 * k * e2 + p)) < 1e-12


def _true_distance(args, h):
    gamma = pp.coefficients(*args, h)[0]
    w0, v0 = pp.branch1(0.0, *args, h)
    return abs(_centre_displacement(args, (w0, v0), 25 / gamma))


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_centre_distance_needs_i_rho_prime(signs):
    args = _args(signs)
    h = 3.0 * _consts(args)[2]
    gamma = pp.coefficients(*args, h)[0]
    true = _true_distance(args, h)
    corrected = abs(centre_integral_corrected(args, h, 25 / gamma))
    assert corrected == pytest.approx(true, rel=TOL)
    # the floating-point construction without i rho': misses by ~2e-3 relative here
    no_drho = abs(centre_integral_corrected(args, h, 25 / gamma, with_drho=False))
    assert abs(no_drho / true - 1) > 1e-3
    # (complex_deltas) as printed: the product of the +- integrals is not |Delta C|^2
    prod = pp.complex_deltas(*args, h, +1) * pp.complex_deltas(*args, h, -1)
    assert abs(abs(prod) / true**2 - 1) > 0.02
    # the printed V_rho integral is far off as well
    th0 = pp.supercritical_theta(0.0, *args, h)
    printed_v = _cquad(
        lambda t: pp.V_rho(t, *args, h) * np.exp(1j * (pp.supercritical_theta(t, *args, h) - th0)),
        -25 / gamma,
        25 / gamma,
    )
    assert abs(abs(printed_v) / true - 1) > 0.5


@pytest.mark.parametrize("hfac", [1.5, 3.0, 20.0])
def test_centre_distance_u_form(hfac):
    """(complex_deltas) with a2 -> a2/gamma plus the i rho' term, for K1 > 0 (Z > 0)."""
    args = _args((1, 1, 1))
    h = hfac * _consts(args)[2]
    true = _true_distance(args, h)
    assert abs(centre_integral_corrected_u(args, h)) == pytest.approx(true, rel=TOL)
    # a2 -> a2/gamma alone reproduces the t-integral without i rho' (printed structure)
    gamma = pp.coefficients(*args, h)[0]
    assert abs(centre_integral_corrected_u(args, h, with_drho=False)) == pytest.approx(
        abs(centre_integral_corrected(args, h, 25 / gamma, with_drho=False)), rel=TOL
    )


# ---- item 7: zero circulation, (E:distance_sqd) ------------------------------------------


@pytest.mark.parametrize("L2", [0.0, 0.4, -0.9])
@pytest.mark.parametrize("signs", SIGNS[:4], ids=[s[3:] for s in SIGN_IDS[:4]])
def test_zero_circulation_distance(signs, L2):
    _, sz, sl = signs
    L1, Z = sl * L1_0, sz * Z_0
    args = (J, M, L1, Z, RHO, 0.0)
    D, E, _ = _consts(args, L2)
    closed = distance_sqd_general(J, M, L1, L2, Z)
    if L2 == 0.0:
        assert pp.distance_sqd(J, M, L1, Z) == pytest.approx(closed, rel=1e-14)
    assert abs(zero_circulation_integral(J, M, L1, L2, Z)) ** 2 == pytest.approx(closed, rel=1e-12)
    for h, psi0 in ((1.0, 0.3), (7.3, 2.0)):  # independent of the energy
        rate = math.sqrt(2 * h * E / D) / math.sqrt(D)
        u0 = _energy_point(args, h, psi0, L2)
        d = _centre_displacement(args, u0, 40 / rate, L2)
        assert abs(d) ** 2 == pytest.approx(closed, rel=TOL)


def test_zero_circulation_gamma_form_vs_quadrature():
    L1, L2, Z = 0.7, 0.4, -1.1
    D, zeta, c1 = zero_circulation_constants(J, M, L1, L2, Z)
    num = _cquad(
        lambda x: np.exp(1j * c1 * x) * np.cos(x) ** (1j * zeta), -math.pi / 2, math.pi / 2
    )
    assert math.sqrt(D) / Z * num == pytest.approx(
        zero_circulation_integral(J, M, L1, L2, Z), rel=1e-10
    )


# ---- item 8: the h -> infinity remark ----------------------------------------------------


@pytest.mark.parametrize("signs", SIGNS[:4], ids=[s[3:] for s in SIGN_IDS[:4]])
def test_high_energy_remark(signs):
    _, sz, sl = signs
    L1, Z = sl * L1_0, sz * Z_0
    plus = pp.high_energy_deltas(J, M, L1, Z, +1)
    minus = pp.high_energy_deltas(J, M, L1, Z, -1)
    # the product of the two printed integrals is the (correct) (E:distance_sqd)
    assert abs(plus * minus) == pytest.approx(pp.distance_sqd(J, M, L1, Z), rel=1e-10)
    if Z > 0:  # c0 > 0: the two integrals are Delta x +- i Delta y (complex conjugates)
        assert plus == pytest.approx(np.conj(minus), rel=1e-10)
    else:  # c0 < 0: c0^{-+i zeta} is not a phase (factor e^{+-pi zeta}); need |c0|
        assert abs(math.log(abs(plus) / abs(minus))) > 1.0
        zeta = pp.high_energy_constants(J, M, L1, Z)[0]
        # principal branch: c0^{-+i zeta} = |c0|^{-+i zeta} e^{+-pi zeta}; remove that factor
        fixed_plus, fixed_minus = plus * math.exp(-math.pi * zeta), minus * math.exp(math.pi * zeta)
        assert fixed_plus == pytest.approx(np.conj(fixed_minus), rel=1e-10)


def test_high_energy_limit_of_circulation_distance():
    """With alpha != 0 the distance tends to the alpha = 0 value, with error ~ h^{-1/2}."""
    args = _args((1, 1, 1))
    h0 = _consts(args)[2]
    limit = pp.distance_sqd(J, M, args[2], args[3])
    errs = [_true_distance(args, f * h0) ** 2 - limit for f in (1e2, 1e4)]
    assert errs[0] > 0
    assert errs[1] > 0
    assert 8.0 < errs[0] / errs[1] < 14.0  # ~10 for an O(h^{-1/2}) approach


@pytest.mark.parametrize("signs", SIGNS, ids=SIGN_IDS)
def test_complex_deltas_a2_and_domain(signs, monkeypatch):
    """(complex_deltas) with a2 -> a2/gamma is the V_rho-only integral, and only for Z > 0."""
    args = _args(signs)
    h = 3.0 * _consts(args)[2]
    gamma = pp.coefficients(*args, h)[0]
    printed = pp.complex_delta_coefficients

    def a2_over_gamma(*a):
        a0, a1, a2, a3, k = printed(*a)
        return a0, a1, a2 / pp.coefficients(*a)[0], a3, k

    monkeypatch.setattr(pp, "complex_delta_coefficients", a2_over_gamma)
    prod = pp.complex_deltas(*args, h, +1) * pp.complex_deltas(*args, h, -1)
    no_drho = abs(centre_integral_corrected(args, h, 25 / gamma, with_drho=False))
    if signs[1] > 0:
        assert math.sqrt(abs(prod)) == pytest.approx(no_drho, rel=TOL)
    else:  # z = [(K1-K2)^2+1] e^{2 gamma t}/(2 K1) < 0: the range z in (0, inf) is wrong
        assert abs(math.sqrt(abs(prod)) / no_drho - 1) > 0.5
