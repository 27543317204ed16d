"""Equations of motion (paper, §2.2-§3): symbolic derivations and numerical identities.

Symbolic checks derive each printed result from the constrained Chaplygin-Lamb equations with
a general symmetric tensor; numerical checks compare vector fields and solutions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from conftest import REFERENCE, frames, hat, rotation, se2, sleighs, vee, velocity
from hypothesis import given
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from hydrosleigh import Sleigh
from hydrosleigh.dynamics import (
    chaplygin_lamb_force,
    chaplygin_lamb_rhs,
    constrained_rhs,
    energy,
    equilibrium_function,
    fin_force,
    kirchhoff_rhs,
    poisson_bracket,
    reduced_rhs,
)
from hydrosleigh.model import change_of_frame, change_of_frame_circulation, frame_velocity_map

EPS = np.finfo(float).eps

J, M, L1, L2, Z, N = sp.symbols("J M L1 L2 Z N", real=True)
rho, alpha, beta, kappa = sp.symbols("rho alpha beta kappa", real=True)
w, v1 = sp.symbols("omega v1", real=True)
TENSOR = sp.Matrix([[J, -L2, L1], [-L2, M, Z], [L1, Z, N]])
S = L1 * w + Z * v1 + rho * alpha
D = J * M - L2**2


def sym_force(mu, xi):
    """(E:Kirchhoff_1_2D_circulation) transcribed symbolically."""
    _, p1, p2 = mu
    om, u1, u2 = xi
    return sp.Matrix(
        [
            u2 * p1 - u1 * p2 - rho * (alpha * u1 + beta * u2),
            om * p2 - kappa * rho * u2 + rho * alpha * om,
            -om * p1 + kappa * rho * u1 + rho * beta * om,
        ]
    )


def printed_inverse():
    """The printed I^{-1} (display after E:Lagrange_Multiplier_part)."""
    adj = sp.Matrix(
        [
            [M * N - Z**2, Z * L1 + N * L2, -Z * L2 - M * L1],
            [Z * L1 + N * L2, J * N - L1**2, -L1 * L2 - J * Z],
            [-Z * L2 - M * L1, -L1 * L2 - J * Z, J * M - L2**2],
        ]
    )
    return adj / TENSOR.det()


def printed_reduced(om, u1):
    """(E:Working_Hydro_Sleigh_Equations) as printed."""
    s = L1 * om + Z * u1 + rho * alpha
    return s * (L2 * om - M * u1) / D, s * (J * om - L2 * u1) / D


# ---- symbolic: section 3 ---------------------------------------------------------------------
def test_printed_inverse_tensor_symbolic():
    inv = printed_inverse()
    assert sp.simplify(TENSOR * inv - sp.eye(3)) == sp.zeros(3, 3)
    assert sp.expand(TENSOR.det() * inv[2, 2] - D) == 0  # D = det(I) (I^{-1})_33 = JM - L2^2


def test_reduced_system_derived_from_constrained_equations_symbolic():
    """On v2 = 0, xi' = I^{-1}(F + lambda e3) with lambda from (v2)' = 0 gives
    (E:Working_Hydro_Sleigh_Equations), for every N, beta, kappa."""
    inv = printed_inverse()
    xi = sp.Matrix([w, v1, 0])
    mu = TENSOR * xi
    F = sym_force(mu, xi)
    lam = -(inv * F)[2] / inv[2, 2]  # the printed multiplier (E:Lagrange_Multiplier_part)
    xi_dot = inv * (F + sp.Matrix([0, 0, lam]))
    assert sp.simplify(xi_dot[2]) == 0
    want = printed_reduced(w, v1)
    assert sp.simplify(xi_dot[0] - want[0]) == 0
    assert sp.simplify(xi_dot[1] - want[1]) == 0
    # the multiplier in closed form: lambda = p2' + omega p1 - kappa rho v1 - rho beta omega,
    # with p2 = L1 omega + Z v1 on v2 = 0
    closed = L1 * want[0] + Z * want[1] + w * (-L2 * w + M * v1) - kappa * rho * v1 - rho * beta * w
    assert sp.simplify(lam - closed) == 0


def test_reduced_system_is_euler_poincare_suslov_symbolic():
    """Independent route: I_c (omega', v1')^T = (k', p1') restricted to v2 = 0."""
    xi = sp.Matrix([w, v1, 0])
    F = sym_force(TENSOR * xi, xi)
    ic = TENSOR[:2, :2]
    rates = ic.inv() * F[:2, 0]
    want = printed_reduced(w, v1)
    assert sp.simplify(rates[0] - want[0]) == 0 and sp.simplify(rates[1] - want[1]) == 0
    # and the library's kernel, called with symbols
    lib = reduced_rhs(0, [w, v1], J, M, L1, L2, Z, rho * alpha)
    assert sp.simplify(lib[0] - want[0]) == 0 and sp.simplify(lib[1] - want[1]) == 0


def test_h0_is_minimum_of_energy_on_ell_symbolic():
    """min of H on ell (Lagrange multiplier) = (rho alpha)^2 D / (2E), E = J Z^2 + 2 Z L1 L2
    + M L1^2, attained at a single point (tangency)."""
    mult = sp.Symbol("m")
    H = sp.Rational(1, 2) * (J * w**2 + M * v1**2 - 2 * L2 * w * v1)
    sol = sp.solve(
        [sp.diff(H, w) - mult * L1, sp.diff(H, v1) - mult * Z, S], [w, v1, mult], dict=True
    )
    assert len(sol) == 1
    E = J * Z**2 + 2 * Z * L1 * L2 + M * L1**2
    assert sp.simplify(H.subs(sol[0]) - (rho * alpha) ** 2 * D / (2 * E)) == 0
    # h1, h2: energy of the points of ell on the axes omega = 0 and v1 = 0
    h1 = H.subs({w: 0, v1: sp.solve(S.subs(w, 0), v1)[0]})
    h2 = H.subs({v1: 0, w: sp.solve(S.subs(v1, 0), w)[0]})
    assert sp.simplify(h1 - (rho * alpha) ** 2 * M / (2 * Z**2)) == 0
    assert sp.simplify(h2 - (rho * alpha) ** 2 * J / (2 * L1**2)) == 0


def test_E_is_D_times_quadratic_form_of_inverse_symbolic():
    """E = D (L1, Z) I_c^{-1} (L1, Z)^T, so E > 0 unless Z = L1 = 0 (I_c^{-1} is SPD)."""
    n = sp.Matrix([L1, Z])
    quad = (n.T * TENSOR[:2, :2].inv() * n)[0]
    assert sp.simplify(D * quad - (J * Z**2 + 2 * Z * L1 * L2 + M * L1**2)) == 0


# ---- symbolic: the Poisson bracket of Remark 1 -----------------------------------------------
def sym_bracket(F, G):
    return poisson_bracket(
        (sp.diff(F, w), sp.diff(F, v1)), (sp.diff(G, w), sp.diff(G, v1)), w, v1, L1, Z,
        rho * alpha, D,
    )  # fmt: skip


def test_poisson_bracket_generates_reduced_system_symbolic():
    H = energy(w, v1, J, M, L2)
    want = printed_reduced(w, v1)
    assert sp.simplify(sym_bracket(w, H) - want[0]) == 0
    assert sp.simplify(sym_bracket(v1, H) - want[1]) == 0
    # with the opposite sign the bracket would generate the time-reversed flow
    assert sp.simplify(sym_bracket(w, H) + want[0]) != 0


def test_poisson_bracket_antisymmetry_jacobi_and_leaves_symbolic():
    """2D: every bracket f (dF ^ dG) satisfies Jacobi; we check it anyway, with antisymmetry,
    and that s = L1 omega + Z v1 + rho alpha is a factor: {s, H} = s g, so ell is invariant
    and its points are zero-dimensional leaves."""
    F, G, K = (sp.Function(n)(w, v1) for n in "FGK")
    assert sp.simplify(sym_bracket(F, G) + sym_bracket(G, F)) == 0
    jac = sym_bracket(F, sym_bracket(G, K)) + sym_bracket(G, sym_bracket(K, F))
    jac += sym_bracket(K, sym_bracket(F, G))
    assert sp.expand(jac) == 0
    H = energy(w, v1, J, M, L2)
    g = sp.cancel(sym_bracket(S, H) / S)
    assert sp.denom(g).free_symbols <= {J, M, L2}  # polynomial in omega, v1: s divides {s, H}
    # on ell the bracket of any two functions vanishes; off ell it is non-degenerate
    on_ell = {w: sp.solve(S, w)[0]}
    assert sp.simplify(sym_bracket(F, G).subs(on_ell).doit()) == 0
    assert sp.simplify(sym_bracket(w, v1) + S / D) == 0


def test_poisson_bracket_numeric(reference_sleigh):
    s = reference_sleigh
    Jn, Mn, L1n, L2n, Zn, ra = s.reduced_args
    rng = np.random.default_rng(5)
    for om, u in rng.normal(size=(10, 2)):
        grad_h = (Jn * om - L2n * u, Mn * u - L2n * om)
        rates = reduced_rhs(0, np.array([om, u]), *s.reduced_args)
        got = [poisson_bracket(e, grad_h, om, u, L1n, Zn, ra, s.D) for e in ((1, 0), (0, 1))]
        np.testing.assert_allclose(got, rates, rtol=1e-14, atol=1e-15)
        dF, dG = rng.normal(size=(2, 2))
        assert poisson_bracket(dF, dG, om, u, L1n, Zn, ra, s.D) == pytest.approx(
            -poisson_bracket(dG, dF, om, u, L1n, Zn, ra, s.D), rel=1e-15
        )
    # a point of ell: every bracket vanishes there
    om = 0.3
    u = -(L1n * om + ra) / Zn
    assert (
        abs(poisson_bracket(rng.normal(size=2), rng.normal(size=2), om, u, L1n, Zn, ra, s.D))
        < 1e-15
    )


# ---- symbolic: covariance of the Chaplygin-Lamb equations under a change of frame ------------
def test_shift_rule_derived_symbolically():
    """Solve for the constants (alpha2, beta2) that make (E:Kirchhoff_1_2D_circulation) keep its
    form in a frame moved by d = (r, s) and rotated by u: R(-u)((alpha, beta) + kappa d)."""
    r, s, u = sp.symbols("r s u", real=True)
    a2, b2 = sp.symbols("alpha2 beta2")
    c, sn = sp.cos(u), sp.sin(u)
    Rt = sp.Matrix([[c, sn], [-sn, c]])  # R(-u)
    Ad = sp.zeros(3, 3)
    Ad[0, 0] = 1
    Ad[1:, 0] = Rt * sp.Matrix([-s, r])  # R(-u) J d
    Ad[1:, 1:] = Rt
    Ad_inv = sp.zeros(3, 3)  # [[1, 0], [b, R]]^{-1} = [[1, 0], [-R^T b, R^T]]
    Ad_inv[0, 0] = 1
    Ad_inv[1:, 0] = -Rt.T * Ad[1:, 0]
    Ad_inv[1:, 1:] = Rt.T
    assert sp.simplify(Ad * Ad_inv) == sp.eye(3)
    # mu and xi independent (the identity must hold for every tensor)
    mu1 = sp.Matrix(sp.symbols("k p1 p2", real=True))
    xi1 = sp.Matrix(sp.symbols("w u1 u2", real=True))
    mu2, xi2 = Ad_inv.T * mu1, Ad * xi1
    f2 = sym_force(mu2, xi2).subs({alpha: a2, beta: b2})
    res = sp.expand(f2 - Ad_inv.T * sym_force(mu1, xi1))
    eqs = [cf for e in res for cf in sp.Poly(e, *mu1, *xi1).coeffs()]
    # the p1, p2 rows are linear in (alpha2, beta2) with an invertible matrix: solve them ...
    sol = sp.solve([cf for e in res[1:] for cf in sp.Poly(e, *mu1, *xi1).coeffs()], [a2, b2])
    want = Rt * (sp.Matrix([alpha, beta]) + kappa * sp.Matrix([r, s]))
    assert sp.simplify(sol[a2] - want[0]) == 0 and sp.simplify(sol[b2] - want[1]) == 0
    # ... and the k row then holds identically
    assert all(sp.simplify(e.subs(sol)) == 0 for e in eqs)
    # the text's rule alpha - r kappa, beta - s kappa (u = 0) is not a solution unless kappa d = 0
    text = {a2: alpha - r * kappa, b2: beta - s * kappa}
    assert any(sp.simplify(e.subs(text).subs(u, 0)) != 0 for e in eqs)


# ---- numerical covariance, with the pose -----------------------------------------------------
def transformed(sl: Sleigh, origin, angle, rule: str):
    """Tensor and circulation constants of ``sl`` in the frame (R(angle), origin)."""
    tensor = change_of_frame(sl.tensor, origin, angle)
    if rule == "library":
        a2, b2 = change_of_frame_circulation(sl.alpha, sl.beta, sl.kappa, origin, angle)
    else:  # the paper's text: alpha - r kappa, beta - s kappa, then rotated with the axes
        shifted = np.array([sl.alpha, sl.beta]) - sl.kappa * np.asarray(origin)
        a2, b2 = rotation(-angle).T @ shifted
    return np.linalg.inv(tensor), (sl.rho, sl.kappa, a2, b2)


def frame_mismatch(sl: Sleigh, frame, y1, rule: str) -> float:
    """Largest error between frame 2's vector field at the transformed state and the
    transformed frame-1 vector field, in units of the vector field's size."""
    r, s, angle = frame
    ad = frame_velocity_map((r, s), angle)
    adinvT = np.linalg.inv(ad).T
    Iinv2, args2 = transformed(sl, (r, s), angle, rule)
    f1 = chaplygin_lamb_rhs(0, y1, *sl.full_args)
    theta1, x1 = y1[3], y1[4:6]
    g2 = se2(theta1, x1) @ se2(angle, (r, s))  # pose of frame 2 = g1 (R(angle), d)
    y2 = np.concatenate([adinvT @ y1[:3], [theta1 + angle], g2[:2, 2]])
    f2 = chaplygin_lamb_rhs(0, y2, Iinv2, *args2)
    omega1 = (sl.full_args[0] @ y1[:3])[0]
    want = np.concatenate(
        [adinvT @ f1[:3], [f1[3]], f1[4:6] + omega1 * rotation(theta1) @ np.array([-s, r])]
    )
    return float(np.abs(f2 - want).max() / max(np.abs(want).max(), 1.0))


