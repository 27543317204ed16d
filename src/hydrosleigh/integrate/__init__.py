"""Simulation: ``simulate`` with scipy or the closed form, and the ``Trajectory`` it returns."""

from hydrosleigh.integrate._simulate import METHODS, SYSTEMS, simulate
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.integrate.trajectory import COLUMNS, Trajectory

__all__ = ["COLUMNS", "METHODS", "SYSTEMS", "State", "Trajectory", "as_state", "simulate"]
