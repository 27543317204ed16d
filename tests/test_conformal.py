"""Exterior conformal maps (issue 15, part 1): closed forms against the general paths, the
conformal centre and the capacity against the flow solver and known values, the Kirchhoff
potentials and added inertia against PotentialFlow and tests/conformal.py, the Green's
function, Routh's correction and the vortex flow against PotentialFlow, the inverse, and
refusals of hostile input."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest
from conformal import ConformalBody
from hypothesis import example, given, settings
from hypothesis import strategies as st
from scipy.special import gamma, zeta
from test_flow import joukowski_map_coefficients
from test_flow_convergence import star

from hydrosleigh.flow import ConformalMap, ConvergenceError, PotentialFlow, conformal
from hydrosleigh.flow.conformal import (
    KarmanTrefftzMap,
    SchwarzChristoffelMap,
    TrailingEdgeMap,
    _series_tail,
)
from hydrosleigh.shapes import (
    Ellipse,
    FourierCurve,
    JoukowskiFoil,
    KarmanTrefftzFoil,
    Naca4,
    Outline,
    Polygon,
)

TWO_PI = 2.0 * math.pi
ZC = -0.1 + 0.12j
SHAPES = {
    "ellipse": Ellipse(2.0, 1.0),
    "fourier": FourierCurve({1: 1.0, 0: 0.3 - 0.2j, 2: 0.1j, -2: 0.12, 3: 0.03}),
    "joukowski": JoukowskiFoil(ZC, 1.0),
    "kt": KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3),
    "square": Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]),
    "pentagon": Polygon([(0, 0), (2, 0), (2, 2), (1, 0.5), (0, 2)]),  # one reflex corner
    "naca0012": Naca4("0012"),
    "naca2412": Naca4("2412"),
}


@cache
def cmap(name: str):
    return ConformalMap.from_shape(SHAPES[name])


@cache
def flow(name: str) -> PotentialFlow:
    nodes = {"square": 1024, "pentagon": 2048, "naca0012": 2048}.get(name)
    return PotentialFlow(SHAPES[name], nodes=nodes)


def blob(n: int) -> Outline:
    """A measured outline: ``n`` points of a smooth non-convex blob."""
    t = TWO_PI * np.arange(n) / n
    r = 1.0 + 0.2 * np.cos(3 * t) + 0.1 * np.sin(2 * t)
    return Outline(np.c_[2.0 * r * np.cos(t), r * np.sin(t)])


def wobbly(n: int) -> Outline:
    """A measured outline: ``n`` points of a curve with 5- and 9-fold lobes."""
    t = TWO_PI * np.arange(n) / n
    r = 1.0 + 0.15 * np.cos(5 * t) + 0.05 * np.sin(9 * t)
    return Outline(np.c_[r * np.cos(t), 0.7 * r * np.sin(t)])


def exterior_points(rng, n=60):
    """Points ``|zeta| > 1``, some within 1e-9 of the circle."""
    radius = 1.0 + np.concatenate([10 ** rng.uniform(-9, -3, n // 3), rng.uniform(0, 3, n)])
    return radius * np.exp(TWO_PI * 1j * rng.random(radius.size))


# ---- every shape gets a map, and it knows its accuracy ---------------------------------------
@pytest.mark.parametrize(
    ("name", "kind"),
    [("ellipse", ConformalMap), ("fourier", ConformalMap), ("joukowski", KarmanTrefftzMap),
     ("kt", KarmanTrefftzMap), ("square", SchwarzChristoffelMap),
     ("pentagon", SchwarzChristoffelMap), ("naca0012", TrailingEdgeMap),
     ("naca2412", TrailingEdgeMap)],
)  # fmt: skip
def test_every_map_reaches_its_tolerance(name, kind):
    m = cmap(name)
    assert isinstance(m, kind)
    assert m.error < 1e-10


def test_a_measured_outline_of_1000_points_to_1e_10():
    m = ConformalMap.from_shape(blob(1000), tol=1e-10)
    assert m.error < 1e-10
    # the measured mismatch is real: a coarser tolerance gives a larger one
    assert 1e-10 < ConformalMap.from_shape(blob(1000), tol=1e-6).error < 1e-5


def test_a_wobbly_outline_of_1000_points_to_1e_10():
    """Its spline's knots leave Laurent coefficients of 1e-14 at k = 32000: Wegmann's method
    at 2^17 points stopped at 1.5e-10 (and returned it); at 2^18 it reaches 6.9e-12."""
    assert ConformalMap.from_shape(wobbly(1000), tol=1e-10).error < 1e-10


@cache
def naca(digits: str) -> tuple[TrailingEdgeMap, PotentialFlow]:
    return ConformalMap.from_shape(Naca4(digits)), PotentialFlow(Naca4(digits))


@pytest.mark.parametrize("digits", ["0001", "0002", "1401", "2401", "4412"])
def test_thin_and_cambered_naca_sections_against_the_flow_solver(digits):
    """Thin sections (the leading edge a circle of radius 1.1 t^2) and cambered ones (the
    maximum camber a corner of 6e-4 rad for 4412, opened by its factor) reach 1e-10."""
    m, f = naca(digits)
    assert isinstance(m, TrailingEdgeMap)
    assert m.error < 1e-10
    # the two methods agree within their stated errors (the tensor moves with the boundary)
    bound = m.error + f.error
    want = f.added_inertia()
    assert np.abs(m.added_inertia() - want).max() <= 10 * bound * np.abs(want).max()
    assert abs(m.a0 - f.centre_of_circulation) <= 10 * bound
    # the opened map on the circle by one FFT (its Laurent coefficients folded) is the series
    n = 1000
    F = m.inner_map
    np.testing.assert_allclose(F._on_circle(n), F(np.exp(TWO_PI * 1j * np.arange(n) / n)),
                               rtol=0, atol=1e-13)  # fmt: skip


@settings(max_examples=5)
@given(
    radii=st.lists(st.floats(0.5, 1.5), min_size=3, max_size=6),
    turn=st.floats(0.0, TWO_PI),
)
@example(radii=[1.0, 1.0, 1.0, 1.5, 1.0, 0.5], turn=0.0)  # vertex 5 on the side 4-0
def test_schwarz_christoffel_maps_of_random_star_polygons(radii, turn):
    """Vertices at equal angles and random radii: the map reaches 1e-10 and the capacity
    lies between the radii of the discs inside and around the polygon."""
    n = len(radii)
    z = np.array(radii) * np.exp(1j * (turn + TWO_PI * np.arange(n) / n))
    m = ConformalMap.from_shape(Polygon(z))
    assert m.error < 1e-10
    edges = np.roll(z, -1) - z
    inner = np.min(np.abs((np.conj(edges) * z).imag) / np.abs(edges))  # origin to the sides
    assert inner - 1e-12 <= abs(m.c) <= np.abs(z).max() + 1e-12


def test_a_crowded_parameter_problem_is_refused_by_name(monkeypatch):
    """A unit square with a slot 0.001 wide and 0.9 deep: the prevertices in the slot crowd
    below the floating-point range (gaps of about exp(-2800)). The root finder stepped to
    merged prevertices (a random star of 42 vertices raised a numpy error about negative
    repeats; this one warns of an invalid division, an error here, without the guard); now
    such steps back off, and where neither start converges a ``ValueError`` names
    ``vertices`` (in 0.5 s; the star took 20 to 46 s)."""
    w = 1e-3
    slot = [0, 1, 1 + 1j, 0.5 + w / 2 + 1j, 0.5 + w / 2 + 0.1j, 0.5 - w / 2 + 0.1j,
            0.5 - w / 2 + 1j, 1j]  # fmt: skip
    with pytest.raises(ValueError, match=r"^vertices: the Schwarz-Christoffel parameter"):
        SchwarzChristoffelMap(Polygon(slot).vertices, tol=1e-12)
    monkeypatch.setattr(conformal, "_CROWDED", -math.inf)  # the guard is what holds
    with pytest.raises((RuntimeWarning, ValueError), match=r"invalid value|negative"):
        SchwarzChristoffelMap(Polygon(slot).vertices, tol=1e-12)


def test_a_vertex_on_a_straight_side_is_no_corner_of_the_map():
    """The unit square with its sides' midpoints as vertices too (angle pi there) has the
    square's map: the parameter problem was singular at those vertices (mu = 0)."""
    square = np.array([0, 1, 1 + 1j, 1j])
    both = np.ravel(np.column_stack([square, 0.5 * (square + np.roll(square, -1))]))
    plain, padded = (ConformalMap.from_shape(Polygon(v)) for v in (square, both))
    assert padded.error < 1e-10 and padded.vertices.size == 4
    # the logarithmic capacity of the square, Gamma(1/4)^2 / (4 pi^(3/2)) of its side
    assert abs(padded.c) == pytest.approx(gamma(0.25) ** 2 / (4 * math.pi**1.5), rel=1e-12)
    zeta = 1.3 * np.exp(1j * np.linspace(0.0, TWO_PI, 7))
    np.testing.assert_allclose(padded(zeta), plain(zeta), rtol=0, atol=1e-12)