@given(sl=sleighs(), frame=frames, seed=st.integers(0, 10_000))
def test_chaplygin_lamb_covariant_under_library_shift_rule(sl, frame, seed):
    y1 = np.random.default_rng(seed).normal(size=6)
    assert frame_mismatch(sl, frame, y1, "library") <= 1e3 * EPS


def test_chaplygin_lamb_not_covariant_under_paper_shift_rule(reference_sleigh):
    """The printed rule alpha - r kappa, beta - s kappa breaks the vector-field identity by
    2 rho kappa omega |d| (a huge number of tolerance units), with or without rotation."""
    y1 = np.array([0.4, -0.3, 0.8, 0.2, 0.5, -0.1])
    for frame in ((0.6, -0.4, 0.0), (0.6, -0.4, 0.9), (0.0, 0.5, 0.0)):
        assert frame_mismatch(reference_sleigh, frame, y1, "library") <= 1e3 * EPS
        assert frame_mismatch(reference_sleigh, frame, y1, "paper") > 1e-2


@pytest.mark.parametrize("rule", ["library", "paper"])
def test_chaplygin_lamb_solutions_in_two_frames(reference_sleigh, rule):
    """Integrated: mu2(t) = Ad^{-T} mu1(t) and g2(t) = g1(t) (R(u), d) with our rule only."""
    sl = reference_sleigh
    r, s, angle = 0.6, -0.4, 0.9
    ad = frame_velocity_map((r, s), angle)
    adinvT = np.linalg.inv(ad).T
    Iinv2, args2 = transformed(sl, (r, s), angle, rule)
    y1 = np.concatenate([sl.tensor @ [0.5, 0.8, -0.2], [0.3, 1.0, -2.0]])
    g20 = se2(y1[3], y1[4:6]) @ se2(angle, (r, s))
    y2 = np.concatenate([adinvT @ y1[:3], [y1[3] + angle], g20[:2, 2]])
    t = np.linspace(0, 10, 41)
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14, "t_eval": t}
    sol1 = solve_ivp(chaplygin_lamb_rhs, (0, 10), y1, args=sl.full_args, **opts)
    sol2 = solve_ivp(chaplygin_lamb_rhs, (0, 10), y2, args=(Iinv2, *args2), **opts)
    err = 0.0
    for k in range(len(t)):
        y1k, y2k = sol1.y[:, k], sol2.y[:, k]
        g2 = se2(y1k[3], y1k[4:6]) @ se2(angle, (r, s))
        err = max(
            err,
            np.abs(adinvT @ y1k[:3] - y2k[:3]).max(),
            abs(y1k[3] + angle - y2k[3]),
            np.abs(g2[:2, 2] - y2k[4:6]).max(),
        )
    if rule == "library":
        assert err < 1e-9
    else:
        assert err > 1e-2


