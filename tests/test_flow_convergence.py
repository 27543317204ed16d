"""The flow solver's defaults, its error estimate and its refusals (issue 14): the reproducers
of the issue as tests, and the estimate checked against independent references (closed
form, conformal maps, Schwarz-Christoffel) over shape kinds and node counts."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conformal import ConformalBody
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from scipy.special import gamma
from test_flow import joukowski_map_coefficients, kutta_translation, rel

from hydrosleigh.flow import ConformalMap, ConvergenceError, PotentialFlow
from hydrosleigh.flow._boundary import BoundarySolver, corners, mesh, minimum_nodes
from hydrosleigh.flow.conformal import SchwarzChristoffelMap
from hydrosleigh.flow.potential import _difference, _resolve
from hydrosleigh.model import ellipse_added_inertia
from hydrosleigh.shapes import Ellipse, JoukowskiFoil, KarmanTrefftzFoil, Naca4, Outline, Polygon

TWO_PI = 2.0 * math.pi
JOUKOWSKI = -0.1 + 0.12j


def ellipse_points(n: int) -> np.ndarray:
    t = TWO_PI * np.arange(n) / n
    return np.c_[2.0 * np.cos(t), np.sin(t)]


def regular_mass(n: int, vertex: float) -> float:
    """Translational added mass of the regular n-gon from its Schwarz-Christoffel map."""
    c = vertex * gamma(1 + 1 / n) / (gamma(1 - 1 / n) * gamma(1 + 2 / n))
    return TWO_PI * c * c - n / 2 * vertex**2 * math.sin(TWO_PI / n)


# ---- 1. the defaults converge on the shapes of the issue ---------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize(
    "shape",
    [
        Naca4("2412"),
        Naca4("0012"),
        Polygon(np.exp(2j * np.pi * np.arange(3) / 3)),
        Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)]),
        JoukowskiFoil(JOUKOWSKI, 1.0),
    ],
    ids=["naca2412", "naca0012", "triangle", "quadrilateral", "joukowski"],
)
def test_the_default_solve_converges(shape):
    f = PotentialFlow(shape)
    assert f.error < f.tol == 1e-10
    assert np.all(np.isfinite(f.added_inertia()))


def scaled_error(shape, got: PotentialFlow, tensor, centre) -> float:
    """The error of a solve in the terms of its estimate: tensor entries scaled by
    ``diag(L^2, L, L)`` relative to the largest, the centre relative to ``L``."""
    scale = np.array([shape.size**2, shape.size, shape.size])
    a, b = got.added_inertia() / np.outer(scale, scale), tensor / np.outer(scale, scale)
    return max(rel(a, b), abs(got.centre_of_circulation - centre) / shape.size)


@pytest.mark.slow
@pytest.mark.parametrize("digits", ["0001", "0002", "0004", "1401"])
def test_thin_naca_sections_converge_at_the_defaults(digits):
    """Sections 1-4% thick (trailing edges of 0.024-0.1 rad, interior points within half the
    thickness of the surfaces) converge at the defaults, to within the estimate of an
    independent reference: the conformal map where it is accurate (0002, 0004), else a solve
    on a different mesh (``nodes``: panels spread by arc length)."""
    shape = Naca4(digits)
    f = PotentialFlow(shape)
    assert f.error < f.tol == 1e-10
    if digits in ("0002", "0004"):
        ref = ConformalMap.from_shape(shape)
        assert ref.error < 1e-10
        tensor, centre, floor = ref.added_inertia(), ref.a0, 2 * ref.error + _FLOOR
    else:
        ref = PotentialFlow(shape, nodes=3072)
        assert ref.error < 1e-11
        tensor, centre, floor = ref.added_inertia(), ref.centre_of_circulation, ref.error
    assert scaled_error(shape, f, tensor, centre) <= f.error + floor


def graded_solution(shape, nodes: int):
    """The solve on a mesh of ``nodes`` spread by arc length with the camber corners graded
    (``corners(shape, graded=True)``): a discretisation the default meshes do not use."""
    size, centre = shape.size, shape.interior_point
    return _resolve(BoundarySolver(mesh(shape, centre, size, nodes, graded=True)), size, centre)[0]


def against(f: PotentialFlow, ref) -> float:
    """The difference of a solve from a resolution, in the terms of its estimate."""
    tensor = np.abs(f._res.scaled - ref.scaled).max() / np.abs(ref.scaled).max()
    return max(tensor, abs(f.centre_of_circulation - ref.centre) / f.shape.size)


@pytest.mark.slow
@pytest.mark.parametrize("digits", ["9112", "9937"])
def test_naca_corners_where_compression_stalls_are_graded(digits):
    """The maximum camber at a tenth of the chord from an edge: compressed, the lower
    surface's corner (37 degrees on 9112) left the estimate falling by 1.6 (9112) and 2.4
    (9937) times a refinement, 1e-8 and 1e-10 at 12 000 nodes; the solve starts again with it
    graded and converges, within its estimate of solves on other meshes (``nodes``: panels
    spread by arc length; no conformal map holds these sections)."""
    shape = Naca4(digits)
    f = PotentialFlow(shape)
    assert f.error < f.tol == 1e-10
    assert f._density.solver.panels.graded
    assert corners(shape, graded=True)[0].compressed  # the trailing edge
    assert all(c.compressed for c in corners(shape))  # the shape's own corners unchanged
    fine, coarse = graded_solution(shape, 4096), graded_solution(shape, 3072)
    ref_error = _difference(fine, coarse, shape.size)
    assert ref_error < 1e-11
    assert against(f, fine) <= f.error + ref_error + _FLOOR


@pytest.mark.slow
@settings(max_examples=8, deadline=None)
@given(camber=st.integers(1, 9), position=st.integers(1, 9), thickness=st.integers(6, 40))
@example(camber=7, position=1, thickness=15)  # 37 degrees at the camber: stalled compressed
def test_random_cambered_naca_sections_converge_by_default(camber, position, thickness):
    """Any cambered four-digit section converges by default (of 22 drawn over the camber
    corners' angles, 6 stalled compressed, at estimates of 1e-10 to 2e-7)."""
    f = PotentialFlow(Naca4(f"{camber}{position}{thickness:02d}"))
    assert f.error < f.tol == 1e-10
    assert np.all(np.isfinite(f.added_inertia()))


def test_a_budget_too_small_is_no_stall():
    """Running out of nodes grades nothing: NACA 3131 at ``max_nodes=600`` is refused at its
    compressed first mesh (448 nodes), NACA 9112 at 1500 with its one estimate; at 2100 its
    estimates stall, but the graded solve gets no estimate within the budget (1648 nodes,
    then 2112), so the compressed refusal stands. At an unreachable ``tol`` the estimates
    scatter near rounding, below ``_STALL``: 3131 is refused at the budget, not graded."""
    cases = [("3131", {"max_nodes": 600}, r"no estimate yet at 448 nodes"),
             ("9112", {"max_nodes": 1500}, r"estimate is \d\.\de-07 at 1088 nodes"),
             ("9112", {"max_nodes": 2100}, r"estimate is \d\.\de-08 at 2016 nodes"),
             ("3131", {"max_nodes": 8000, "tol": 1e-15}, r"e-1\d at 4768 nodes")]  # fmt: skip
    for digits, options, where in cases:
        with pytest.raises(ConvergenceError, match=where):
            PotentialFlow(Naca4(digits), **options)


@pytest.mark.slow
def test_graded_and_compressed_camber_corners_agree():
    """Where compression converges at a camber corner (NACA 3131: 34 degrees) the graded
    corners give the same solution, to the estimates: two discretisations of one corner."""
    shape = Naca4("3131")
    compressed = PotentialFlow(shape)
    assert not compressed._density.solver.panels.graded
    assert [c.compressed for c in corners(shape, graded=True)] == [True, False, True, False]
    fine, coarse = graded_solution(shape, 3072), graded_solution(shape, 2048)
    ref_error = _difference(fine, coarse, shape.size)
    assert against(compressed, fine) <= compressed.error + ref_error + _FLOOR


@pytest.mark.slow
def test_given_nodes_on_a_thin_section_agree_with_the_map():
    """With ``nodes`` the trailing edge's block had sides of 1.7 to 1 in length (the
    panels split by chord on each surface): NACA 0002 at 1104 nodes was wrong by 4.8e-9 (its
    estimate 4.8e-9); the block now has one length on both sides."""
    shape = Naca4("0002")
    ref = ConformalMap.from_shape(shape)
    for nodes in (1104, 2560):
        f = PotentialFlow(shape, nodes=nodes)
        err = scaled_error(shape, f, ref.added_inertia(), ref.a0)
        assert err < 1e-10 and err <= f.error + 2 * ref.error + _FLOOR, (nodes, err, f.error)


def test_deep_corner_levels_change_nothing(monkeypatch):
    """The compressed trailing edge with 36 levels instead of its 23: the innermost panels
    (1e-22 of the chord) are shorter than the rounding of absolute coordinates, so the near
    panels are found by offsets from the edge (found in absolute coordinates, every panel of
    the deep levels was near every other, and the recursion of the near weights for the
    distant ones blew up: a change of 0.6)."""
    import dataclasses

    import hydrosleigh.flow._boundary as boundary

    shape = Naca4("0012")
    base = PotentialFlow(shape, nodes=1024)
    plain = boundary.corners

    def deeper(s, graded=False):
        return [dataclasses.replace(c, levels=36) if c.angle < 1.0 else c
                for c in plain(s, graded)]  # fmt: skip

    monkeypatch.setattr(boundary, "corners", deeper)
    deep = PotentialFlow(shape, nodes=1024)
    assert max(c.levels for c in boundary.corners(shape)) == 36
    assert scaled_error(shape, deep, base.added_inertia(), base.centre_of_circulation) < 1e-13


def test_a_refined_mesh_reuses_the_corner_recursion(monkeypatch):
    """The estimate's second mesh (every panel halved) takes its compressed corners from the
    first mesh's recursion stopped a level early, the same blocks as computed afresh."""
    import hydrosleigh.flow._rcip as rcip
    from hydrosleigh.flow._boundary import BoundarySolver

    shape = Naca4("2412")
    calls = []
    plain = rcip._level_kernels
    monkeypatch.setattr(rcip, "_level_kernels", lambda *a: calls.append(1) or plain(*a))
    rcip._LEVELS.clear()
    f = PotentialFlow(shape)
    assert len(calls) == len(corners(shape))  # the first mesh's corners only
    refined = f._density.solver.panels
    kept = [b.R for b in BoundarySolver(refined).blocks]
    rcip._LEVELS.clear()
    fresh = [b.R for b in BoundarySolver(refined).blocks]
    assert len(calls) == 2 * len(corners(shape))
    # the kept sides are the first mesh's halved, the fresh ones 1 - a of the refined mesh:
    # they differ by a rounding, which the recursion's conditioning makes 2e-12 in R
    for a, b in zip(kept, fresh, strict=True):
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()


# ---- 2. the nodes follow the arc length ---------------------------------------------------------
def test_given_nodes_are_spread_by_arc_length():
    shape = Naca4("2412")
    p = mesh(shape, shape.interior_point, shape.size, 2048)
    assert p.size == 2048
    # panels away from the corners, per arc, against the arcs' shares of the perimeter
    plain = np.array([np.sum((p.arc == k) & (p.b - p.a > 1e-3)) for k in range(4)])
    share = shape._arc_lengths / shape.perimeter
    assert np.abs(plain / plain.sum() - share).max() < 0.05


@pytest.mark.parametrize(
    "shape",
    [Ellipse(2.0, 1.0), Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)]), Naca4("2412"),
     Naca4("0002"), JoukowskiFoil(-0.1 + 0.05j, 1.0), KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3)],
    ids=["ellipse", "quadrilateral", "naca2412", "naca0002", "joukowski", "karman-trefftz"],
)  # fmt: skip
def test_given_nodes_are_the_nodes_of_the_mesh(shape):
    """``nodes=N`` is a mesh of N nodes, or of the nearest count the corners allow: their own
    panels follow the panels next to them, two at a time at a thin corner (a Joukowski foil
    at 1024 got 1040 once the panels near the interior point were split)."""
    least = -(-minimum_nodes(shape) // 16) * 16
    sizes = {n: mesh(shape, shape.interior_point, shape.size, n).size
             for n in range(least, 2600, 48)}  # fmt: skip
    assert all(abs(size - n) <= 32 for n, size in sizes.items()), sizes
    assert sum(size == n for n, size in sizes.items()) >= 0.8 * len(sizes), sizes


@pytest.mark.parametrize("code", ["0012", "2412", "1806", "2916"])
def test_a_compressed_corner_has_two_equal_panels_on_either_side(code):
    """What RCIP takes a block for (its levels halve the inner panels): with the maximum
    camber aft (1806, 2916) the panels growing from the edge's block ran into the camber
    corner's, and the first mesh solved to garbage (1806: a change of 1e16, three meshes to
    1696 nodes)."""
    shape = Naca4(code)
    for depth in (0, 1):
        p = mesh(shape, shape.interior_point, shape.size, refine=depth)
        for blk in BoundarySolver(p).blocks:
            k = blk.nodes[:: p.order] // p.order
            length = p.b[k] - p.a[k]
            assert p.b[k[0]] == p.a[k[1]] and p.b[k[2]] == p.a[k[3]]
            assert length[0] == pytest.approx(length[1], rel=1e-9)
            assert length[2] == pytest.approx(length[3], rel=1e-9)
    if code == "1806":
        assert PotentialFlow(shape).nodes < 1200  # 928, measured


# ---- 3. the estimate bounds the error ------------------------------------------------------------
def _cases():
    jouk = ConformalBody(joukowski_map_coefficients(JOUKOWSKI, 1.0)).added_inertia()
    return [
        ("ellipse", Ellipse(2.0, 1.0), ellipse_added_inertia(2.0, 1.0, 1.0), (128, 192, 256),
         _FLOOR),
        ("thin ellipse", Ellipse(1.0, 0.01), ellipse_added_inertia(1.0, 0.01, 1.0), (None,),
         _FLOOR),
        ("joukowski", JoukowskiFoil(JOUKOWSKI, 1.0), jouk, (1024, 1536, None), _CUSP),
        ("triangle", Polygon(np.exp(2j * np.pi * np.arange(3) / 3)), regular_mass(3, 1.0),
         (320, 480, None), _FLOOR),
        ("square", Polygon([(1, 1), (-1, 1), (-1, -1), (1, -1)]), regular_mass(4, math.sqrt(2)),
         (320, None), _FLOOR),
    ]  # fmt: skip


_FLOOR = 2e-12  # rounding in the compressed corners and the references
# the Joukowski cusp's floor, which the estimate (a change between meshes) does not see: the
# error is 4e-11 to 5e-11 at every N from 1024 to 2048, with compressed and with graded
# panels alike (docs/fluid.md)
_CUSP = 6e-11


@pytest.mark.slow
@pytest.mark.parametrize("case", _cases(), ids=lambda c: c[0])
def test_the_error_estimate_bounds_the_error(case):
    """Against closed forms and conformal or Schwarz-Christoffel maps, at given node counts
    and with the default (``None``), down to the floor of the discretisation."""
    _, shape, want, counts, floor = case
    for nodes in counts:
        f = PotentialFlow(shape, nodes=nodes)
        got = f.added_inertia()
        if np.ndim(want) == 0:
            err = abs(got[1, 1] - want) / want
        else:
            err = rel(got, want)
        assert err <= f.error + floor, (nodes, err, f.error)


def test_the_thin_ellipse_converges_without_optimism():
    """Reproducer 3: on Ellipse(1, 0.01) the old estimate equalled the error."""
    f = PotentialFlow(Ellipse(1.0, 0.01))
    err = rel(f.added_inertia(), ellipse_added_inertia(1.0, 0.01, 1.0))
    assert err < 1e-10 and err <= f.error + 1e-13


# ---- 4. the cusp ------------------------------------------------------------------------------
@pytest.mark.slow
def test_joukowski_foil_to_its_conformal_map():
    f = PotentialFlow(JoukowskiFoil(JOUKOWSKI, 1.0))
    want = ConformalBody(joukowski_map_coefficients(JOUKOWSKI, 1.0)).added_inertia()
    assert rel(f.added_inertia(), want) < 1e-10
    assert abs(f.centre_of_circulation - JOUKOWSKI) < 1e-10
    got = f.kutta_circulation((0.0, 1.0, 0.0))
    assert got == pytest.approx(kutta_translation(1.0, JOUKOWSKI, 1.0), rel=1e-9)


# ---- 5. points next to a cusp -------------------------------------------------------------------
@pytest.mark.slow
def test_points_next_to_the_cusp_are_outside():
    f = PotentialFlow(JoukowskiFoil(JOUKOWSKI, 1.0), nodes=1536)
    z = np.array([1.982474384479919 + 0.004075861866918j])
    assert not f.inside(z)[0]
    assert np.all(np.isfinite(f.velocity(z, (0.0, 1.0, 0.0))))
    # points just off both surfaces near the edge: the side of the true curve
    arc = f.shape.arcs[0]
    s = np.array([0.002, 0.01, 0.05, 0.95, 0.99, 0.998])
    p, dp, _ = arc.evaluate(s)
    normal = -1j * dp / np.abs(dp)  # into the fluid
    for d in (1e-4, 1e-6):
        assert not f.inside(p + d * np.abs(p - 2.0) * normal).any()
        assert f.inside(p - d * np.abs(p - 2.0) * normal * 1e-3).all()


# ---- 6. many vertices, memory -----------------------------------------------------------------
def test_requests_beyond_the_memory_budget_are_refused_before_allocating():
    # beyond 3072 nodes the fast multipole path: O(N) bytes, 12 200 a node
    with pytest.raises(ValueError, match=r"nodes=1000000 needs about 12.2 GB \(12200000000 bytes"):
        PotentialFlow(Ellipse(2.0, 1.0), nodes=1_000_000)
    with pytest.raises(ValueError, match=r"bytes\), beyond the budget"):
        PotentialFlow(Ellipse(2.0, 1.0), nodes=1_000_000_000)


def test_a_polygon_of_20000_vertices_is_refused_with_the_budget():
    t = TWO_PI * np.arange(20_000) / 20_000
    shape = Polygon(np.exp(1j * t) * (1 + 0.1 * np.cos(5 * t)))
    with pytest.raises(ConvergenceError, match=r"Polygon.*GB.*raise max_nodes"):
        PotentialFlow(shape)


# ---- issue 13: scales -----------------------------------------------------------------------
@pytest.mark.parametrize("scale", [1e-60, 1e40])
def test_the_solve_is_scale_free(scale):
    """The shape is solved in a frame scaled by its size: a polygon at any scale gives the
    tensor and the centre of the unit one scaled back (``L^4``, ``L^3``, ``L^2``; ``L``)."""
    base = np.array([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)])
    unit = PotentialFlow(Polygon(base), nodes=576)
    big = PotentialFlow(Polygon(base * scale), nodes=576)
    assert math.isfinite(big.error) and big.error == pytest.approx(unit.error, rel=1e-6, abs=1e-14)
    powers = np.array([[4, 3, 3], [3, 2, 2], [3, 2, 2]])
    np.testing.assert_allclose(big.added_inertia() / scale**powers, unit.added_inertia(),
                               rtol=1e-12, atol=1e-13)  # fmt: skip
    assert abs(big.centre_of_circulation / scale - unit.centre_of_circulation) < 1e-12


