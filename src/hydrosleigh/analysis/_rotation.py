"""Theorem 3.1 for many states at once: the rules of ``planar.classify``, compiled.

``classify`` finds the fraction ``p/q`` (``q <= MAX_DENOMINATOR``) nearest to
``nu = Delta theta / 2 pi`` and accepts it within ``ROTATION_TOL |nu|``. For ``|nu| < 500``
that tolerance is below ``1 / (2 q^2)``, so by Legendre's theorem an accepted fraction is a
convergent of the continued fraction of ``nu``, and no two fractions can be accepted (they
differ by at least ``1 / q q' >= 1e-6``). The kernel therefore checks the convergents alone.
It leaves to ``classify`` (code :data:`UNDECIDED`) the rows where floating point could
decide otherwise than exact arithmetic: ``|nu| >= 500`` (or NaN), ``0 < |nu| < 1e-290``
(the fixed point may overflow), a partial quotient within ``1e-8`` of an integer, a distance
within ``1e-3`` of the tolerance.

This module imports numba.
"""

from __future__ import annotations

import math

from hydrosleigh.analysis._fastmath import fma, jit
from hydrosleigh.analysis.planar import MAX_DENOMINATOR, ROTATION_TOL

PERIODIC, UNBOUNDED, ANNULUS_PERIODIC, ANNULUS_DENSE = range(4)  # vectorised.MOTIONS
NO_PERIOD, UNDECIDED = -1, -2
_LARGE, _TINY, _NEAR_INTEGER, _NEAR_TOLERANCE = 500.0, 1e-290, 1e-8, 1e-3


@jit
def _accepted_denominator(nu):
    """``q`` of the accepted convergent of ``nu >= 0``, 0 if none, -1 if undecided."""
    threshold = ROTATION_TOL * nu
    p0, q0, p1, q1 = 0.0, 1.0, 1.0, 0.0  # convergents k - 2 and k - 1
    x = nu
    while True:
        a = math.floor(x)
        p0, q0, p1, q1 = p1, q1, a * p1 + p0, a * q1 + q0
        if q1 > MAX_DENOMINATOR:
            return 0
        d = abs(fma(nu, q1, -p1)) / q1
        if abs(d - threshold) <= _NEAR_TOLERANCE * threshold:
            return -1
        if d <= threshold:
            return int(q1)
        f = x - a
        if f < _NEAR_INTEGER or f > 1.0 - _NEAR_INTEGER:
            return -1
        x = 1.0 / f


@jit
def planar_motion(period, turn, dx, dy, scale, codes):
    """``codes[i]``: the motion of row ``i`` (``-1`` without a period, ``-2``: undecided)."""
    for i in range(period.size):
        if not math.isfinite(period[i]):
            codes[i] = NO_PERIOD
            continue
        nu = abs(turn[i]) / (2.0 * math.pi)
        if not nu < _LARGE or (0.0 < nu < _TINY) or not math.isfinite(dx[i] + dy[i]):
            codes[i] = UNDECIDED
            continue
        q = 1 if nu == 0.0 else _accepted_denominator(nu)
        if q < 0:
            codes[i] = UNDECIDED
        elif q == 0:
            codes[i] = ANNULUS_DENSE
        elif q > 1:
            codes[i] = ANNULUS_PERIODIC
        else:
            moving = math.hypot(dx[i], dy[i]) > 1e-9 * max(scale[i], 1e-300)
            codes[i] = UNBOUNDED if moving else PERIODIC
