"""The seven regions of the reduced phase space (section 3.1) for any signs and orderings.

Labelling convention (the paper's Figure 2(b) is the reference case ``L1 > 0``,
``alpha < 0``, ``Z < 0``, ``h1 < h2``):

* I: ``h < h0`` (periodic reduced motion);
* for ``h > h0`` the level is cut by ``ell`` into two heteroclinic arcs. The *near* arc lies
  on the side of ``ell`` that holds the origin (``s`` has the sign of ``rho alpha``), the
  *far* arc on the other side. With ``lo = min(h1, h2)`` and ``hi = max(h1, h2)``:
  II (near) and III (far) for ``h0 < h < lo``; IV (near) and V (far) for ``lo < h < hi``;
  VI (near) and VII (far) for ``h > hi``. Even labels are near arcs, odd labels far arcs.
* With ``alpha = 0`` the origin lies on ``ell``; the *near* arc is then the one with
  ``s < 0``.

In the reference case this reproduces the paper's descriptions (II: same direction, two
cusps; III: same direction, no cusp; IV: opposite directions, two cusps; V: opposite, none;
VI, VII: opposite, one cusp each). When ``h2 < h1`` the band ``(h2, h1)`` keeps the labels IV
and V but its arcs have circles traversed the same way and one cusp each: the descriptors
returned with the label say so. Points on the separatrices (``h = h0, h1, h2``) or on ``ell``
have no label; :attr:`Region.boundary` names what they lie on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.analysis.energies import CRITICAL_RTOL, Regime
from hydrosleigh.analysis.exact import ON_LINE_RTOL, exact_solution, reduced_state
from hydrosleigh.dynamics.reduced import energy, equilibrium_function
from hydrosleigh.integrate.state import State
from hydrosleigh.model.sleigh import Sleigh, as_sleigh

__all__ = ["LABELS", "Region", "region", "region_labels"]

LABELS = ("I", "II", "III", "IV", "V", "VI", "VII")
"""Region names; :func:`region_labels` numbers them 1 .. 7 (0 for no region)."""


@dataclass(frozen=True)
class Region:
    """Where an initial state lies and what defines that region.

    Attributes
    ----------
    label
        ``"I"`` .. ``"VII"``, or ``None`` on a boundary.
    boundary
        ``None`` inside a region, else ``"h0"``, ``"h1"``, ``"h2"`` (on that separatrix) or
        ``"equilibrium"`` (on ``ell``; also every state when ``alpha = Z = L1 = 0``).
    regime
        Energy regime.
    side
        ``"near"`` or ``"far"`` arc for ``h >= h0`` (``None`` below).
    r_plus, r_minus
        Signed limit radii ``v1/omega`` for ``h >= h0`` (``None`` below).
    same_direction
        Whether the limit circles are traversed the same way (``None`` if not defined).
    cusps
        Zeros of ``v1`` along the orbit: over the whole orbit for ``h >= h0``, per period
        for ``h < h0``.
    """

    label: str | None
    boundary: str | None
    regime: Regime
    side: str | None
    r_plus: float | None
    r_minus: float | None
    same_direction: bool | None
    cusps: int


def _close(h: float, level: float) -> bool:
    return math.isfinite(level) and abs(h - level) <= CRITICAL_RTOL * max(level, 1e-300)


def region(sleigh: Sleigh, initial: State | tuple) -> Region:
    """The region of the initial state and its descriptors (section 3.1)."""
    st = reduced_state(initial)
    sol = exact_solution(sleigh, State(st.omega, st.v1))
    h, reg = sol.h, sol.regime
    if sol.kind == "rest":
        return Region("I", None, reg, None, None, None, None, 0)
    if sol.kind in ("equilibrium", "uniform"):
        r = st.v1 / st.omega if st.omega != 0 else (math.inf if st.v1 else 0.0)
        return Region(None, "equilibrium", reg, None, r, r, True, 0)
    cusps = _cusps(sleigh, h, sol.branch)
    if reg is Regime.SUBCRITICAL:
        return Region("I", None, reg, None, None, None, None, cusps)
    eqs = sol.limits
    plus, minus = eqs[0], eqs[-1]
    same = None if 0.0 in (plus.omega, minus.omega) else bool((plus.omega > 0) == (minus.omega > 0))
    origin_sign = math.copysign(1.0, sleigh.rho_alpha) if sleigh.rho_alpha != 0 else -1.0
    side = "near" if sol.branch == origin_sign else "far"
    boundary = "h0" if reg is Regime.CRITICAL else None
    for name, level in (("h1", sleigh.h1), ("h2", sleigh.h2)):
        if boundary is None and _close(h, level):
            boundary = name
    label = None if boundary is not None else LABELS[int(_band_label(sleigh, h, side == "far")) - 1]
    return Region(label, boundary, reg, side, plus.radius, minus.radius, same, cusps)


def _band_label(sleigh: Sleigh, h, far):
    """Region number 2 .. 7 of supercritical energies ``h`` on the near or far arc."""
    lo, hi = sorted((sleigh.h1, sleigh.h2))
    band = (np.asarray(h) >= lo).astype(int) + (np.asarray(h) >= hi)
    return 2 + 2 * band + np.asarray(far, dtype=int)


def region_labels(sleigh: Sleigh, omega, v1) -> np.ndarray:
    """Region numbers of many states at once (vectorised :func:`region`): 1 .. 7 for
    I .. VII (``LABELS[n - 1]``), 0 on a separatrix or on ``ell``.

    Unlike :func:`region`, which measures ``h - h0`` of each state in exact arithmetic, the
    energy bands are decided in floating point: states within rounding error of ``h0, h1, h2``
    count as on the separatrix (0).
    """
    sleigh = as_sleigh(sleigh)
    omega, v1 = np.broadcast_arrays(check.reals("omega", omega), check.reals("v1", v1))
    J, M, L1, L2, Z, a = sleigh.reduced_args
    with np.errstate(over="ignore", invalid="ignore"):
        h = energy(omega, v1, J, M, L2)
    if not np.all(np.isfinite(h)):
        i = np.unravel_index(int(np.argmax(~np.isfinite(h))), h.shape)
        raise ValueError(f"omega, v1 must be finite with a finite energy, got omega="
                         f"{omega[i]!r}, v1={v1[i]!r}")  # fmt: skip
    s = equilibrium_function(omega, v1, L1, Z, a)
    on_line = np.abs(s) <= ON_LINE_RTOL * (np.abs(L1 * omega) + np.abs(Z * v1) + abs(a))
    origin_sign = math.copysign(1.0, a) if a != 0 else -1.0
    labels = np.where(h < sleigh.h0, 1, _band_label(sleigh, h, np.sign(s) != origin_sign))
    near_level = np.zeros(h.shape, dtype=bool)
    for level in (sleigh.h0, sleigh.h1, sleigh.h2):
        if math.isfinite(level):
            near_level |= np.abs(h - level) <= CRITICAL_RTOL * max(level, 1e-300)
    if sleigh.E == 0.0:  # no line of equilibria: region I, or all equilibria (alpha = 0 too)
        return np.full(h.shape, 0 if a == 0.0 else 1)
    labels = np.where((near_level & (h > 0)) | (on_line & (h > 0)), 0, labels)
    return np.where(h == 0.0, 0 if a == 0.0 else 1, labels).astype(np.int8)


def _cusps(sleigh: Sleigh, h: float, branch: int) -> int:
    """Points of the level with ``v1 = 0`` that lie on the orbit (not on ``ell``)."""
    omega = math.sqrt(2.0 * h / sleigh.J)
    s = equilibrium_function(np.array([omega, -omega]), 0.0, sleigh.L1, sleigh.Z, sleigh.rho_alpha)
    if sleigh.E == 0.0 or h < sleigh.h0:  # the periodic orbit is the whole ellipse
        return int(np.count_nonzero(s != 0.0))
    return int(np.count_nonzero(np.sign(s) == branch))
