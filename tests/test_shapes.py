"""Shapes: geometry against independent computations (closed forms, shoelace and triangle
formulas, the area theorem of conformal maps, dense polygons), the spline, and refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conformal import ConformalBody
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import ellipe

from hydrosleigh.shapes import (
    Ellipse,
    FourierCurve,
    JoukowskiFoil,
    KarmanTrefftzFoil,
    Naca4,
    Outline,
    Polygon,
    Shape,
)
from hydrosleigh.shapes.curves import _solve_cyclic_tridiagonal


def polygon_moments(z):
    """Area, first and second moments of a polygon by its triangles from the origin."""
    a, b = z, np.roll(z, -1)
    cross = (np.conj(a) * b).imag
    area = cross.sum() / 2
    first = (cross * (a + b)).sum() / 6
    xx = (cross * (a.real**2 + a.real * b.real + b.real**2)).sum() / 12
    yy = (cross * (a.imag**2 + a.imag * b.imag + b.imag**2)).sum() / 12
    xy = cross * (2 * a.real * a.imag + a.real * b.imag + b.real * a.imag + 2 * b.real * b.imag)
    return area, first, np.array([[xx, xy.sum() / 24], [xy.sum() / 24, yy]])


def dense(shape, n=200_000):
    """The boundary sampled uniformly in each arc's parameter (no library quadrature)."""
    s = np.arange(n) / n
    return np.concatenate([arc.evaluate(s)[0] for arc in shape.arcs])


# ---- geometry --------------------------------------------------------------------------------
@given(A=st.floats(0.2, 5.0), ratio=st.floats(0.05, 1.0))
def test_ellipse_geometry_closed_forms(A, ratio):
    B = A * ratio
    e = Ellipse(A, B)
    assert e.area == pytest.approx(math.pi * A * B, rel=1e-14)
    assert abs(e.centroid) <= 1e-14 * A
    np.testing.assert_allclose(
        e.second_moments, np.diag([math.pi * A**3 * B / 4, math.pi * A * B**3 / 4]),
        rtol=1e-13, atol=1e-14 * A**4,
    )  # fmt: skip
    assert e.perimeter == pytest.approx(4 * A * ellipe(1 - ratio**2), rel=1e-12)
    m = e.mass_properties(2.5)
    mass = 2.5 * math.pi * A * B  # a uniform ellipse: I = m (A^2 + B^2) / 4
    assert m.mass == pytest.approx(mass, rel=1e-14)
    assert m.inertia == pytest.approx(mass * (A * A + B * B) / 4, rel=1e-14)
    # the ellipse's closed form is the boundary quadrature every other shape uses
    area, first, second = Shape._moments.func(e)
    assert area == pytest.approx(e.area, rel=1e-14) and abs(first) <= 1e-14 * A**3
    np.testing.assert_allclose(second, e.second_moments, rtol=1e-13, atol=1e-14 * A**4)


@pytest.mark.parametrize(
    "vertices",
    [
        [(1, 1), (-1, 1), (-1, -1), (1, -1)],
        [(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)],  # an L: not convex
        [(0.2, 0.1), (2.0, 0.3), (1.1, 1.7)],
    ],
)
def test_polygon_moments_against_triangle_formulas(vertices):
    p = Polygon(vertices)
    z = p.vertices
    area, first, second = polygon_moments(z)
    assert p.area == pytest.approx(area, rel=1e-13)
    assert abs(p.centroid - first / area) <= 1e-13
    np.testing.assert_allclose(p.second_moments, second, rtol=1e-12, atol=1e-13)
    m = p.mass_properties(3.0)
    assert m.inertia == pytest.approx(3.0 * np.trace(second) - 3.0 * area * abs(first / area) ** 2)


