"""Exterior maps of cambered NACA sections (issue 15, item 1): the maximum camber is a corner
on both surfaces (the thickness laid off normal to a mean line whose curvature jumps; 3e-4 rad
for 2412), which left the map at 1.1e-8 (2412) to 1.2e-7 (6409) and returned it so. Its
Karman-Trefftz factors open it before Wegmann's method: the maps reach the default tol,
against the flow solver's tensor and centre; the Green's function vanishes on the boundary
and the inverse round-trips there; a map that misses tol raises ConvergenceError."""

from __future__ import annotations

import math
from functools import cache

import numpy as np
import pytest

from hydrosleigh.flow import ConformalMap, ConvergenceError, PotentialFlow
from hydrosleigh.flow.conformal import TrailingEdgeMap
from hydrosleigh.shapes import Naca4

TWO_PI = 2.0 * math.pi
# 3330 thick (30%), 1401 thin (1%, its corners 1e-6 rad), 1930 cambered at 90% of the chord
# (Wegmann's first step failed there while each arc took a quarter of the parameter)
SECTIONS = ["2412", "4415", "6409", "3330", "1401", "1930"]


@cache
def section(digits: str) -> tuple[Naca4, TrailingEdgeMap, PotentialFlow]:
    shape = Naca4(digits)
    return shape, ConformalMap.from_shape(shape), PotentialFlow(shape)


CORNERS = [(0, 1), (2, 3)]  # (before, after): the arcs at the maximum camber, upper and lower


@pytest.mark.parametrize("digits", SECTIONS)
def test_cambered_sections_reach_the_default_tolerance(digits):
    shape, m, f = section(digits)
    assert isinstance(m, TrailingEdgeMap)
    assert len(m.openings) == 3  # the edge and both corners of maximum camber
    assert m.error <= 1e-10  # measured 2.9e-11 to 3.0e-11 (2.5e-11 for 3330)
    # the tensor and the centre against the boundary solver, within both stated errors
    # (measured 5e-14 to 1.5e-12 and 2e-15 to 4e-14)
    bound = m.error + f.error
    want = f.added_inertia()
    assert np.abs(m.added_inertia() - want).max() <= 10 * bound * np.abs(want).max()
    assert abs(m.a0 - f.centre_of_circulation) <= 10 * bound * shape.size


@pytest.mark.parametrize("digits", ["2412", "6409"])
def test_green_vanishes_on_the_boundary_at_the_maximum_camber(digits):
    """At points of the shape's boundary up to 1e-9 (in the arcs' parameter) from either
    corner, ``|G|`` is at most what the map's error allows: ``error * size`` times the
    normal derivative of ``G`` there (measured 0.45 to 0.61 of it, 2.4e-12 at most)."""
    shape, m, _ = section(digits)
    s = np.geomspace(1e-9, 1e-2, 8)
    z0 = 1.3 + 0.4j
    for before, after in CORNERS:
        z = np.concatenate([shape.arcs[after].evaluate(s)[0],
                            shape.arcs[before].evaluate(1.0 - s)[0]])  # fmt: skip
        dz = np.concatenate([shape.arcs[after].evaluate(s)[1],
                             shape.arcs[before].evaluate(1.0 - s)[1]])  # fmt: skip
        outward = -1j * dz / np.abs(dz)
        h = 1e-5 * shape.size
        slope = np.abs(m.green(z + h * outward, z0)) / h
        assert np.all(slope > 0.01)  # G grows off the body: the bound is not vacuous
        assert np.all(np.abs(m.green(z, z0)) <= 2.0 * m.error * shape.size * slope)


@pytest.mark.parametrize("digits", ["2412", "6409"])
def test_inverse_round_trips_at_the_maximum_camber(digits):
    shape, m, _ = section(digits)
    t = TWO_PI * np.arange(1 << 14) / (1 << 14)
    ring = m(np.exp(1j * t))
    for _, after in CORNERS:
        corner = complex(shape.arcs[after].evaluate(np.zeros(1))[0][0])
        tk = t[np.argmin(np.abs(ring - corner))]
        assert abs(m(np.exp(1j * tk)) - corner) < 1e-3 * shape.size
        radius = 1.0 + np.concatenate([[0.0], np.geomspace(1e-10, 1e-1, 10)])
        angle = tk + np.array([-1e-3, -1e-7, 0.0, 1e-7, 1e-3])
        zeta = (radius[:, None] * np.exp(1j * angle)[None, :]).ravel()
        z = m(zeta)
        back = m.inverse(z)
        scale = abs(m.c) + np.abs(z - m.a0)
        assert np.all(np.abs(m(back) - z) <= 1e-12 * scale)
        # the map is one-to-one with |f'| of order 1 there: the preimage itself comes back
        np.testing.assert_array_less(
            np.abs(back - zeta), 1e-10 * scale / np.abs(m.derivative(zeta))
        )


def test_a_map_that_misses_its_tolerance_is_refused():
    """NACA 0012 to 1e-13: Wegmann's method stops at 2^17 points with 1.9e-13 (its leading
    edge is only C^1,1); the map is not returned, the error names the shape, what was
    reached and what allows it."""
    with pytest.raises(ConvergenceError, match=r"Naca4\(digits='0012'.*above tol=1e-13.*raise tol"):
        ConformalMap.from_shape(Naca4("0012"), tol=1e-13)