def test_a_tiny_polygon_has_a_finite_estimate():
    """Issue 13: a polygon scaled by 1e-150 (its rotational entry, ``L^4``, underflows)."""
    base = np.array([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)])
    f = PotentialFlow(Polygon(base * 1e-150))
    assert math.isfinite(f.error) and f.error < 1e-9
    assert abs(f.centre_of_circulation) > 0.0 and np.isfinite(f.added_inertia()).all()


def test_the_karman_trefftz_kutta_circulation_to_the_map():
    f = PotentialFlow(KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3))
    got = f.kutta_circulation((0.0, 0.0, 1.0))
    assert got == pytest.approx(kutta_translation(1j), rel=3e-7)


@pytest.mark.slow
def test_a_measured_outline_solves_with_the_defaults():
    """Reproducer 1's outline: a C^2 spline; panels on its knots are polynomial arcs, so the
    Gauss rule is exact on the geometry and the order converges geometrically."""
    f = PotentialFlow(Outline(ellipse_points(1000)))
    assert f.error < 1e-10
    # the spline through the points is within O(h^4) of the ellipse, and so is its flow
    assert rel(f.added_inertia(), ellipse_added_inertia(2.0, 1.0, 1.0)) < 1e-9


def test_outline_panels_end_on_the_knots():
    shape = Outline(ellipse_points(40))
    p = mesh(shape, 0j, 1.0)
    knots = np.array(shape.arcs[0].breaks)
    assert p.order == 4
    assert np.all(np.isin(knots, p.a)) and np.all(np.isin(knots, p.b))
    assert mesh(shape, 0j, 1.0, refine=2).order == 6