# ---- Kirchhoff as a Lie-Poisson system -------------------------------------------------------
def test_kirchhoff_is_coadjoint_equation(reference_sleigh):
    """(E:Kirchhoff_2D) is mu' = ad*_xi mu with <ad*_xi mu, eta> = <mu, [xi, eta]>, the bracket
    computed as a matrix commutator."""
    Iinv = reference_sleigh.full_args[0]
    rng = np.random.default_rng(7)
    for mu in rng.normal(size=(5, 3)):
        xi = Iinv @ mu
        ad_star = np.array([mu @ vee(hat(xi) @ hat(e) - hat(e) @ hat(xi)) for e in np.eye(3)])
        got = kirchhoff_rhs(0, np.concatenate([mu, [0.0, 0.0, 0.0]]), Iinv)[:3]
        np.testing.assert_allclose(got, ad_star, rtol=0, atol=1e-14)


# ---- constrained = reduced -------------------------------------------------------------------
def test_constrained_vector_field_restricts_to_reduced(reference_sleigh):
    """On v2 = 0 the constrained field keeps v2' = 0 and gives the reduced field, and neither
    depends on N, beta, kappa."""
    sl = reference_sleigh
    rng = np.random.default_rng(8)
    for om, u, th in rng.normal(size=(5, 3)):
        xi = np.array([om, u, 0.0])
        red = reduced_rhs(0, np.array([om, u, th, 0.0, 0.0]), *sl.reduced_args)
        for N_, b, k in ((sl.N, sl.beta, sl.kappa), (5.0, -1.0, 0.0), (2.0, 0.0, 7.0)):
            other = Sleigh(sl.J, sl.M, sl.L1, sl.L2, sl.Z, sl.rho, sl.alpha, N=N_, beta=b, kappa=k)
            Iinv = other.full_args[0]
            f = constrained_rhs(
                0, np.concatenate([other.tensor @ xi, [th, 0, 0]]), *other.full_args
            )
            xi_dot = Iinv @ f[:3]
            assert abs(xi_dot[2]) <= 1e3 * EPS * np.abs(xi_dot).max()
            np.testing.assert_allclose(xi_dot[:2], red[:2], rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(f[3:], red[2:], rtol=1e-14, atol=1e-15)


def test_fin_force_matches_closed_form(reference_sleigh):
    """lambda = L1 omega' + Z v1' + omega p1 - kappa rho v1 - rho beta omega on v2 = 0."""
    sl = reference_sleigh
    Iinv, rho_, kappa_, alpha_, beta_ = sl.full_args
    for om, u in np.random.default_rng(9).normal(size=(5, 2)):
        mu = sl.tensor @ [om, u, 0.0]
        dw, dv = reduced_rhs(0, np.array([om, u]), *sl.reduced_args)
        want = sl.L1 * dw + sl.Z * dv + om * mu[1] - kappa_ * rho_ * u - rho_ * beta_ * om
        got = fin_force(mu, Iinv, rho_, kappa_, alpha_, beta_)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-14)
        # as printed: -(1/(I^-1)_33) (I^-1 F)_3
        F = chaplygin_lamb_force(mu, Iinv @ mu, rho_, kappa_, alpha_, beta_)
        assert got == pytest.approx(-(Iinv @ F)[2] / Iinv[2, 2], rel=1e-14)