def test_polygon_edges_are_exact_and_scale_to_many_vertices():
    """A polygon's moments, lengths and point location come from its edges exactly (O(n)):
    the same as the boundary quadrature every curved shape uses, and points 1e-12 off an
    edge of a 20 000-gon fall on the right side."""
    p = Polygon([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)])
    area, first, second = Shape._moments.func(p)
    assert p.area == pytest.approx(area, rel=1e-14) and abs(p.centroid * p.area - first) < 1e-13
    np.testing.assert_allclose(p.second_moments, second, rtol=1e-13)
    assert p.perimeter == pytest.approx(12.0, rel=1e-15)
    t = 2 * np.pi * np.arange(20_000) / 20_000
    star = Polygon(np.exp(1j * t) * (1 + 0.1 * np.cos(5 * t)))
    a, b = star.vertices[:2]
    mid, normal = 0.5 * (a + b), -1j * (b - a) / abs(b - a)  # outward (counter-clockwise)
    assert star.contains([mid - 1e-12 * normal, mid + 1e-12 * normal]).tolist() == [True, False]
    assert star.distance(mid + 1e-12 * normal) == pytest.approx(1e-12, rel=1e-3)


def test_square_mass_properties():
    m = Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]).mass_properties(0.5)
    assert m.mass == pytest.approx(2.0) and m.inertia == pytest.approx(2.0 * 8 / 12)


def test_clockwise_input_is_reversed_and_says_so():
    square = [(1, 1), (1, -1), (-1, -1), (-1, 1)]
    p = Polygon(square)
    assert p.reoriented and p.area == pytest.approx(4.0)
    assert not Polygon(square[::-1]).reoriented
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    o = Outline(np.c_[np.cos(th), -np.sin(th)])
    assert o.reoriented and o.area > 0
    f = FourierCurve({-1: 1.0, 3: 0.1})
    assert f.reoriented and f.area == pytest.approx(math.pi * (1 - 3 * 0.01), rel=1e-14)
    assert dict(f.modes) == {1: 1.0, -3: 0.1}


@given(
    c=st.lists(st.complex_numbers(max_magnitude=0.12), min_size=3, max_size=3),
    shift=st.complex_numbers(max_magnitude=2.0),
)
def test_fourier_area_and_centroid(c, shift):
    modes = {1: 1.0, 0: shift, 2: c[0], -2: c[1], 3: c[2]}
    f = FourierCurve(modes)
    k = np.array(list(modes))
    v = np.array(list(modes.values()))
    assert f.area == pytest.approx(math.pi * np.sum(k * np.abs(v) ** 2), rel=1e-13)
    # Green's theorem by the trapezoidal rule (spectral for a trigonometric polynomial), with
    # z and dz/dt from the modes here
    t = 2 * np.pi * np.arange(512) / 512
    e = np.exp(1j * np.outer(t, k))
    z, dz = e @ v, e @ (1j * k * v)
    x, y, dx, dy = z.real, z.imag, dz.real, dz.imag
    h = 2 * np.pi / 512
    area = np.sum(x * dy) * h
    first = complex(np.sum(x * x * dy) / 2, -np.sum(y * y * dx) / 2) * h
    xx, yy, xy = (
        np.sum(x**3 * dy) / 3 * h,
        -np.sum(y**3 * dx) / 3 * h,
        np.sum(x * x * y * dy) / 2 * h,
    )
    assert abs(f.centroid - first / area) <= 1e-12
    np.testing.assert_allclose(f.second_moments, [[xx, xy], [xy, yy]], rtol=1e-12, atol=1e-13)


def test_joukowski_area_from_the_area_theorem():
    zc, lam = -0.1 + 0.12j, 1.3
    R = abs(lam - zc)
    a = np.zeros(62, complex)
    a[0], a[1] = R, zc
    a[2:] = lam**2 * (-zc) ** np.arange(60) / R ** np.arange(1, 61)
    foil = JoukowskiFoil(zc, lam)
    assert foil.area == pytest.approx(ConformalBody(a).area(), rel=1e-13)
    assert foil.trailing_edge.point == 2 * lam and foil.trailing_edge.angle == 0.0
    assert foil.periodic


