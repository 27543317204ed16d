"""Simulation: ``simulate`` with scipy or the closed form, and the ``Trajectory`` it returns."""

from hydrosleigh.integrate.simulate import SYSTEMS, State, simulate
from hydrosleigh.integrate.trajectory import COLUMNS, Trajectory

__all__ = ["COLUMNS", "SYSTEMS", "State", "Trajectory", "simulate"]
