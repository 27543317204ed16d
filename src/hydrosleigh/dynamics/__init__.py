"""Vector fields: Kirchhoff, Chaplygin-Lamb, constrained and reduced (plain-float kernels),
and the reduced one with a rotor, drag and thrust."""

from hydrosleigh.dynamics.actuation import Actuation, Drag, MovingMass, actuated_rhs
from hydrosleigh.dynamics.reduced import energy, equilibrium_function, poisson_bracket, reduced_rhs
from hydrosleigh.dynamics.unreduced import (
    chaplygin_lamb_force,
    chaplygin_lamb_rhs,
    constrained_rhs,
    fin_force,
    kirchhoff_rhs,
)

__all__ = [
    "Actuation",
    "Drag",
    "MovingMass",
    "actuated_rhs",
    "chaplygin_lamb_force",
    "chaplygin_lamb_rhs",
    "constrained_rhs",
    "energy",
    "equilibrium_function",
    "fin_force",
    "kirchhoff_rhs",
    "poisson_bracket",
    "reduced_rhs",
]