@pytest.mark.parametrize("tau", [0.15, 0.5, 1.2])
def test_karman_trefftz_area_and_edge(tau):
    foil = KarmanTrefftzFoil(-0.1 + 0.05j, 1.0, tau)
    area = polygon_moments(dense(foil))[0]
    assert foil.area == pytest.approx(area, rel=1e-8)
    te = foil.trailing_edge
    n = 2 - tau / math.pi
    assert te.point == pytest.approx(n) and te.angle == tau and not foil.periodic
    # the two sides leave the edge at +-(pi - tau/2) from the outward bisector
    upper = foil.arcs[0].evaluate(np.array([1e-7]))[0][0] - te.point
    lower = foil.arcs[0].evaluate(np.array([1 - 1e-7]))[0][0] - te.point
    assert abs(np.angle(upper / te.direction)) == pytest.approx(math.pi - tau / 2, abs=1e-4)
    assert abs(np.angle(lower / te.direction)) == pytest.approx(math.pi - tau / 2, abs=1e-4)


def naca_textbook(digits: str, x: np.ndarray):
    """Upper and lower surfaces at chord stations ``x`` (Abbott and von Doenhoff 6.4),
    written out independently of the library."""
    m, p, t = int(digits[0]) / 100, int(digits[1]) / 10, int(digits[2:]) / 100
    yt = 5 * t * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
    if m == 0:
        yc, dyc = 0 * x, 0 * x
    else:
        yc = np.where(
            x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x**2)
        )
        dyc = np.where(x < p, 2 * m / p**2 * (p - x), 2 * m / (1 - p) ** 2 * (p - x))
    th = np.arctan(dyc)
    return x - yt * np.sin(th) + 1j * (yc + yt * np.cos(th)), x + yt * np.sin(th) + 1j * (
        yc - yt * np.cos(th)
    )


@pytest.mark.parametrize("digits", ["0012", "2412", "4415", "6409"])
def test_naca_matches_the_textbook_formula(digits):
    chord = 2.0
    foil = Naca4(digits, chord=chord)
    beta = np.linspace(0, np.pi, 400_001)
    up, lo = naca_textbook(digits, (1 - np.cos(beta)) / 2)
    outline = chord * np.concatenate([up[::-1], lo[1:-1]])
    assert foil.area == pytest.approx(polygon_moments(outline)[0], rel=1e-9)
    # every point of the library's arcs lies on the textbook surfaces (x = (1 - cos b)/2)
    s = np.linspace(0, 1, 301)
    p = int(digits[1]) / 10
    bp = math.acos(1 - 2 * p) if digits[0] != "0" else None
    ends = [(np.pi, 0.0, 0), (0.0, np.pi, 1)] if bp is None else [
        (np.pi, bp, 0), (bp, 0.0, 0), (0.0, bp, 1), (bp, np.pi, 1)]  # fmt: skip
    for arc, (b0, b1, side) in zip(foil.arcs, ends, strict=True):
        b = b0 + (b1 - b0) * s
        want = naca_textbook(digits, (1 - np.cos(b)) / 2)[side] * chord
        np.testing.assert_allclose(arc.evaluate(s)[0], want, atol=1e-14)
        # the derivatives are those of the same curve (central differences)
        e = 1e-6
        z1 = arc.evaluate(np.clip(s + e, 0, 1))[0] - arc.evaluate(np.clip(s - e, 0, 1))[0]
        dz = arc.evaluate(s)[1][1:-1]
        np.testing.assert_allclose(z1[1:-1] / (2 * e), dz, rtol=1e-6, atol=1e-6)
        # and the second derivatives, away from the leading edge's sqrt (at s = 0 or 1)
        inner = s[10:-10]
        d1 = arc.evaluate(inner + e)[1] - arc.evaluate(inner - e)[1]
        np.testing.assert_allclose(d1 / (2 * e), arc.evaluate(inner)[2], rtol=1e-5, atol=1e-5)
    te = foil.trailing_edge
    assert te.point == chord
    h = 1e-8
    u1, l1 = naca_textbook(digits, np.array([1 - h]))
    assert te.angle == pytest.approx(abs(np.angle((u1[0] - 1) / (l1[0] - 1))), rel=1e-6)
    bisector = (u1[0] - 1) / abs(u1[0] - 1) + (l1[0] - 1) / abs(l1[0] - 1)
    assert te.direction == pytest.approx(-bisector / abs(bisector), abs=1e-6)