@pytest.mark.parametrize("l2_zero", [True, False], ids=["L2=0", "L2!=0"])
@given(data=st.data())
def test_constrained_solution_equals_reduced_solution(l2_zero, data):
    """Along solutions: (omega, v1, theta, x, y) of both systems agree to ~1e-9, v2 ~ 0."""
    sl = data.draw(sleighs(l2_zero=l2_zero))
    om0, u0 = data.draw(st.tuples(velocity, velocity))
    t = np.linspace(0, 8, 33)
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14, "t_eval": t}
    red = solve_ivp(reduced_rhs, (0, 8), [om0, u0, 0.2, 0.1, -0.3], args=sl.reduced_args, **opts)
    y0 = np.concatenate([sl.tensor @ [om0, u0, 0.0], [0.2, 0.1, -0.3]])
    con = solve_ivp(constrained_rhs, (0, 8), y0, args=sl.full_args, **opts)
    assert red.status == 0 and con.status == 0
    xi = sl.full_args[0] @ con.y[:3]
    scale = max(1.0, np.abs(red.y).max())
    np.testing.assert_allclose(xi[:2], red.y[:2], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(con.y[3:], red.y[2:], rtol=0, atol=1e-9 * scale)
    assert np.abs(xi[2]).max() <= 1e-10 * scale


# ---- the diagonalizing rotation maps solutions -----------------------------------------------
@given(sl=sleighs(l2_zero=False), seed=st.integers(0, 1000))
def test_diagonalizing_rotation_maps_vector_fields(sl, seed):
    P, tilde = sl.diagonalizing_rotation()
    for xi in np.random.default_rng(seed).normal(size=(4, 2)):
        lhs = P @ reduced_rhs(0, xi, *sl.reduced_args)
        rhs = reduced_rhs(0, P @ xi, *tilde.reduced_args)
        np.testing.assert_allclose(lhs, rhs, rtol=1e-12, atol=1e-13)


def test_diagonalizing_rotation_maps_solutions(reference_sleigh):
    sl = reference_sleigh
    P, tilde = sl.diagonalizing_rotation()
    t = np.linspace(0, 20, 81)
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14, "t_eval": t}
    xi0 = np.array([0.3, 1.4])
    a = solve_ivp(reduced_rhs, (0, 20), xi0, args=sl.reduced_args, **opts)
    b = solve_ivp(reduced_rhs, (0, 20), P @ xi0, args=tilde.reduced_args, **opts)
    np.testing.assert_allclose(P @ a.y, b.y, rtol=0, atol=1e-9)