# ---- closed forms against the general paths ---------------------------------------------------
@pytest.mark.parametrize("axes", [(2.0, 1.0), (3.0, 0.5), (1.0, 1.0)])
def test_ellipse_closed_form_against_wegmann(axes):
    A, B = axes
    general = ConformalMap.from_shape(FourierCurve({1: (A + B) / 2, -1: (A - B) / 2}))
    want = ConformalMap.ellipse(A, B).coefficients
    got = np.zeros(max(3, general.coefficients.size), complex)
    got[: general.coefficients.size] = general.coefficients
    np.testing.assert_allclose(got[:3], want, atol=1e-12 * A)
    assert np.all(np.abs(got[3:]) < 1e-12)


def test_ellipse_through_a_measured_outline():
    """The spline through 400 points of the ellipse is within O(h^4) of it; so is its map."""
    t = TWO_PI * np.arange(400) / 400
    m = ConformalMap.from_shape(Outline(np.c_[2 * np.cos(t), np.sin(t)]))
    np.testing.assert_allclose(m.coefficients[:3], [1.5, 0.0, 0.5], atol=1e-8)


def test_joukowski_closed_form_against_its_laurent_series():
    m = cmap("joukowski")
    series = ConformalMap(joukowski_map_coefficients(ZC, 1.0, terms=60))
    zeta = exterior_points(np.random.default_rng(3))
    for order in (0, 1, 2):
        np.testing.assert_allclose(m.derivative(zeta, order), series.derivative(zeta, order),
                                   atol=1e-12, rtol=1e-12)  # fmt: skip
    np.testing.assert_allclose(m.laurent()[:40], series.coefficients[:40], atol=1e-14)
    # the trailing edge is where f' vanishes
    assert abs(m.derivative(m.trailing_edge, 1)) < 1e-12
    assert abs(m(m.trailing_edge) - 2.0) < 1e-12