def test_naca_corners():
    assert len(Naca4("0012").arcs) == 2 and len(Naca4("2412").arcs) == 4


# ---- the spline ------------------------------------------------------------------------------
def test_cyclic_tridiagonal_against_dense_solve():
    rng = np.random.default_rng(3)
    n = 9
    lower, upper = rng.uniform(0.1, 1, n), rng.uniform(0.1, 1, n)
    diag = lower + upper + rng.uniform(0.1, 1, n)
    rhs = rng.normal(size=n) + 1j * rng.normal(size=n)
    a = np.diag(diag) + np.diag(lower[1:], -1) + np.diag(upper[:-1], 1)
    a[0, -1], a[-1, 0] = lower[0], upper[-1]
    np.testing.assert_allclose(
        _solve_cyclic_tridiagonal(lower, diag, upper, rhs), np.linalg.solve(a, rhs), rtol=1e-13
    )


def test_outline_spline_interpolates_and_is_twice_differentiable():
    rng = np.random.default_rng(5)
    th = np.sort(rng.uniform(0, 2 * np.pi, 30))
    pts = (1.5 + 0.2 * np.cos(3 * th)) * np.exp(1j * th)
    o = Outline(pts)
    (arc,) = o.arcs
    knots = np.concatenate([[0.0], arc.breaks])
    np.testing.assert_allclose(arc.evaluate(knots)[0], pts, atol=1e-13)
    e = 1e-9
    for k in range(3):
        left = arc.evaluate(np.clip(knots - e, 0, 1))[k]
        right = arc.evaluate(knots + e)[k]
        np.testing.assert_allclose(left[1:], right[1:], atol=1e-5 * (1 + np.abs(right[1:]).max()))
    # periodic: the end meets the start with the same derivatives
    for k in range(3):
        assert abs(
            arc.evaluate(np.array([1.0]))[k][0] - arc.evaluate(np.array([0.0]))[k][0]
        ) < 1e-9 * (1 + abs(arc.evaluate(np.array([0.0]))[k][0]))


def test_outline_of_an_ellipse_converges_to_its_area():
    errors = []
    for n in (50, 100, 200):
        th = 2 * np.pi * np.arange(n) / n
        errors.append(abs(Outline(np.c_[2 * np.cos(th), np.sin(th)]).area - 2 * math.pi))
    assert errors[1] < errors[0] / 12 and errors[2] < errors[1] / 12  # fourth order


# ---- points, location, interior point -----------------------------------------------------
def test_outline_points_include_corners():
    p = Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)])
    pts = p.outline(40)
    assert pts.size == 40 and all(np.any(np.abs(pts - v) < 1e-15) for v in p.vertices)


def test_contains_distance_and_interior_point():
    L = Polygon([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)])
    assert L.contains(np.array([0.5 + 0.5j, 2 + 2j, 2.5 + 0.5j])).tolist() == [True, False, True]
    assert L.distance(np.array([2 + 2j, 4 + 2j]))[0] == pytest.approx(1.0)
    ip = L.interior_point
    assert L.contains(np.array([ip]))[0] and L.distance(np.array([ip]))[0] > 0.4
    foil = Naca4("0012")
    assert foil.contains(np.array([foil.interior_point]))[0]


