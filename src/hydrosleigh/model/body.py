"""A rigid body with a fin: its shape, its mass properties and where the fin is.

Everything is given in the *shape frame* (the frame the shape is defined in: for an ellipse its
principal frame). The *fin frame* has its origin at the fin's contact point and its first axis
along the fin; the sleigh's equations are written in it (paper, section 3).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.flow import PotentialFlow
from hydrosleigh.model.inertia import body_inertia, ellipse_added_inertia
from hydrosleigh.se2 import change_of_frame, frame_velocity_map
from hydrosleigh.shapes import Ellipse, Shape

__all__ = ["Body", "fluid_coefficients"]


@dataclass(frozen=True)
class Body:
    """A rigid planar body with a fin.

    Parameters
    ----------
    shape
        Its outline, a :class:`hydrosleigh.shapes.Shape`.
    mass, inertia
        Its mass and its moment of inertia about the centre of mass.
    centre_of_mass
        In the shape frame.
    contact
        The fin's contact point ``(r, s)``, in the shape frame.
    angle
        The angle ``upsilon`` from the shape frame's first axis to the fin, counter-clockwise.

    See Also
    --------
    Body.uniform : a body of uniform density.
    """

    shape: Shape
    mass: float
    inertia: float
    centre_of_mass: tuple[float, float] = (0.0, 0.0)
    contact: tuple[float, float] = (0.0, 0.0)
    angle: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.shape, Shape):
            raise TypeError(f"shape must be a hydrosleigh.shapes.Shape, got {self.shape!r}")
        check.shape_scale("shape", self.shape, solved=False)
        object.__setattr__(self, "mass", check.positive("mass", self.mass))
        object.__setattr__(self, "inertia", check.positive("inertia", self.inertia))
        object.__setattr__(
            self, "centre_of_mass", check.point("centre_of_mass", self.centre_of_mass)
        )
        object.__setattr__(self, "contact", check.point("contact", self.contact))
        object.__setattr__(self, "angle", check.real("angle", self.angle))

    @classmethod
    def uniform(cls, shape: Shape, density: float, contact=(0.0, 0.0), angle: float = 0.0) -> Body:
        """A body of uniform density (mass per unit area): mass, moment of inertia and centre
        of mass from the shape's area and second moments."""
        props = shape.mass_properties(check.positive("density", density))
        if not (math.isfinite(props.mass) and math.isfinite(props.inertia)):
            raise ValueError(f"density={density!r} is too large for the shape: the body's mass "
                             "or inertia overflows; rescale the units")  # fmt: skip
        com = props.centroid
        return cls(shape, props.mass, props.inertia, (com.real, com.imag), contact, angle)

    @classmethod
    def from_mass(
        cls,
        shape: Shape,
        *,
        density: float | None = None,
        mass: float | None = None,
        inertia: float | None = None,
        centre_of_mass=(0.0, 0.0),
        contact=(0.0, 0.0),
        angle: float = 0.0,
    ) -> Body:
        """A body of uniform ``density``, or of given ``mass``, ``inertia`` (about the centre
        of mass) and ``centre_of_mass``: the two ways a configuration describes one."""
        if density is not None:
            if mass is not None or inertia is not None:
                raise ValueError("give either density, or mass and inertia, not both")
            if check.point("centre_of_mass", centre_of_mass) != (0.0, 0.0):
                raise ValueError("centre_of_mass: a uniform body (density) has it at its centroid")
            return cls.uniform(shape, density, contact, angle)
        if mass is None or inertia is None:
            raise ValueError("the body needs density, or both mass and inertia")
        return cls(shape, mass, inertia, centre_of_mass, contact, angle)

    def to_fin_frame(self, z) -> np.ndarray:
        """Shape-frame points (complex) in fin-frame coordinates."""
        return cmath.exp(-1j * self.angle) * (np.asarray(z, dtype=complex) - complex(*self.contact))

    def outline(self, n: int = 512) -> np.ndarray:
        """``n`` points of the outline in the fin frame (complex), for drawing."""
        return self.to_fin_frame(self.shape.outline(n))

    def velocity_in_shape_frame(self, xi) -> np.ndarray:
        """``(omega, v1, v2)`` of the shape frame's origin (shape axes) from the fin frame's."""
        return np.linalg.solve(frame_velocity_map(self.contact, self.angle), np.asarray(xi, float))

    def tensor(self) -> np.ndarray:
        """The body's inertia tensor (E:Inertia_Matrices_2D) in the fin frame."""
        own = body_inertia(self.mass, self.inertia, self.centre_of_mass)
        return change_of_frame(own, self.contact, self.angle)


def fluid_coefficients(shape: Shape, *, nodes: int | None = None, tol: float = 1e-10, flow=None):
    """The added-inertia tensor for ``rho = 1`` and the centre of circulation, shape frame.

    An :class:`~hydrosleigh.shapes.Ellipse` uses the closed form (E:Added_Inertia_Ellipse,
    with Lamb's added moment, errata E27) and its centre; every other shape the potential-flow
    solver (:class:`hydrosleigh.flow.PotentialFlow`, or the solved ``flow`` given).

    Returns
    -------
    tensor : numpy.ndarray
        3 x 3, order ``(omega, v1, v2)``.
    centre : complex
        Where ``alpha = beta = 0``.
    """
    nodes = None if nodes is None else check.nodes("nodes", nodes)
    tol = check.tolerance("tol", tol)
    if flow is None and isinstance(shape, Ellipse):
        return ellipse_added_inertia(shape.A, shape.B, 1.0), 0j
    if flow is None:
        check.shape_scale("shape", shape)
        flow = PotentialFlow(shape, nodes=nodes, tol=tol)
    elif not isinstance(flow, PotentialFlow):
        raise TypeError(f"flow must be a PotentialFlow or None, got {type(flow).__name__}")
    elif flow.shape is not shape:
        raise ValueError("flow: the solved flow is of another shape")
    return flow.added_inertia(1.0), complex(flow.centre_of_circulation)
