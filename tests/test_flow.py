"""The potential-flow solver against references it does not contain: the ellipse's closed
forms and exact flow, conformal maps (Joukowski, Karman-Trefftz, Schwarz-Christoffel maps of
regular polygons), the Milne-Thomson circle theorem, the Chaplygin-Lamb equations for the
pressure force, unsteady Bernoulli by finite differences in time, conservation of
circulation, symmetry and rigid motions of the shape; then convergence and refusals."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from conformal import ConformalBody, laurent
from conftest import frames
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import gamma

from hydrosleigh.flow import ConvergenceError, PotentialFlow
from hydrosleigh.model import change_of_frame, change_of_frame_circulation, ellipse_added_inertia
from hydrosleigh.shapes import (
    Ellipse,
    FourierCurve,
    JoukowskiFoil,
    KarmanTrefftzFoil,
    Naca4,
    Outline,
    Polygon,
)

TWO_PI = 2 * math.pi
ZC, LAM = -0.08 + 0.1j, 1.0  # the Joukowski and Karman-Trefftz foils of these tests


def rel(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / np.abs(np.asarray(b)).max()


@cache
def flow(name: str) -> PotentialFlow:
    """The flows shared by the tests (built once)."""
    shapes = {
        "ellipse": (Ellipse(2.0, 1.0), {}),
        "square": (Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]), {"nodes": 1024}),
        "fourier": (FourierCurve({1: 1.0, 0: 0.3 - 0.2j, 2: 0.1j, -2: 0.12, 3: 0.03}), {}),
        "joukowski": (JoukowskiFoil(ZC, LAM), {}),
        "kt": (KarmanTrefftzFoil(ZC, LAM, 0.3), {}),
        "naca0012": (Naca4("0012"), {"nodes": 2048}),
    }
    shape, kw = shapes[name]
    return PotentialFlow(shape, **kw)


def joukowski_map_coefficients(zc, lam, terms=60):
    """``z = zc + R eta + lam^2/(zc + R eta)`` as ``a_0 eta + a_1 + a_2/eta + ...``."""
    R = abs(lam - zc)
    a = np.zeros(terms + 2, complex)
    a[0], a[1] = R, zc
    a[2:] = lam**2 * (-zc) ** np.arange(terms) / R ** np.arange(1, terms + 1)
    return a


# ---- the ellipse ---------------------------------------------------------------------------
@pytest.mark.parametrize("axes", [(2.0, 1.0), (1.0, 1.0), (3.0, 0.5), (1.0, 0.1)])
def test_ellipse_against_closed_form_with_at_most_1024_nodes(axes):
    f = PotentialFlow(Ellipse(*axes))
    assert f.nodes <= 1024 and f.error < 1e-10
    want = ellipse_added_inertia(*axes, 1.0)
    assert np.abs(f.added_inertia() - want).max() <= 1e-12 * np.abs(want).max()
    assert abs(f.centre_of_circulation) <= 1e-13


@given(frame=frames, rho=st.floats(0.3, 2.0), kappa=st.floats(-3.0, 3.0))
def test_ellipse_in_displaced_rotated_frames(frame, rho, kappa):
    r, s, u = frame
    f = flow("ellipse")
    want = change_of_frame(ellipse_added_inertia(2.0, 1.0, rho), (r, s), u)
    assert np.abs(f.added_inertia(rho, (r, s), u) - want).max() <= 1e-12 * np.abs(want).max()
    np.testing.assert_allclose(
        f.circulation_constants(kappa, (r, s), u),
        change_of_frame_circulation(0.0, 0.0, kappa, (r, s), u),
        atol=1e-12 * (1 + abs(kappa)),
    )


def test_measured_outline_of_an_ellipse_converges_to_the_ellipse():
    """The spline through 400 points of the ellipse is within O(h^4) of it; so is its flow."""
    th = TWO_PI * np.arange(400) / 400
    f = PotentialFlow(Outline(np.c_[2 * np.cos(th), np.sin(th)]), nodes=1024)
    assert rel(f.added_inertia(), ellipse_added_inertia(2.0, 1.0, 1.0)) < 1e-7
    assert abs(f.centre_of_circulation) < 1e-8


def test_circle_has_no_added_moment_and_isotropic_mass():
    f = PotentialFlow(Ellipse(1.5, 1.5))
    np.testing.assert_allclose(
        f.added_inertia(2.0), 2.0 * math.pi * np.diag([0, 2.25, 2.25]), atol=1e-13
    )


def exact_ellipse_flow(A, B, z):
    """Exact w and dw/dz of the three modes and the unit circulation about the ellipse, from
    its map ``z = c eta + d/eta`` (tests/conformal.py)."""
    c, d = (A + B) / 2, (A - B) / 2
    root = np.sqrt(z * z - 4 * c * d)
    eta = np.where(np.abs(z + root) >= np.abs(z - root), z + root, z - root) / (2 * c)
    e = ConformalBody([c, 0.0, d], n=64).potentials()
    dz = c - d / eta**2
    w = np.column_stack([laurent(e, eta), np.log(eta) / (TWO_PI * 1j)])
    dw = np.column_stack([laurent(e, eta, derivative=True), 1 / (TWO_PI * 1j * eta)]) / dz[:, None]
    return w, dw


def test_fields_next_to_and_far_from_the_ellipse_are_exact():
    """Close evaluation: at distances 1e-8 to 10 from the boundary, between nodes."""
    f = flow("ellipse")
    rng = np.random.default_rng(7)
    t = TWO_PI * rng.random(400)
    normal = np.cos(t) + 2j * np.sin(t)  # along the gradient of (x/2)^2 + y^2
    z = 2 * np.cos(t) + 1j * np.sin(t) + normal / np.abs(normal) * 10 ** rng.uniform(-8, 1, t.size)
    w, dw = exact_ellipse_flow(2.0, 1.0, z)
    for k, xi in enumerate(np.eye(4)):
        got_u = f.velocity(z, xi[:3], xi[3])
        np.testing.assert_allclose(got_u, np.conj(dw[:, k]), atol=2e-12 * np.abs(dw[:, k]).max())
        got_phi = f.potential(z, xi[:3], xi[3])
        np.testing.assert_allclose(got_phi, w[:, k].real, atol=1e-12)
        psi = f.stream_function(z, xi[:3], xi[3]) - w[:, k].imag
        assert (
            np.ptp(psi) < 1e-12
        )  # the exact stream function of the circulation differs by a constant


# ---- conformal maps: Joukowski and Karman-Trefftz ------------------------------------------
def test_joukowski_added_inertia_against_conformal_map():
    f = flow("joukowski")
    a = joukowski_map_coefficients(ZC, LAM)
    body = ConformalBody(a)
    assert rel(f.added_inertia(), body.added_inertia()) < 1e-10
    # translational entries in closed form: P = rho (2 pi |c|^2 - S) V - 2 pi rho c c_1 conj(V)
    c, c1, S = a[0], a[2], body.area()
    g = c * c1
    base = 2 * math.pi * abs(c) ** 2 - S
    M = np.array(
        [[base - TWO_PI * g.real, -TWO_PI * g.imag], [-TWO_PI * g.imag, base + TWO_PI * g.real]]
    )
    np.testing.assert_allclose(f.added_inertia()[1:, 1:], M, atol=1e-10 * np.abs(M).max())
    # the centre of circulation of a Joukowski foil is the centre of its circle
    assert abs(f.centre_of_circulation - ZC) < 1e-10


def kutta_translation(V, zc=ZC, lam=LAM):
    """Kutta circulation of a body moving with velocity V for a map z ~ R eta at infinity with
    the trailing edge at eta_te = (lam - zc)/R: dW/deta = 0 there gives
    kappa = 4 pi Im(V conj(R)/eta_te) (Milne-Thomson, *Theoretical Aerodynamics*, 5.31)."""
    R = abs(lam - zc)
    return 4 * math.pi * (V * R / ((lam - zc) / R)).imag


@pytest.mark.parametrize("V", [1.0, 1j, 0.6 - 0.8j, -1.0])
def test_kutta_circulation_of_karman_trefftz_foil(V):
    got = flow("kt").kutta_circulation((0.0, V.real, V.imag))
    # measured 1.2e-7 at 1536 nodes: the fit of the edge's expansion limits it (docs/fluid.md)
    assert got == pytest.approx(kutta_translation(V), rel=3e-7)


def test_kutta_circulation_of_joukowski_foil_all_modes():
    f = flow("joukowski")
    for V in (1.0, 1j, 0.6 - 0.8j):
        assert f.kutta_circulation((0.0, V.real, V.imag)) == pytest.approx(
            kutta_translation(V), rel=1e-7
        )
    # rotation: dW_omega/deta = 0 at the edge's preimage, W_omega from the map
    a = joukowski_map_coefficients(ZC, LAM)
    eta_te = (LAM - ZC) / abs(LAM - ZC)
    slope = laurent(ConformalBody(a).potentials()[:1], eta_te, derivative=True)[0, 0]
    want = (-2j * math.pi * eta_te * slope).real
    assert f.kutta_circulation((1.0, 0.0, 0.0)) == pytest.approx(want, rel=1e-7)


def test_kutta_makes_the_velocity_at_the_trailing_edge_finite():
    f = flow("kt")
    te = f.shape.trailing_edge
    xi = (0.3, -1.0, 0.2)
    kappa = f.kutta_circulation(xi)
    r = np.array([1e-3, 1e-4, 1e-5])
    z = te.point + r * te.direction  # along the wake line, outside the body
    with_kutta = np.abs(f.velocity(z, xi, kappa))
    # bounded (it varies like r^(2 nu - 1), nu = pi/(2 pi - tau)), while any other
    # circulation adds the circulatory flow, singular like r^(nu - 1)
    assert 0.8 < with_kutta[-1] / with_kutta[0] < 1.25
    nu = math.pi / (2 * math.pi - te.angle)
    singular = np.abs(f.velocity(z, (0, 0, 0), 1.0))
    assert singular[-1] / singular[0] == pytest.approx(100 ** (1 - nu), rel=0.05)


def test_kutta_refuses_shapes_without_trailing_edge():
    with pytest.raises(ValueError, match="no sharp trailing edge"):
        flow("ellipse").kutta_circulation((0, 1, 0))


def test_symmetric_foil_has_no_circulation_at_zero_incidence():
    f = flow("naca0012")
    assert abs(f.kutta_circulation((0.0, -1.0, 0.0))) < 1e-9
    # and the circulation is odd in the incidence
    up, down = f.kutta_circulation((0, -1, 0.1)), f.kutta_circulation((0, -1, -0.1))
    assert up == pytest.approx(-down, rel=1e-8) and up > 0.0


# ---- polygons --------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [3, 4, 6, 8])
def test_regular_polygon_added_mass_against_schwarz_christoffel(n):
    """Exterior map of the regular n-gon: z = C int (1 - zeta^-n)^(2/n) dzeta
    = C zeta 2F1(-2/n, -1/n; 1 - 1/n; zeta^-n); the vertex z(1) = C G(1-1/n) G(1+2/n)/G(1+1/n)
    (Gauss), no 1/zeta term, so the added mass is rho (2 pi C^2 - S) for both translations."""
    vertex = 1.3
    C = vertex * gamma(1 + 1 / n) / (gamma(1 - 1 / n) * gamma(1 + 2 / n))
    S = n / 2 * vertex**2 * math.sin(TWO_PI / n)
    f = PotentialFlow(Polygon(vertex * np.exp(2j * np.pi * np.arange(n) / n)), tol=1e-10)
    tensor = f.added_inertia()
    want = TWO_PI * C * C - S
    assert tensor[1, 1] == pytest.approx(want, rel=1e-9) and tensor[2, 2] == pytest.approx(
        want, rel=1e-9
    )
    assert (
        abs(tensor[1, 2]) < 1e-10 * want and abs(tensor[0, 1]) < 1e-10 and abs(tensor[0, 2]) < 1e-10
    )
    assert abs(f.centre_of_circulation) < 1e-10


def test_square_against_the_published_table():
    """The square of side 2a (a = 1): m11 = m22 = 4.754 rho a^2 and m66 = 0.725 rho a^4, the
    values of Newman's table of two-dimensional added masses (*Marine Hydrodynamics*, 1977,
    section 4.13), as they are usually quoted; to the digits published. (The book itself
    was not at hand: the exact check of the translational entries is the Schwarz-Christoffel
    closed form above, of the rotational one the self-convergence below.)"""
    tensor = flow("square").added_inertia()
    assert round(tensor[1, 1], 3) == round(tensor[2, 2], 3) == 4.754
    assert round(tensor[0, 0], 3) == 0.725


def test_square_rotation_by_self_convergence():
    fine = PotentialFlow(Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]), nodes=2048)
    coarse = flow("square")
    assert abs(fine.added_inertia()[0, 0] - coarse.added_inertia()[0, 0]) < 1e-8
    assert coarse.error < 1e-8 and fine.error < 1e-8


# ---- boundary condition, circulation, decay --------------------------------------------------
@pytest.mark.parametrize("name", ["ellipse", "square", "fourier", "kt", "joukowski"])
def test_boundary_is_a_streamline_of_the_relative_flow_between_nodes(name):
    f = flow(name)
    rng = np.random.default_rng(11)
    z = np.concatenate([arc.evaluate(rng.uniform(0.05, 0.95, 40))[0] for arc in f.shape.arcs])
    xi, kappa = (0.7, 1.0, -0.4), 1.3
    psi = f.stream_function(z, xi, kappa, relative=True)
    assert np.all(np.isfinite(psi))
    scale = f.shape.size**2
    assert np.ptp(psi) < 1e-9 * scale


@pytest.mark.parametrize("name", ["fourier", "square", "naca0012"])
def test_circulation_of_phi0_is_one_on_near_and_far_contours(name):
    f = flow(name)
    t = TWO_PI * np.arange(2048) / 2048
    centre = f.shape.interior_point
    reach = np.abs(f.shape.outline(4096) - centre).max()
    for radius in (1.02, 3.0):
        contour = centre + radius * reach * np.exp(1j * t)
        u = f.velocity(contour, (0, 0, 0), 1.0)
        dz = 1j * (contour - centre) * (TWO_PI / t.size)
        gamma_ = np.sum((np.conj(u) * dz).real)
        assert gamma_ == pytest.approx(1.0, abs=1e-10)
        # the Kirchhoff modes carry no circulation
        assert abs(np.sum((np.conj(f.velocity(contour, (1, 1, 1), 0.0)) * dz).real)) < 1e-10


def test_velocity_decays_like_r_squared_without_circulation_and_r_with():
    f = flow("fourier")
    r = np.array([1e3, 1e4, 1e5])
    z = r * np.exp(0.7j)
    u0 = np.abs(f.velocity(z, (0.3, 1.0, -0.5)))
    u1 = np.abs(f.velocity(z, (0.3, 1.0, -0.5), 2.0))
    np.testing.assert_allclose(u0 * r**2 / (u0[-1] * r[-1] ** 2), 1.0, atol=0.005)
    np.testing.assert_allclose(u1 * r, 2.0 / TWO_PI, rtol=0.005)


def test_points_inside_are_masked():
    f = flow("square")
    z = np.array([0.0, 0.5 + 0.5j, 2.0, 0.999 + 0.999j, 1.001])
    assert f.inside(z).tolist() == [True, True, False, True, False]
    assert np.isnan(f.velocity(z, (1, 0, 0))[:2]).all() and np.isfinite(f.velocity(z, (1, 0, 0))[2])


# ---- symmetry and rigid motions --------------------------------------------------------------
def test_symmetric_shapes_give_the_zeros_they_must():
    # reflection y -> -y flips omega and v2: the omega-v1 and v1-v2 entries vanish
    t = flow("naca0012").added_inertia()
    assert abs(t[0, 1]) < 1e-10 * abs(t).max() and abs(t[1, 2]) < 1e-10 * abs(t).max()
    assert abs(flow("naca0012").centre_of_circulation.imag) < 1e-10
    S = flow("square").added_inertia()
    assert np.abs(S - np.diag(np.diag(S))).max() < 1e-12 and S[1, 1] == pytest.approx(
        S[2, 2], rel=1e-12
    )


@given(frame=frames)
@settings(max_examples=6)
def test_a_moved_copy_of_the_shape_transforms_by_se2(frame):
    """The same body placed elsewhere in its frame: the solver's tensor and centre in the copy's
    frame are those of the original carried by the change of frame (hydrosleigh.se2)."""
    r, s, u = frame
    original = flow("fourier")
    modes = dict(original.shape.modes)
    # the copy is the original seen from a frame at (r, s) rotated by u: Z = e^{-iu} (z - d)
    d, turn = complex(r, s), np.exp(-1j * u)
    moved = {k: c * turn for k, c in modes.items()}
    moved[0] = (modes.get(0, 0) - d) * turn
    copy = PotentialFlow(FourierCurve(moved))
    want = original.added_inertia(1.0, (r, s), u)
    assert rel(copy.added_inertia(), want) < 1e-11
    kappa = 1.7
    np.testing.assert_allclose(
        copy.circulation_constants(kappa),
        original.circulation_constants(kappa, (r, s), u),
        atol=1e-11,
    )
    assert abs(copy.centre_of_circulation - (original.centre_of_circulation - d) * turn) < 1e-11


def test_space_frame_fields_are_the_body_fields_moved():
    f = flow("fourier")
    pose = (0.8, 1.5, -2.0)
    zb = np.array([3.0 + 1j, -2.5 - 0.5j, 0.2 + 2.9j])
    zs = np.exp(1j * pose[0]) * zb + complex(*pose[1:])
    xi, kappa = (0.4, -1.0, 0.3), 0.9
    np.testing.assert_allclose(
        f.velocity(zs, xi, kappa, pose),
        np.exp(1j * pose[0]) * f.velocity(zb, xi, kappa),
        atol=1e-14,
    )
    np.testing.assert_allclose(
        f.stream_function(zs, xi, kappa, pose, relative=True),
        f.stream_function(zb, xi, kappa, relative=True),
        atol=1e-14,
    )
    dphi = f.potential(zs, xi, kappa, pose) - f.potential(zb, xi, kappa)
    np.testing.assert_allclose(
        dphi, kappa * pose[0] / TWO_PI, atol=1e-14
    )  # angle from the space axes


# ---- pressure and force ----------------------------------------------------------------------
def chaplygin_lamb_fluid_wrench(tensor, alpha, beta, kappa, rho, xi, xi_dot):
    """The fluid's part of (E:Kirchhoff_1_2D_circulation): with p_F = I_F xi,
    torque = v2 p1F - v1 p2F - rho (alpha v1 + beta v2) - (I_F xi_dot)_0,
    F1 = omega p2F - kappa rho v2 + rho alpha omega - (I_F xi_dot)_1,
    F2 = -omega p1F + kappa rho v1 + rho beta omega - (I_F xi_dot)_2."""
    omega, v1, v2 = xi
    p = tensor @ xi
    acc = tensor @ xi_dot
    return np.array([
        v2 * p[1] - v1 * p[2] - rho * (alpha * v1 + beta * v2) - acc[0],
        omega * p[2] - kappa * rho * v2 + rho * alpha * omega - acc[1],
        -omega * p[1] + kappa * rho * v1 + rho * beta * omega - acc[2],
    ])  # fmt: skip


@pytest.mark.parametrize("name", ["ellipse", "fourier"])
@given(seed=st.integers(0, 10_000), rho=st.floats(0.3, 2.0))
@settings(max_examples=10)
def test_pressure_force_is_the_chaplygin_lamb_force(name, seed, rho):
    f = flow(name)
    rng = np.random.default_rng(seed)
    xi, xi_dot, kappa = rng.normal(size=3), rng.normal(size=3), rng.normal()
    tensor = f.added_inertia(rho)
    alpha, beta = f.circulation_constants(kappa)
    want = chaplygin_lamb_fluid_wrench(tensor, alpha, beta, kappa, rho, xi, xi_dot)
    got = f.force(xi, xi_dot, kappa, rho)
    assert np.abs(got - want).max() <= 1e-10 * (1 + np.abs(want).max())


def test_pressure_force_rejects_the_sign_of_the_paper_definition():
    """(E:circ_constants) gives alpha + i beta = +kappa c: the torque then misses by
    2 rho kappa (c x V)."""
    f = flow("fourier")
    c = f.centre_of_circulation
    assert abs(c) > 0.2
    xi, kappa, rho = np.array([0.0, c.real, c.imag]) / abs(c), 1.5, 1.0
    tensor = f.added_inertia(rho)
    paper = chaplygin_lamb_fluid_wrench(
        tensor, kappa * c.real, kappa * c.imag, kappa, rho, xi, np.zeros(3)
    )
    library = chaplygin_lamb_fluid_wrench(
        tensor, *f.circulation_constants(kappa), kappa, rho, xi, np.zeros(3)
    )
    got = f.force(xi, np.zeros(3), kappa, rho)
    assert np.abs(got - library).max() < 1e-10
    # the paper's sign misses the torque by 2 rho kappa (c . V)
    assert got[0] - paper[0] == pytest.approx(2 * rho * kappa * abs(c), rel=1e-10)


@pytest.mark.parametrize("name", ["ellipse", "fourier", "joukowski"])
def test_steady_translation_gives_kutta_zhukowski_lift_and_no_drag(name):
    f = flow(name)
    for V in (1.0, 0.3 - 0.7j):
        xi = (0.0, V.real, V.imag)
        # at a cusp the pressure of a flow with an infinite edge velocity is not integrable
        # on the surface: there only the Kutta circulation gives a force
        kappa = f.kutta_circulation(xi) if name == "joukowski" else 2.0
        F = f.force(xi, (0, 0, 0), kappa=kappa, rho=1.2)
        lift = complex(F[1], F[2])
        # the cusp's pressure, bounded with the Kutta circulation, is the slowest to converge
        tol = 1e-6 if name == "joukowski" else 1e-10
        assert abs(lift - 1j * 1.2 * kappa * V) < tol * (1 + abs(kappa))


def test_pressure_is_unsteady_bernoulli_by_finite_differences_in_time():
    """p = -rho (dPhi/dt + |grad Phi|^2/2) at fixed space points, dPhi/dt by central
    differences of the space-frame potential along the motion (second-order poses)."""
    f = flow("fourier")
    xi, xi_dot, kappa, rho = np.array([0.6, 0.8, -0.3]), np.array([0.4, -0.5, 0.7]), 1.1, 1.3
    pose0 = np.array([0.3, 0.2, -0.1])
    z = np.array([3.0 + 0.5j, -2.0 + 2.0j, 0.3 - 2.6j])

    def pose(dt):
        theta, x, y = pose0
        v = np.exp(1j * theta) * complex(xi[1], xi[2])
        a = np.exp(1j * theta) * (
            1j * xi[0] * complex(xi[1], xi[2]) + complex(xi_dot[1], xi_dot[2])
        )
        p = complex(x, y) + v * dt + 0.5 * a * dt * dt
        return (theta + xi[0] * dt + 0.5 * xi_dot[0] * dt * dt, p.real, p.imag)

    dt = 1e-4
    phi = [f.potential(z, xi + s * dt * xi_dot, kappa, pose(s * dt)) for s in (-1, 1)]
    dphi = (phi[1] - phi[0]) / (2 * dt)
    u = f.velocity(z, xi, kappa, pose(0.0))
    want = -rho * (dphi + 0.5 * np.abs(u) ** 2)
    got = f.pressure(z, xi, xi_dot, kappa, rho, pose(0.0))
    np.testing.assert_allclose(got, want, atol=1e-7)


def test_pressure_vanishes_at_infinity():
    f = flow("fourier")
    z = np.array([1e4, 1e5j])
    assert np.abs(f.pressure(z, (0.8, 1.0, -0.4), (0.3, 0.2, 0.1), 1.5, 1.0)).max() < 1e-3


# ---- point vortices --------------------------------------------------------------------------
def test_vortex_outside_a_circle_against_the_circle_theorem():
    """Unit vortex at z_v outside |z| = a with no circulation around the circle: image -1 at
    a^2/conj(z_v) and +1 at the centre (Milne-Thomson, *Theoretical Hydrodynamics*, 13.6)."""
    a = 1.2
    f = PotentialFlow(Ellipse(a, a))
    zv = 1.9 + 0.7j
    z = np.array([2.5 + 0.0j, -1.5 + 1.5j, 0.3 - 1.4j, 10.0j])
    w, u = f.vortex_flow(z, zv)
    image = a * a / np.conj(zv)
    want = (np.log(z - zv) - np.log(z - image) + np.log(z)) / (TWO_PI * 1j)
    dwant = (1 / (z - zv) - 1 / (z - image) + 1 / z) / (TWO_PI * 1j)
    np.testing.assert_allclose(u, np.conj(dwant), atol=1e-13)
    assert np.ptp(w.imag - want.imag) < 1e-13  # stream functions up to a constant


def test_vortex_flow_leaves_the_body_a_streamline_without_circulation():
    f = flow("square")
    zv = 1.6 + 0.4j
    rng = np.random.default_rng(2)
    zb = np.concatenate([arc.evaluate(rng.uniform(0.1, 0.9, 20))[0] for arc in f.shape.arcs])
    w, _ = f.vortex_flow(zb, zv)
    assert np.ptp(w.imag) < 1e-9
    t = TWO_PI * np.arange(1024) / 1024
    ring = 1.5 * np.exp(1j * t)  # around the body (corners at 1.41), not the vortex (1.65)
    _, u = f.vortex_flow(ring, zv)
    assert abs(np.sum((np.conj(u) * 1j * ring).real) * TWO_PI / t.size) < 1e-10
    with pytest.raises(ValueError, match="outside the body"):
        f.vortex_flow(zb, 0.2 + 0.1j)


# ---- convergence -----------------------------------------------------------------------------
def test_convergence_is_geometric_on_a_smooth_body_and_at_corners():
    """Panels converge geometrically in their number on a smooth body; with the corners
    compressed (RCIP) the square converges as fast, to its Schwarz-Christoffel map."""
    smooth = Ellipse(3.0, 0.6)
    want = ellipse_added_inertia(3.0, 0.6, 1.0)
    ns = np.array([64, 96, 128, 160])
    err = np.array([rel(PotentialFlow(smooth, nodes=int(n)).added_inertia(), want) for n in ns])
    slope = np.polyfit(ns, np.log(err), 1)[0]  # log(error) linear in N: exponential
    assert slope < -0.05 and np.all(np.diff(np.log(err)) < 0)
    square = Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)])
    exact = TWO_PI * (gamma(1.25) / (gamma(0.75) * gamma(1.5))) ** 2 * 2 - 4  # vertex at sqrt 2
    errc = [abs(PotentialFlow(square, nodes=n).added_inertia()[1, 1] - exact) / exact
            for n in (320, 384)]  # fmt: skip
    assert max(errc) < 1e-12


# ---- refusals --------------------------------------------------------------------------------
hostile = st.one_of(
    st.none(), st.text(max_size=3), st.booleans(), st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4), st.complex_numbers(),
)  # fmt: skip


@pytest.mark.parametrize(
    "kwargs, err, match",
    [
        ({"shape": "circle"}, TypeError, "shape must be"),
        ({"nodes": 10}, ValueError, "nodes must be >="),
        ({"nodes": 64.0}, TypeError, "nodes must be an integer"),
        ({"tol": 0.0}, ValueError, "tol must be > 0"),
        ({"nodes": 200}, ValueError, "nodes must be a multiple of 16"),
        ({"nodes": 1_000_000}, ValueError, r"GB \(12200000000 bytes\), beyond the budget"),
        ({"max_nodes": 8}, ValueError, "max_nodes must be >="),
    ],
)
def test_potential_flow_refusals(kwargs, err, match):
    args = {"shape": Ellipse(2.0, 1.0)} | kwargs
    with pytest.raises(err, match=match):
        PotentialFlow(**args)


def test_unreachable_tolerance_raises_convergence_error():
    with pytest.raises(ConvergenceError, match="raise max_nodes"):
        PotentialFlow(Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]), tol=1e-14, max_nodes=256)


@given(xi=hostile, kappa=hostile)
def test_field_methods_refuse_hostile_velocities(xi, kappa):
    f = flow("ellipse")
    try:
        out = f.velocity(np.array([3.0]), xi, kappa)
    except (TypeError, ValueError) as err:
        assert "xi" in str(err) or "kappa" in str(err)
    else:
        assert np.all(np.isfinite(out))


@given(z=hostile, pose=hostile)
def test_field_methods_refuse_hostile_points_and_poses(z, pose):
    f = flow("ellipse")
    try:
        out = f.stream_function(z, (1, 0, 0), 0.0, pose)
    except (TypeError, ValueError) as err:
        assert "z" in str(err) or "pose" in str(err)
    else:
        assert np.shape(out) == np.shape(z)


@given(bad=hostile)
def test_coefficient_methods_refuse_hostile_input(bad):
    f = flow("ellipse")
    for call, name in [
        (lambda: f.added_inertia(bad), "rho"),
        (lambda: f.added_inertia(1.0, bad), "origin"),
        (lambda: f.added_inertia(1.0, (0, 0), bad), "angle"),
        (lambda: f.circulation_constants(bad), "kappa"),
        (lambda: f.force((1, 0, 0), bad), "xi_dot"),
        (lambda: f.pressure(np.array([3.0]), (1, 0, 0), (0, 0, 0), 0.0, bad), "rho"),
        (lambda: f.vortex_flow(np.array([3.0]), bad), "z_vortex"),
    ]:
        try:
            call()
        except (TypeError, ValueError) as err:
            assert name in str(err)


@pytest.mark.parametrize("name", ["kt", "naca0012"])
def test_pressure_force_on_foils_with_the_kutta_circulation(name):
    """At a graded wedge with the Kutta circulation the pressure is bounded and the boundary
    integral gives the Chaplygin-Lamb force too."""
    f = flow(name)
    xi, xi_dot, rho = np.array([0.2, -1.0, 0.1]), np.array([0.3, 0.1, -0.2]), 1.1
    kappa = f.kutta_circulation(xi)
    tensor = f.added_inertia(rho)
    want = chaplygin_lamb_fluid_wrench(
        tensor, *f.circulation_constants(kappa), kappa, rho, xi, xi_dot
    )
    # measured 1.2e-7 (Karman-Trefftz) and 1e-9 (NACA 0012) relative to the largest entry:
    # the Kutta circulation's fit limits the pressure near the edge (docs/fluid.md)
    assert np.abs(f.force(xi, xi_dot, kappa, rho) - want).max() < 3e-7 * np.abs(want).max()


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda f: f.added_inertia(1e300), "rho must be at most"),
        (lambda f: f.circulation_constants(1e300), "kappa must be at most"),
        (lambda f: f.velocity(np.array([3.0]), (1e200, 0, 0)), "xi must be at most"),
        (lambda f: f.velocity(np.array([3.0]), (1, 0, 0), 0.0, (0.0, 1e200, 0.0)), "pose must be"),
        (lambda f: f.added_inertia(1.0, (1e200, 0.0)), "origin must be at most"),
    ],
)
def test_overflowing_parameters_are_refused(call, match):
    with pytest.raises(ValueError, match=match):
        call(flow("ellipse"))


def test_results_that_would_overflow_are_refused():
    """Within the bounds, a huge body with huge parameters can still overflow: refused."""
    big = PotentialFlow(Ellipse(1e50, 5e49), nodes=64)
    with pytest.raises(ValueError, match="rho, origin are too large"):
        big.added_inertia(1e100, (1e100, 0.0))
    with pytest.raises(ValueError, match="are too large: the result overflows"):
        big.pressure(np.array([3e50]), (1e100, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0, 1e100)
    assert np.all(np.isfinite(big.added_inertia()))