# ---- refusals --------------------------------------------------------------------------------
hostile = st.one_of(
    st.none(), st.text(max_size=3), st.booleans(), st.floats(allow_nan=True, allow_infinity=True),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
)  # fmt: skip


@given(A=hostile, B=hostile)
def test_ellipse_refuses_hostile_input(A, B):
    try:
        Ellipse(A, B)
    except (TypeError, ValueError) as err:
        assert "A" in str(err) or "B" in str(err)
    else:
        assert isinstance(A, float) and isinstance(B, float) and A >= B > 0


@pytest.mark.parametrize(
    "args, match",
    [((1.0, 2.0), "A must be >= B"), ((0.0, 0.0), "A must be > 0"), ((1.0, -1.0), "B must be > 0"),
     ((float("nan"), 1.0), "A must be finite"), (("1", 1.0), "A must be a real")],
)  # fmt: skip
def test_ellipse_refusals(args, match):
    with pytest.raises((TypeError, ValueError), match=match):
        Ellipse(*args)


@pytest.mark.parametrize(
    "vertices, match",
    [
        ([(0, 0), (1, 0)], "at least 3 points"),
        ([(0, 0), (1, 0), (1, 0), (0, 1)], "coincident consecutive"),
        ([(0, 0), (1, 0), (1, 1), (0, 0)], "coincident consecutive"),
        ([(0, 0), (1, 0), (2, 0)], "collinear"),
        ([(0, 0), (1, 1), (1, 0), (0, 1)], "intersects itself"),
        ([(0, 0), (2, 0), (1, 0), (1, 1)], "intersects itself"),
        ([(0, 0), (2, 1), (2, 0), (0, 2)], "intersects itself"),
        ([(0, 0), (1, float("nan")), (0, 1)], "finite"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "shape"),
        ("abc", "sequence of points"),
        ([[None, 1], [1, 2], [3, 4]], "sequence of points"),
    ],
)
def test_polygon_refusals(vertices, match):
    with pytest.raises((TypeError, ValueError), match=match):
        Polygon(vertices)


@given(pts=st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=0, max_size=8))
def test_polygon_and_outline_accept_or_refuse_cleanly(pts):
    for cls in (Polygon, Outline):
        try:
            shape = cls(pts)
        except (TypeError, ValueError) as err:
            assert "vertices" in str(err) or "points" in str(err) or cls.__name__ in str(err)
        else:
            assert shape.area > 0 and np.isfinite(shape.area)


def test_outline_refuses_a_figure_eight():
    th = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    with pytest.raises(ValueError, match="intersects itself"):
        Outline(np.c_[np.sin(2 * th), np.sin(th)])


@pytest.mark.parametrize(
    "modes, err, match",
    [
        ({0: 1.0}, ValueError, "non-zero c_k with k != 0"),
        ({1: 1.0, 1.5: 0.2}, ValueError, "integer"),
        ({1: 1.0, 2: float("nan")}, ValueError, "finite"),
        ({1: 1.0, 2: "x"}, TypeError, "number"),
        ({1: 1.0, -1: 1.0}, ValueError, "zero area"),
        ({1: 1.0, 2: 0.5}, ValueError, "not regular"),
        ({1: 1.0, 3: 0.45}, ValueError, "intersects itself"),
        ([[1, 1, 0], [1, 0.1, 0]], ValueError, "given twice"),
        ([[1, 1]], ValueError, "shape"),
        ("abc", TypeError, "mapping"),
    ],
)
def test_fourier_refusals(modes, err, match):
    with pytest.raises(err, match=match):
        FourierCurve(modes)


def test_fourier_rows_and_mapping_agree():
    a = FourierCurve([[1, 1.0, 0.0], [-2, 0.1, 0.05]])
    b = FourierCurve({1: 1.0, -2: 0.1 + 0.05j})
    assert a.modes == b.modes


