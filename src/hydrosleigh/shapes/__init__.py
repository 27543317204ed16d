"""Planar bodies as closed counter-clockwise chains of smooth arcs (numpy; numba for the
compiled loops of point location and the NACA surface).

Every shape gives its arcs (``z(s)``, ``z'(s)``, ``z''(s)`` on ``s`` in ``[0, 1]``, joined at
corners), its area, centroid and second moments, the mass properties of a uniform body, points
for drawing, point location and, for foils, its trailing edge. Points are complex numbers
``z = x + i y`` in the shape frame. :mod:`hydrosleigh.flow` computes the fluid around them.
"""

from hydrosleigh.shapes._geometry import Arc, MassProperties, Shape, TrailingEdge
from hydrosleigh.shapes.curves import Ellipse, FourierCurve, Outline, Polygon
from hydrosleigh.shapes.foils import JoukowskiFoil, KarmanTrefftzFoil, Naca4

__all__ = [
    "Arc",
    "Ellipse",
    "FourierCurve",
    "JoukowskiFoil",
    "KarmanTrefftzFoil",
    "MassProperties",
    "Naca4",
    "Outline",
    "Polygon",
    "Shape",
    "TrailingEdge",
]
