"""Simulation: ``simulate`` with scipy or the closed form, and the ``Trajectory`` it returns."""

from hydrosleigh.integrate._simulate import SYSTEMS, simulate
from hydrosleigh.integrate.state import State, as_state
from hydrosleigh.integrate.trajectory import COLUMNS, Trajectory

__all__ = ["COLUMNS", "SYSTEMS", "State", "Trajectory", "as_state", "simulate"]