@pytest.mark.slow
def test_a_polygon_of_many_sides_solves_with_the_defaults():
    """A regular 65-gon: with more than 32 corners the panels have 8 nodes (4160 unknowns
    at least with 16), and the estimate still bounds the Schwarz-Christoffel error."""
    f = PotentialFlow(Polygon(np.exp(2j * np.pi * np.arange(65) / 65)))
    assert mesh(f.shape, 0j, 1.0).order == 8
    err = abs(f.added_inertia()[1, 1] - regular_mass(65, 1.0)) / regular_mass(65, 1.0)
    assert f.error < 1e-10 and err <= f.error + 2e-12


def star(points: int, depth: float) -> np.ndarray:
    """The vertices of a star polygon: radii ``1 +- depth`` in turn."""
    k = np.arange(points)
    return (1.0 + depth * (-1.0) ** k) * np.exp(2j * np.pi * k / points)


@pytest.mark.slow
def test_a_star_of_many_sharp_points_solves_with_the_defaults():
    """A 40-point star of 20 and 322 degrees: with 8-node panels (beyond 32 corners) the
    estimate stalled at 4e-10 on 328 320 nodes; with 16 it bounds the error against
    ``2 pi |c|^2 - area``, ``c`` the Schwarz-Christoffel capacity (the star's translational
    added mass, isotropic by its symmetry)."""
    vertices = star(40, 0.3)
    f = PotentialFlow(Polygon(vertices))
    assert mesh(f.shape, 0j, 1.0).order == 16
    area = 0.5 * np.sum((np.conj(vertices) * np.roll(vertices, -1)).imag)
    want = TWO_PI * abs(SchwarzChristoffelMap(vertices, tol=1e-12).c) ** 2 - area
    err = abs(f.added_inertia()[1, 1] - want) / want
    assert f.error < 1e-10 and err <= f.error + _FLOOR