def test_derivatives_are_the_derivatives():
    rng = np.random.default_rng(5)
    zeta = 1.3 + rng.random(20) + 1j * rng.random(20)
    h = 1e-5
    for name in ("fourier", "kt", "pentagon"):
        m = cmap(name)
        for order in (1, 2):
            fd = (m.derivative(zeta + h, order - 1) - m.derivative(zeta - h, order - 1)) / (2 * h)
            np.testing.assert_allclose(m.derivative(zeta, order), fd, rtol=1e-8, atol=1e-8)


# ---- a0 is the centre of circulation, |c| the capacity ----------------------------------------
@pytest.mark.parametrize("name", ["fourier", "joukowski", "kt", "pentagon", "naca0012"])
def test_conformal_centre_is_the_centre_of_circulation(name):
    assert abs(cmap(name).a0 - flow(name).centre_of_circulation) < 1e-9


def test_logarithmic_capacities():
    assert abs(cmap("ellipse").c) == pytest.approx(1.5, rel=1e-15)
    side = 2.0
    assert abs(cmap("square").c) == pytest.approx(
        side * gamma(0.25) ** 2 / (4 * math.pi**1.5), rel=1e-13)  # fmt: skip
    # a segment of length L = 4 lambda: the flat Joukowski foil of a tiny centre, L/4
    flat = ConformalMap.from_shape(JoukowskiFoil(-2e-8, 1.0))
    assert abs(flat.c) == pytest.approx(1.0, rel=3e-8)
    thin = ConformalMap.from_shape(FourierCurve({1: 0.51, -1: 0.49}))  # 1 x 0.02 ellipse
    assert abs(thin.c) == pytest.approx(0.51, rel=1e-12)