# ---- degenerate cases ------------------------------------------------------------------------
def test_Z_L1_zero_is_simple_harmonic_with_period():
    """Z = L1 = 0: s = rho alpha, a linear centre with period 2 pi sqrt(D)/|rho alpha|."""
    sl = Sleigh(J=2.5, M=1.2, L1=0.0, L2=0.2, Z=0.0, rho=1.3, alpha=-0.9)
    T = 2 * math.pi * math.sqrt(sl.D) / abs(sl.rho_alpha)
    opts = {"method": "DOP853", "rtol": 1e-12, "atol": 1e-14}
    xi0 = np.array([0.4, 0.7])
    sol = solve_ivp(reduced_rhs, (0, T), xi0, args=sl.reduced_args, dense_output=True, **opts)
    np.testing.assert_allclose(sol.y[:, -1], xi0, rtol=0, atol=1e-10)
    assert np.abs(sol.sol(T / 2) - xi0).max() > 0.1


def test_alpha_zero_reduced_field_is_quadratic_and_ell_through_origin():
    """alpha = 0: s = L1 omega + Z v1 vanishes at the origin and the field is homogeneous
    quadratic (the zero-circulation system of the hydrodynamic sleigh)."""
    args = (2.5, 1.2, 0.4, 0.2, -0.6, 0.0)
    xi = np.array([0.3, -0.8])
    np.testing.assert_allclose(
        reduced_rhs(0, 2 * xi, *args), 4 * reduced_rhs(0, xi, *args), rtol=1e-15
    )
    assert equilibrium_function(0.0, 0.0, 0.4, -0.6, 0.0) == 0.0  # ell through the origin
    assert equilibrium_function(0.0, 0.0, 0.4, -0.6, -0.9) != 0.0  # but not when alpha != 0