# rounding at an acute corner's deep levels: a random triangle of 43, 58 and 79 degrees scatters
# by 2e-12 to 8e-12 between meshes of 544 to 3072 nodes (estimates 1e-12 to 1.1e-11)
_SCATTER = 1e-11


@pytest.mark.slow
@settings(max_examples=6, deadline=None)
@given(
    radii=st.lists(st.floats(0.6, 1.4), min_size=3, max_size=24),
    jitter=st.lists(st.floats(-0.3, 0.3), min_size=24, max_size=24),
)
@example(radii=[1.3, 0.7] * 6, jitter=[0.0] * 24)  # a 12-point star of 54 and 247 degrees
@example(radii=[0.866, 1.375, 0.628], jitter=[0.0] * 24)  # near the triangle above
# found by CI: the Schwarz-Christoffel root finder stepped to a last gap of -9e-16
@example(
    radii=[1.4, 1.1, 0.6117561008635937, 0.7708500856702957, 1.0401285990776918,
           1.1453079524685266, 1.073839174687519, 0.7719238767956842, 1.4, 0.9700243814172418,
           1.0335349092279917, 1.1703228165959545, 1.1189391502610633, 0.829961378858042,
           0.6001521554685141, 1.0810181933839285, 0.8774103294331088, 1.1126719470138013,
           0.874616306672609, 0.7383871541004485, 0.99999, 1.4],
    jitter=[0.0] * 5 + [-0.030073968824143482, 0.0, -0.3, 0.0, -0.14800783704432594,
                        0.16257511579092326, 0.08264865785686465, 0.0, -0.22611038881746842,
                        0.13913102554145085, 0.02260394777939817, -0.260148662806442]
    + [0.0] * 4 + [0.3, 0.0, 0.0],
)  # fmt: skip
def test_random_polygons_converge_by_default_within_their_estimate(radii, jitter):
    """Star polygons of random radii at jittered angles: the default solve converges and its
    estimate bounds the error of the translational trace ``m11 + m22 = 4 pi |c|^2 - 2
    area`` (any body), ``c`` from the Schwarz-Christoffel map (an independent method)."""
    n = len(radii)
    z = np.array(radii) * np.exp(1j * TWO_PI * (np.arange(n) + np.array(jitter[:n])) / n)
    try:
        shape = Polygon(z)
    except ValueError:  # a vertex on the line of its neighbours, ... : not this test's
        assume(False)
    sc = SchwarzChristoffelMap(shape.vertices, tol=1e-12)
    f = PotentialFlow(shape)
    tensor = f.added_inertia()
    want = 4.0 * math.pi * abs(sc.c) ** 2 - 2.0 * sc.area
    err = abs(tensor[1, 1] + tensor[2, 2] - want) / want
    assert f.error < 1e-10 and err <= f.error + _SCATTER, (err, f.error)