# ---- Kirchhoff potentials and added inertia ---------------------------------------------------
@pytest.mark.parametrize("name", ["ellipse", "fourier", "joukowski", "kt", "square", "naca0012"])
def test_added_inertia_against_the_flow_solver(name):
    got, want = cmap(name).added_inertia(1.3), flow(name).added_inertia(1.3)
    assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max()


def test_the_map_refuses_an_added_inertia_its_series_cannot_sum():
    """At a reflex corner (mu < 0) the Laurent coefficients decay like k^-(2 + mu): the
    pentagon's notch left 3e-4 of its tensor out at 4096 terms, 7.5e-5 at 32768 (measured):
    a ``ConvergenceError`` that names the solver, not a tensor wrong in the fourth digit."""
    with pytest.raises(ConvergenceError, match=r"leaves out .* PotentialFlow\(shape\)"):
        cmap("pentagon").added_inertia()


def test_a_polygon_maps_translational_block_is_its_closed_form():
    """``pi (2|c|^2 -+ 2 Re(c a_1)) - area`` and ``-2 pi Im(c a_1)``: the series' sum on a
    convex quadrilateral (where it converges) and the flow solver's on a 12-point star with
    reflex corners of 191 degrees (where the series alone errs by 2e-9)."""
    quad = SchwarzChristoffelMap([0, 2, 1.5 + 1j, 0.3 + 1.4j])
    exact = quad.added_inertia()
    area, quad.area = quad.area, None
    quad.__dict__.pop("_kirchhoff", None)
    np.testing.assert_allclose(exact, quad.added_inertia(), rtol=0, atol=1e-12 * area)
    vertices = star(12, 0.1)
    want = PotentialFlow(Polygon(vertices)).added_inertia()
    got = SchwarzChristoffelMap(vertices).added_inertia()
    assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max()


@pytest.mark.parametrize("power", [2.5, 3.0, 4.0])
def test_the_series_tail_follows_the_power_law_of_its_last_octaves(power):
    n = np.arange(1, 4097, dtype=float)
    terms = np.vstack([n**-power, np.zeros_like(n), np.ones_like(n)])
    tail = _series_tail(terms)
    true = zeta(power, 4097.0)  # Hurwitz: sum of k^-power from k = 4097
    assert 0.5 * true < tail[0] < 2.0 * true
    assert tail[1] == 0.0 and tail[2] == np.inf


def test_added_inertia_against_the_sampled_reference():
    """tests/conformal.py computes the same tensor by sampling the boundary (FFT)."""
    m = cmap("fourier")
    want = ConformalBody(m.laurent()).added_inertia()
    np.testing.assert_allclose(m.added_inertia(), want, atol=1e-13 * np.abs(want).max())


def test_kirchhoff_potentials_against_the_flow_solver():
    m, f = cmap("fourier"), flow("fourier")
    zeta = exterior_points(np.random.default_rng(2), 30)
    z = m(zeta)
    w = m.kirchhoff(zeta)
    dw = m.kirchhoff(zeta, derivative=True) / m.derivative(zeta)[:, None]
    for k, xi in enumerate(np.eye(3)):
        u = f.velocity(z, xi)
        np.testing.assert_allclose(np.conj(dw[:, k]), u, atol=1e-9 * np.abs(u).max())
        phi = f.potential(z, xi)
        assert np.ptp(w[:, k].real - phi) < 1e-9  # potentials agree up to a constant


# ---- the inverse ------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name", ["ellipse", "fourier", "joukowski", "kt", "square", "pentagon", "naca0012"]
)
def test_inverse_of_the_map(name):
    m = cmap(name)
    zeta = exterior_points(np.random.default_rng(11))
    back = m.inverse(m(zeta))
    z = m(zeta)
    assert np.all(np.abs(back) >= 1.0 - 1e-12)
    assert np.all(np.abs(m(back) - z) <= 1e-12 * (abs(m.c) + np.abs(z - m.a0)))
    # zeta itself where f' does not vanish nearby (corners lose digits: |dz| ~ |dzeta|^1.5)
    np.testing.assert_allclose(back, zeta, atol=1e-5 if name in ("square", "pentagon") else 1e-9)


