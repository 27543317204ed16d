"""Vector fields: Kirchhoff, Chaplygin-Lamb, constrained and reduced (plain-float kernels)."""

from hydrosleigh.dynamics.reduced import energy, equilibrium_function, poisson_bracket, reduced_rhs
from hydrosleigh.dynamics.unreduced import (
    chaplygin_lamb_force,
    chaplygin_lamb_rhs,
    constrained_rhs,
    fin_force,
    kirchhoff_rhs,
)

__all__ = [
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