@given(sl=sleighs(), om=st.floats(-2, 2))
def test_points_of_ell_are_equilibria(sl, om):
    _, _, L1_, _, Z_, ra = sl.reduced_args
    u = -(L1_ * om + ra) / Z_
    assert abs(equilibrium_function(om, u, L1_, Z_, ra)) <= 1e-13 * max(1, abs(u))
    assert np.abs(reduced_rhs(0, np.array([om, u]), *sl.reduced_args)).max() <= 1e-12 * max(
        1, u * u
    )


@given(sl=sleighs(), seed=st.integers(0, 1000))
def test_s_keeps_its_sign_along_solutions(sl, seed):
    """{s, H} = s g: the half-planes separated by ell are invariant (the 2D leaves)."""
    xi0 = np.random.default_rng(seed).normal(size=2)
    sol = solve_ivp(reduced_rhs, (0, 10), xi0, args=sl.reduced_args, rtol=1e-10, atol=1e-12)
    s = equilibrium_function(sol.y[0], sol.y[1], sl.L1, sl.Z, sl.rho_alpha)
    assert np.all(np.sign(s) == np.sign(s[0])) or abs(s[0]) < 1e-12


def test_reference_parameters_fixture(reference_sleigh):
    want = [REFERENCE[k] for k in ("J", "M", "L1", "L2", "Z")]
    assert reference_sleigh.reduced_args == (*want, REFERENCE["rho"] * REFERENCE["alpha"])