# ---- Green's function, Routh's correction, the vortex flow -----------------------------------
def test_green_is_symmetric_and_zero_on_the_body():
    m = cmap("fourier")
    rng = np.random.default_rng(4)
    z, z0 = m(exterior_points(rng, 20)), m(exterior_points(rng, 20))
    np.testing.assert_allclose(m.green(z, z0), m.green(z0, z), atol=1e-13)
    boundary = m(np.exp(TWO_PI * 1j * rng.random(50)))
    assert np.abs(m.green(boundary, z0[0])).max() < 1e-11
    # the logarithmic singularity: G - log|z - z0| / 2 pi is bounded at z0
    eps, far = np.array([1e-4, 1e-6]), m(1.5 * np.exp(1j))
    regular = m.green(far + eps, far) - np.log(eps) / TWO_PI
    assert abs(regular[0] - regular[1]) < 1e-3


@pytest.mark.parametrize("name", ["fourier", "kt", "pentagon", "naca0012"])
def test_vortex_flow_and_routh_against_the_flow_solver(name):
    """A unit vortex without circulation about the body: the velocity at points, and the
    vortex's own velocity as the mean of the solver's velocity on a small circle about it
    (the singular part averages to zero)."""
    m, f = cmap(name), flow(name)
    z0 = m(1.4 * np.exp(0.7j))
    z = m(exterior_points(np.random.default_rng(8), 12))
    zeta, zeta0 = m.inverse(z), m.inverse(z0)
    dw = (1 / (zeta - zeta0) - 1 / (zeta - 1 / np.conj(zeta0)) + 1 / zeta) / (TWO_PI * 1j)
    _, u = f.vortex_flow(z, z0)
    np.testing.assert_allclose(np.conj(dw / m.derivative(zeta)), u, atol=1e-8)
    ring = z0 + 1e-3 * np.exp(TWO_PI * 1j * np.arange(64) / 64)
    _, u = f.vortex_flow(ring, z0)
    assert abs(m.vortex_velocity(z0) - u.mean()) < 1e-9


def test_routh_correction_of_the_circle_vanishes_and_of_the_ellipse_is_known():
    assert ConformalMap.circle(2.0).routh(1.5 + 0.5j) == 0
    # ellipse: f'' = 2 d / zeta^3, f' = c - d/zeta^2
    m = cmap("ellipse")
    zeta = 1.7 - 0.4j
    want = -(1.0 / zeta**3) / (4j * math.pi * (1.5 - 0.5 / zeta**2) ** 2)
    assert m.routh(zeta) == pytest.approx(want, rel=1e-14)


# ---- refusals ---------------------------------------------------------------------------------
inside = st.tuples(st.floats(0.0, 0.99), st.floats(0.0, TWO_PI))


@given(point=inside)
def test_points_inside_the_ellipse_are_refused(point):
    r, t = point
    z = r * (2.0 * math.cos(t) + 1j * math.sin(t))
    with pytest.raises(ValueError, match="z must be outside the body"):
        cmap("ellipse").inverse([3.0, z])


@given(point=inside)
def test_points_inside_the_square_are_refused(point):
    r, t = point
    z = r * complex(math.cos(t), math.sin(t)) * 1.0  # inside the unit disc, in the square
    with pytest.raises(ValueError, match="z must be outside the body"):
        cmap("square").inverse(z)
    with pytest.raises(ValueError, match="z must be outside the body"):
        cmap("square").green(z, 3.0)


@given(bad=st.sampled_from([math.nan, math.inf, -math.inf, complex(1, math.nan)]))
def test_non_finite_points_are_refused(bad):
    for name in ("ellipse", "kt"):
        with pytest.raises(ValueError, match="z must be finite"):
            cmap(name).inverse([5.0, bad])
    with pytest.raises(ValueError, match="zeta must be finite"):
        cmap("ellipse").kirchhoff(bad)


@given(tol=st.one_of(st.floats(-1.0, 1e-16), st.floats(1.0, 1e3), st.just(math.nan)))
def test_bad_tolerances_are_refused(tol):
    with pytest.raises(ValueError, match="tol"):
        ConformalMap.from_shape(SHAPES["ellipse"], tol=tol)


def test_bad_shapes_are_refused():
    with pytest.raises(TypeError, match="shape"):
        ConformalMap.from_shape("ellipse")
    with pytest.raises(TypeError, match="foil"):
        KarmanTrefftzMap(SHAPES["ellipse"])
