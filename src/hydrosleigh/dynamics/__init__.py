"""Vector fields: Kirchhoff, Chaplygin-Lamb, constrained and reduced (plain-float kernels),
the terms of free point vortices, and those of a rotor, a moving mass, drag and thrust."""

from hydrosleigh.dynamics.actuation import Actuation, Drag, MovingMass, actuated_rhs
from hydrosleigh.dynamics.reduced import energy, equilibrium_function, poisson_bracket, reduced_rhs
from hydrosleigh.dynamics.unreduced import (
    chaplygin_lamb_force,
    chaplygin_lamb_rhs,
    constrained_rhs,
    fin_force,
    kirchhoff_rhs,
)
from hydrosleigh.dynamics.vortices import PointVortices, fin_frame_map

__all__ = [
    "Actuation",
    "Drag",
    "MovingMass",
    "PointVortices",
    "actuated_rhs",
    "chaplygin_lamb_force",
    "chaplygin_lamb_rhs",
    "constrained_rhs",
    "energy",
    "equilibrium_function",
    "fin_force",
    "fin_frame_map",
    "kirchhoff_rhs",
    "poisson_bracket",
    "reduced_rhs",
]
