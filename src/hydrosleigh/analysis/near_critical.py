"""Energies below ``h0`` with a prescribed rotation ``Delta theta / 2 pi`` (Proposition 4.2).

``Delta theta(h)`` (:func:`~hydrosleigh.analysis.planar.delta_theta`) is monotone on
``(0, h0)`` and unbounded at ``h0``, and it inverts in closed form:

.. math:: h = h_0\\Big(1 - \\big(1 - \\Delta\\theta / K\\big)^{-2}\\Big), \\qquad
          K = 2\\pi\\,\\mathrm{sign}(\\rho\\alpha)\\sqrt D\\,P/E .
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.analysis.planar import delta_theta
from hydrosleigh.model.sleigh import Sleigh, as_sleigh

__all__ = ["energies_with_rotation", "energy_for_delta_theta"]

MAX_COUNT = 10**6
"""The most energies :func:`energies_with_rotation` returns at once."""


def _gain(sleigh: Sleigh) -> float:
    """``K``: ``Delta theta = K (1 - sqrt(h0 / (h0 - h)))``."""
    sleigh = as_sleigh(sleigh)
    if sleigh.rho_alpha == 0.0 or sleigh.E == 0.0:
        raise ValueError("Delta theta is constant here (alpha = 0 or Z = L1 = 0)")
    P = sleigh.M * sleigh.L1 + sleigh.L2 * sleigh.Z
    if P == 0.0:
        raise ValueError("M L1 + L2 Z = 0: Delta theta = 0 for every subcritical energy")
    return 2.0 * math.pi * math.copysign(1.0, sleigh.rho_alpha) * math.sqrt(sleigh.D) * P / sleigh.E


def energy_for_delta_theta(sleigh: Sleigh, target):
    """The subcritical energy whose ``Delta theta`` is ``target`` (vectorised).

    ``Delta theta`` has the sign of ``-K``; a target of the other sign is refused. Written as
    ``h = h0 (-q) (2 - q) / (1 - q)^2`` with ``q = target / K`` it keeps its relative
    precision for small targets.
    """
    k = _gain(sleigh)
    q = check.reals("target", target) / k
    if np.any(~np.isfinite(q)) or np.any(q > 0):
        raise ValueError(
            f"target must be finite with the sign of Delta theta ({'-' if k > 0 else '+'}) here"
        )
    return sleigh.h0 * (-q / (1.0 - q)) * ((2.0 - q) / (1.0 - q))  # each factor <= 1, < 2


def energies_with_rotation(
    sleigh: Sleigh, rotation: float | Fraction, *, delta: float, count: int = 10
) -> np.ndarray:
    """The first ``count`` energies in ``(h0 - delta, h0)`` with ``Delta theta / 2 pi``
    equal to ``rotation`` modulo 1, in increasing order.

    A rational ``rotation = p/q`` gives periodic motion, an integer gives unbounded (or
    periodic) motion, an irrational number quasi-periodic motion (Theorem 3.1).
    """
    delta, count = check.real("delta", delta), check.count("count", count)
    if count > MAX_COUNT:
        raise ValueError(f"count must be <= {MAX_COUNT}, got {count}")
    rotation = check.real("rotation", rotation)
    h0 = as_sleigh(sleigh).h0
    if not (h0 - delta < h0 and delta <= h0):  # h0 - delta is a float below h0
        raise ValueError(f"delta must satisfy 0 < delta <= h0 = {h0} and h0 - delta < h0 in "
                         f"floating point, got {delta}")  # fmt: skip
    sign = -math.copysign(1.0, _gain(sleigh))
    start = float(delta_theta(sleigh, sleigh.h0 - delta)) / (2.0 * math.pi)
    frac = rotation % 1.0
    # the rotation numbers beyond |start| that are = frac mod 1, in order of growing |.|
    if sign > 0:
        first = math.floor(start - frac) + 1 + frac
        values = first + np.arange(count)
    else:
        first = math.ceil(start - frac) - 1 + frac
        values = first - np.arange(count)
    return energy_for_delta_theta(sleigh, 2.0 * math.pi * values)