@pytest.mark.parametrize(
    "args, err, match",
    [
        ((0.1 + 0.1j,), ValueError, "negative real part"),
        ((0j,), ValueError, "negative real part"),
        ((-0.1, -1.0), ValueError, "scale must be > 0"),
        (("a",), TypeError, "centre must be a number"),
        ((complex("nan"),), ValueError, "centre must be finite"),
    ],
)
def test_joukowski_refusals(args, err, match):
    with pytest.raises(err, match=match):
        JoukowskiFoil(*args)


@pytest.mark.parametrize(
    "tau, match", [(-0.1, r"\[0, pi\)"), (math.pi, r"\[0, pi\)"), (float("inf"), "finite")]
)
def test_karman_trefftz_refuses_bad_angles(tau, match):
    with pytest.raises(ValueError, match=match):
        KarmanTrefftzFoil(-0.1, 1.0, tau)


@pytest.mark.parametrize(
    "digits, err, match",
    [(2412, TypeError, "string"), ("241", ValueError, "four digits"),
     ("24a2", ValueError, "four digits"), ("2400", ValueError, "thickness"),
     ("2012", ValueError, "camber position")],
)  # fmt: skip
def test_naca_refusals(digits, err, match):
    with pytest.raises(err, match=match):
        Naca4(digits)


def test_naca_refuses_a_bad_chord():
    with pytest.raises(ValueError, match="chord must be > 0"):
        Naca4("0012", chord=0.0)


@given(n=st.one_of(st.integers(-5, 5), st.floats(), st.text(max_size=2), st.booleans()))
def test_outline_count_refusals(n):
    shape = Ellipse(2.0, 1.0)
    try:
        pts = shape.outline(n)
    except (TypeError, ValueError) as err:
        assert "n must" in str(err)
    else:
        assert isinstance(n, int) and pts.size == n >= 3


@given(density=hostile)
def test_mass_properties_refuse_bad_density(density):
    try:
        Ellipse(2.0, 1.0).mass_properties(density)
    except (TypeError, ValueError) as err:
        assert "density" in str(err)
    else:
        assert isinstance(density, float) and density > 0


@given(st.lists(st.tuples(st.floats(-3, 3), st.floats(-3, 3)), min_size=1, max_size=40),
       st.integers(3, 30))  # fmt: skip
def test_point_location_is_the_crossing_number_and_the_edges_distance(points, n):
    """The compiled point location against the plain numpy formulas, on a star-shaped
    polygon and at points off it, on its vertices and edges, and NaN."""
    from hydrosleigh.shapes._geometry import _distance_to_polygon, _inside_polygon

    rng = np.random.default_rng(n)
    poly = (1.0 + 0.5 * rng.random(n)) * np.exp(2j * np.pi * np.arange(n) / n)
    z = np.concatenate([[complex(*p) for p in points], poly, 0.5 * (poly + np.roll(poly, -1)),
                        [complex(np.nan, 0.0)]])  # fmt: skip
    a, e = poly, np.roll(poly, -1) - poly
    t = np.clip(((z[:, None] - a) * np.conj(e)).real / np.abs(e) ** 2, 0.0, 1.0)
    want = np.abs(z[:, None] - a - t * e).min(axis=1)
    got = _distance_to_polygon(z, poly)
    assert np.isnan(got[-1]) and np.allclose(got[:-1], want[:-1], rtol=1e-14, atol=1e-15)
    b = np.roll(poly, -1)
    straddle = (a.imag > z.imag[:, None]) != (b.imag > z.imag[:, None])
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = a.real + (z.imag[:, None] - a.imag) * (b.real - a.real) / (b.imag - a.imag)
    inside = np.count_nonzero(straddle & (z.real[:, None] < cross), axis=1) % 2 == 1
    assert np.array_equal(_inside_polygon(z, poly), inside)