@given(sl=sleighs(), seed=st.integers(0, 1000))
def test_pose_rates_invert_printed_reconstruction_equations(sl, seed):
    """(E:Reconstruction_Equations_2D): theta' = omega, v1 = x' cos + y' sin,
    v2 = -x' sin + y' cos, for the pose rates of every unreduced system."""
    rng = np.random.default_rng(seed)
    y = rng.normal(size=6)
    omega, u1, u2 = sl.full_args[0] @ y[:3]
    for rhs, args in ((chaplygin_lamb_rhs, sl.full_args), (constrained_rhs, sl.full_args)):
        _, dx, dy = rhs(0, y, *args)[3:]
        th = y[3]
        assert rhs(0, y, *args)[3] == omega
        assert dx * math.cos(th) + dy * math.sin(th) == pytest.approx(u1, abs=1e-14)
        assert -dx * math.sin(th) + dy * math.cos(th) == pytest.approx(u2, abs=1e-14)
    red = reduced_rhs(0, np.array([omega, u1, y[3], 0.0, 0.0]), *sl.reduced_args)
    assert red[3] * math.cos(y[3]) + red[4] * math.sin(y[3]) == pytest.approx(u1, abs=1e-14)
    assert -red[3] * math.sin(y[3]) + red[4] * math.cos(y[3]) == pytest.approx(0.0, abs=1e-14)
