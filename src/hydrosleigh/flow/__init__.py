"""The exterior potential flow of a rigid planar body (numpy and scipy only).

:class:`PotentialFlow` solves a boundary integral equation for the stream function around any
:class:`hydrosleigh.shapes.Shape` and gives the added-inertia tensor, the centre of
circulation and the circulation constants ``alpha, beta``, fields (potential, stream function,
velocity, pressure) near and far from the body, the pressure force, the Kutta circulation of a
foil and the flow of a point vortex. Method, conventions and accuracy: ``docs/fluid.md``.
"""

from hydrosleigh.flow.conformal import ConformalMap
from hydrosleigh.flow.potential import ConvergenceError, Field, PotentialFlow

__all__ = ["ConformalMap", "ConvergenceError", "Field", "PotentialFlow"]