@pytest.mark.slow
def test_a_spline_of_more_knots_than_the_budget_holds_crosses_them():
    """2000 knots need 10 000 unknowns refined: beyond a budget of 7168 nodes, the panels
    cross the knots (where the spline is smooth enough for the default tol)."""
    shape = Outline(ellipse_points(2000))
    f = PotentialFlow(shape, max_nodes=7168)
    assert mesh(shape, 0j, 1.0, refine=1).size > f.nodes
    assert f.error < 1e-10
    assert rel(f.added_inertia(), ellipse_added_inertia(2.0, 1.0, 1.0)) < 1e-9


# ---- the solver's paths ----------------------------------------------------------------------
def test_corners_are_compressed_where_the_arcs_are_analytic_up_to_them():
    """NACA edges and the Joukowski cusp (``z - z_te ~ s^2``) and thin polygon wedges are
    compressed; a Karman-Trefftz edge (``s^(2 - tau/pi)``) keeps its graded panels."""
    assert all(c.compressed for c in corners(Naca4("0012")))
    assert [c.compressed for c in corners(JoukowskiFoil(JOUKOWSKI, 1.0))] == [True]
    assert all(c.compressed for c in corners(Polygon([(0, 0), (3, -0.2), (3, 0.4)])))
    (kt,) = corners(KarmanTrefftzFoil(-0.08 + 0.1j, 1.0, 0.3))
    assert not kt.compressed and kt.warped
    assert PotentialFlow(Naca4("2412")).nodes < 1000  # 1408 with its edge graded


