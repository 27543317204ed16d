"""The fast multipole path of the flow solver (issue 14: polygons and outlines of any vertex
count): the multipole sums against the direct ones, the matrix-free solve against the dense
one on the same mesh, the many-vertex shapes by default against Schwarz-Christoffel and closed
forms, and the memory budget's refusals before anything is allocated."""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest
from test_flow import rel
from test_flow_convergence import ellipse_points, regular_mass

from hydrosleigh.flow import ConvergenceError, PotentialFlow, _boundary, potential
from hydrosleigh.flow._fmm import _TERMS, _THETA, Plan
from hydrosleigh.model import ellipse_added_inertia
from hydrosleigh.shapes import Ellipse, Naca4, Outline, Polygon

TWO_PI = 2.0 * math.pi


# ---- (a) the multipole sums ------------------------------------------------------------------
@pytest.mark.parametrize("separate", [True, False], ids=["targets", "sources"])
def test_the_multipole_sums_match_the_direct_ones(separate):
    """Every separated pair of boxes errs by about ``_THETA^_TERMS`` of the sum of its
    ``|q_j|/|zeta_j - z|`` (the expansions' truncation), the derivative by ``_TERMS`` times
    that of ``|q_j|/|zeta_j - z|^2``: the bound follows from the order, not from the points
    (random ones, half on a circle as a boundary's are)."""
    rng = np.random.default_rng(14)
    n = 3000
    src = rng.random(n) + 1j * rng.random(n)
    src[: n // 2] = 0.5 + 0.5j + 0.3 * np.exp(TWO_PI * 1j * rng.random(n // 2))
    q = rng.standard_normal((n, 2)) + 1j * rng.standard_normal((n, 2))
    if separate:
        tgt = 2.0 * rng.random(2000) - 0.5 + 1j * (2.0 * rng.random(2000) - 0.5)
        plan = Plan(src, np.zeros(n, complex), tgt)
    else:
        tgt = src
        plan = Plan(src, np.zeros(n, complex))
    d = src[None, :] - tgt[:, None]
    inv = np.divide(1.0, d, out=np.zeros_like(d), where=d != 0)  # i == j left out
    got, slope = plan(q, derivative=True)
    bound = _THETA**_TERMS + 1e-14  # and rounding
    assert np.all(np.abs(got - inv @ q) <= bound * (np.abs(inv) @ np.abs(q)))
    assert np.all(np.abs(slope - inv**2 @ q) <= _TERMS * bound * (np.abs(inv) ** 2 @ np.abs(q)))
    # one column as a vector: the same sums (to rounding, not bit for bit)
    assert np.all(np.abs(plan(q[:, 0]) - got[:, 0]) <= 1e-14 * (np.abs(inv) @ np.abs(q[:, 0])))


# ---- (b) the matrix-free solve against the dense one -------------------------------------------
@pytest.mark.parametrize(
    "shape, nodes",
    [(Polygon([(0, 0), (2, 0), (1.5, 1), (0.3, 1.4)]), 576), (Naca4("2412"), 1024)],
    ids=["quadrilateral", "naca2412"],
)
def test_the_matrix_free_solve_matches_the_dense_one(monkeypatch, shape, nodes):
    """The same meshes (``nodes`` and its half) on both paths: ``_FAST`` lowered so that the
    small mesh takes the multipole sums, sparse corrections and GMRES; the tensor, the centre,
    the estimate, the Kutta circulation and the velocity near the body (the fields' sums,
    :func:`_fast.cauchy_at`) agree to the sums' and GMRES's ``1e-14``, amplified by the
    system's conditioning; the Kutta circulation to what its fit makes of them."""
    dense = PotentialFlow(shape, nodes=nodes)
    monkeypatch.setattr(_boundary, "_FAST", 0)
    fast = PotentialFlow(shape, nodes=nodes)
    assert fast._density.solver._fast is not None and dense._density.solver._fast is None
    assert rel(fast.added_inertia(), dense.added_inertia()) < 1e-10
    assert abs(fast.centre_of_circulation - dense.centre_of_circulation) < 1e-10 * shape.size
    assert fast.error == pytest.approx(dense.error, rel=1e-3, abs=1e-12)
    # points near and far: the ones inside are NaN on both
    ring = np.exp(1j * np.linspace(0.0, TWO_PI, 9))
    z = shape.interior_point + np.outer(shape.size * np.array([0.6, 1.0, 2.0]), ring).ravel()
    xi = (0.3, 1.0, -0.5)
    got, want = fast.velocity(z, xi), dense.velocity(z, xi)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    assert np.isfinite(want).sum() > 9
    assert rel(got[np.isfinite(got)], want[np.isfinite(want)]) < 1e-10
    if shape.trailing_edge is not None:
        # a least-squares fit of w near the edge (powers up to 6): its 1e-12 differences
        # there become 4e-8 in the singular coefficient (measured)
        kutta = fast.kutta_circulation(xi), dense.kutta_circulation(xi)
        assert kutta[0] == pytest.approx(kutta[1], rel=2e-7)


# ---- (c) many vertices by default ----------------------------------------------------------
@pytest.mark.slow
def test_the_65_gon_and_the_outline_take_the_fast_path_by_default():
    """A regular 65-gon (3120 nodes) and an outline of 1000 points (5000) are beyond
    ``_FAST``; with the defaults they meet the Schwarz-Christoffel mass and the ellipse's
    closed form (its spline through the points is within ``O(h^4)`` of it)."""
    gon = PotentialFlow(Polygon(np.exp(TWO_PI * 1j * np.arange(65) / 65)))
    outline = PotentialFlow(Outline(ellipse_points(1000)))
    assert gon.nodes > _boundary._FAST and outline.nodes > _boundary._FAST
    want = regular_mass(65, 1.0)
    assert abs(gon.added_inertia()[1, 1] - want) / want <= gon.error + 2e-12 < 1e-10
    assert rel(outline.added_inertia(), ellipse_added_inertia(2.0, 1.0, 1.0)) < 1e-9


# ---- (d) a polygon of 10 000 vertices ------------------------------------------------------
@pytest.mark.slow
def test_a_regular_polygon_of_10000_vertices_solves_by_default():
    """320 000 coarse nodes at least (8 a panel, four panels a corner), within the memory
    budget by the estimate; its translational mass is the Schwarz-Christoffel one."""
    n = 10_000
    f = PotentialFlow(Polygon(np.exp(TWO_PI * 1j * np.arange(n) / n)))
    assert f.error < f.tol
    m = f.added_inertia()
    want = regular_mass(n, 1.0)
    assert abs(m[1, 1] - want) / want <= f.error + 2e-12
    assert abs(m[2, 2] - want) / want <= f.error + 2e-12


# ---- (e) the memory budget ---------------------------------------------------------------
def _peak(call) -> int:
    """Bytes allocated at the peak of ``call`` (which must raise)."""
    tracemalloc.start()
    try:
        with pytest.raises((ValueError, ConvergenceError)) as err:
            call()
        return tracemalloc.get_traced_memory()[1], str(err.value)
    finally:
        tracemalloc.stop()


def test_a_request_past_the_budget_is_refused_with_the_estimate_before_allocating():
    peak, message = _peak(lambda: PotentialFlow(Ellipse(2.0, 1.0), nodes=10_000_000))
    need = _boundary.memory(10_000_000)
    assert f"needs about {need / 1e9:.3g} GB ({need} bytes)" in message and "max_nodes" in message
    assert peak < 1e6


def test_a_first_mesh_past_the_memory_budget_is_refused_with_its_estimate(monkeypatch):
    """A 1000-gon's 32 000 nodes are within the nodes that 420 MB holds, but not with its
    graded mesh (:func:`_boundary.graded_size`, 304 000 nodes): refused from the mesh alone,
    its solver never built."""
    shape = Polygon(np.exp(TWO_PI * 1j * np.arange(1000) / 1000))
    monkeypatch.setattr(potential, "_MEMORY", 420e6)
    first = _boundary.mesh(shape, shape.interior_point, shape.size)
    need = _boundary.memory(first.size, _boundary.graded_size(first))
    assert first.size <= _boundary.capacity(420e6) and need > 420e6
    built = []
    monkeypatch.setattr(potential, "BoundarySolver", lambda p: built.append(p))
    with pytest.raises(ConvergenceError, match=rf"at {first.size} nodes .*{need} bytes.*max_nodes"):
        PotentialFlow(shape)
    assert not built


def test_max_nodes_is_checked_against_the_meshes_that_follow_the_geometry():
    """Issue 14's reproducer: a 65-gon's automatic meshes have 8-node panels (2080 nodes at
    least, 4160 with the 16 of ``nodes=``), so ``max_nodes=4096`` solves it (at 3120) and
    2048 is refused naming the least."""
    shape = Polygon(np.exp(TWO_PI * 1j * np.arange(65) / 65))
    assert PotentialFlow(shape, max_nodes=4096).nodes == 3120
    with pytest.raises(ValueError, match="max_nodes must be >= 2080, got 2048"):
        PotentialFlow(shape, max_nodes=2048)
    with pytest.raises(ConvergenceError, match=r"exceed the budget \(2080 nodes, .* GB of memory"):
        PotentialFlow(shape, max_nodes=2080)


def test_a_given_max_nodes_stays_within_the_machines_memory(monkeypatch):
    """A budget of nodes that the memory could not hold is refused by the estimate, not by
    the out-of-memory killer: here a machine of 100 MB, a 1000-gon and 10^6 nodes allowed."""
    shape = Polygon(np.exp(TWO_PI * 1j * np.arange(1000) / 1000))
    monkeypatch.setattr(potential, "_machine_memory", lambda: 1e8)
    built = []
    monkeypatch.setattr(potential, "BoundarySolver", lambda p: built.append(p))
    with pytest.raises(ConvergenceError, match=r"bytes\).* \(1000000 nodes, 0.1 GB of memory"):
        PotentialFlow(shape, max_nodes=10**6)
    with pytest.raises(ValueError, match=r"nodes=64000 needs about .* \(0.1 GB, or max_nodes"):
        PotentialFlow(shape, nodes=64_000, max_nodes=10**6)
    assert not built


@pytest.mark.parametrize("nodes", [3072, 3088, 50_000])
def test_the_estimate_is_continuous_in_form_and_bounds_the_capacity(nodes):
    """The dense path's ``40 N^2`` up to ``_FAST``, ``O(N)`` beyond; :func:`_boundary.capacity`
    is the most nodes within a budget."""
    limit = _boundary.memory(nodes)
    assert _boundary.memory(_boundary.capacity(limit)) <= limit
    assert _boundary.capacity(limit) >= nodes