def test_gmres_and_lu_give_the_same_solution(monkeypatch):
    """Beyond ``_FAST`` unknowns the system is solved by GMRES on the fast multipole
    method's products, to 1e-3 of the tolerance (1e-13 by default)."""
    import hydrosleigh.flow._boundary as boundary

    shape = Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)])
    direct = PotentialFlow(shape, nodes=576)
    monkeypatch.setattr(boundary, "_FAST", 0)
    iterative = PotentialFlow(shape, nodes=576)
    solver = iterative._density.solver
    assert solver._fast is not None and solver.rtol == 1e-13
    assert rel(iterative.added_inertia(), direct.added_inertia()) < 1e-12
    assert abs(iterative.centre_of_circulation - direct.centre_of_circulation) < 1e-12


def test_gmres_stops_where_a_restart_no_longer_halves_the_residual(monkeypatch):
    """A column whose residual cannot reach ``rtol`` (below the products' rounding) ends
    after the restart that failed to halve it, not after all ``_RESTARTS``."""
    import hydrosleigh.flow._fast as fast

    p = mesh(Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)]), 0j, 1.0, 576)
    system = fast.FastSystem(p, BoundarySolver(p).blocks)
    calls = []
    matvec = system.matvec
    monkeypatch.setattr(system, "matvec", lambda x: calls.append(1) or matvec(x))
    rhs = np.real(p.z)[:, None]
    x, ok = system.solve(rhs, 1e-30)
    assert not ok and len(calls) < fast._RESTARTS * fast._RESTART
    residual = np.linalg.norm(rhs[:, 0] - matvec(x[:, 0])) / np.linalg.norm(rhs)
    assert residual < 1e-13
