"""What a sweep can compute at each point: names, units, codes and the evaluators.

Units are SI per unit depth of the planar body (the model is unit-agnostic: any consistent
set works; these are the ones written in the ``units`` attributes). Masses per unit depth are
in kg m-1, so ``J`` is in kg m, ``M, N, Z`` in kg m-1 and ``L1, L2`` in kg; energies are
J m-1 = kg m s-2 and ``rho alpha`` is in kg s-1.

Every quantity belongs to a *group* that says what it needs: the sleigh alone (``sleigh``),
the initial velocities (``state``), :func:`~hydrosleigh.analysis.region` per point
(``region``), :func:`~hydrosleigh.analysis.analyze` per point (``analysis``) or the limit
cycle of the design's gait, ``[actuation]`` and ``[drag]`` (``swim``, one per design, by
:func:`~hydrosleigh.analysis.swimming.gait_cycles`). Each group has
one evaluator in :data:`EVALUATORS`, called once per design with all of its states: this is
the seam where a vectorised path replaces the per-point calls of a group.

Categorical quantities are small integer codes with CF ``flag_values`` and ``flag_meanings``.
A float is NaN (a code ``-1``) where it does not apply, e.g. the period of a supercritical
state; the ``comment`` attribute of each variable says where. The initial state itself is
undefined (every state quantity NaN or ``-1``) only when ``initial.energy_fraction`` meets a
design without a line of equilibria (``Z = L1 = 0``, ``h0 = inf``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from hydrosleigh.analysis import LABELS, analyze, region, vectorised
from hydrosleigh.dynamics.reduced import energy
from hydrosleigh.integrate.state import State
from hydrosleigh.model import Sleigh

__all__ = ["EVALUATORS", "GROUPS", "QUANTITIES", "STATUS", "Quantity", "evaluate"]

ENERGY_UNITS = "kg m s-2"  # J m-1: energy per unit depth


@dataclass(frozen=True)
class Quantity:
    """One output variable of a sweep.

    Attributes
    ----------
    name, long_name, units
        Variable name and its ``long_name`` and ``units`` attributes.
    group
        What it needs: ``"sleigh"``, ``"state"``, ``"region"`` or ``"analysis"``.
    dtype
        ``"f8"`` for numbers, ``"i1"``/``"i2"`` for codes and counts (``-1``: undefined).
    flags
        Meanings of the codes ``0, 1, ...`` of a categorical quantity.
    comment
        Where the value is NaN or ``-1``.
    undefined
        Whether code ``-1`` means "undefined" (every code but ``status``).
    """

    name: str
    long_name: str
    units: str
    group: str
    dtype: str = "f8"
    flags: tuple[str, ...] = ()
    comment: str = ""
    undefined: bool = True

    @property
    def fill(self):
        """The value where the quantity does not apply: NaN, or the code ``-1``."""
        return np.nan if self.dtype == "f8" else -1

    def attrs(self) -> dict:
        """``units``, ``long_name``, the CF flags of a code, ``comment``."""
        out = {"units": self.units, "long_name": self.long_name}
        if self.flags:
            first = -1 if self.undefined else 0
            out["flag_values"] = list(range(first, len(self.flags)))
            out["flag_meanings"] = " ".join((*(["undefined"] * self.undefined), *self.flags))
        if self.comment:
            out["comment"] = self.comment
        return out


_SUB = "NaN unless h < h0 (subcritical)"
_SUPER = "NaN unless h >= h0 (or the state is an equilibrium, whose radius it is)"
_REGIMES = ("subcritical", "critical", "supercritical")
_BOUNDARIES = ("none", "h0", "h1", "h2", "equilibrium")
_MOTIONS = ("none", "periodic", "unbounded", "annulus-periodic", "annulus-dense")
_GAIT = "of the design's gait, whatever the initial state; NaN where the state is undefined"

QUANTITIES: dict[str, Quantity] = {
    q.name: q
    for q in (
        Quantity("D", "D = J M - L2^2", "kg2", "sleigh"),
        Quantity("E", "E = J Z^2 + 2 Z L1 L2 + M L1^2", "kg3 m-1", "sleigh"),
        Quantity("h0", "critical energy h0", ENERGY_UNITS, "sleigh", comment="inf if Z = L1 = 0"),
        Quantity("h1", "energy of the equilibrium with omega = 0", ENERGY_UNITS, "sleigh",
                 comment="inf if Z = 0"),
        Quantity("h2", "energy of the equilibrium with v1 = 0", ENERGY_UNITS, "sleigh",
                 comment="inf if L1 = 0"),
        Quantity("omega", "initial angular velocity", "rad s-1", "state"),
        Quantity("v1", "initial forward velocity of the contact point", "m s-1", "state"),
        Quantity("h", "energy H(omega, v1) of the initial state", ENERGY_UNITS, "state"),
        Quantity("regime", "energy regime relative to h0", "1", "region", "i1", _REGIMES),
        Quantity("region", "region of the reduced phase plane (section 3.1)", "1", "region",
                 "i1", ("none", *LABELS), "none: on a separatrix h0, h1, h2 or on ell"),
        Quantity("boundary", "separatrix or line the state lies on", "1", "region", "i1",
                 _BOUNDARIES),
        Quantity("r_plus", "signed radius v1/omega of the limit circle as t -> +inf", "m",
                 "region", comment=_SUPER + "; inf for a straight line"),
        Quantity("r_minus", "signed radius v1/omega of the limit circle as t -> -inf", "m",
                 "region", comment=_SUPER + "; inf for a straight line"),
        Quantity("same_direction", "limit circles traversed the same way", "1", "region", "i1",
                 ("false", "true"), "-1 where undefined (subcritical, or a straight limit)"),
        Quantity("cusps", "zeros of v1 on the orbit (per period if h < h0)", "1", "region",
                 "i2"),
        Quantity("period", "period T of the reduced motion (E:Period)", "s", "analysis",
                 comment=_SUB),
        Quantity("delta_theta", "heading increment over one period (E:Deltaphi)", "rad",
                 "analysis", comment=_SUB),
        Quantity("delta_x", "shift of the contact point over one period, x", "m", "analysis",
                 comment=_SUB + "; from theta = x = y = 0"),
        Quantity("delta_y", "shift of the contact point over one period, y", "m", "analysis",
                 comment=_SUB + "; from theta = x = y = 0"),
        Quantity("planar_motion", "motion of the contact point on the plane (Theorem 3.1)",
                 "1", "analysis", "i1", _MOTIONS,
                 "none above h0 (the path tends to the limit circles)"),
        Quantity("centre_distance", "distance between the centres of the limit circles", "m",
                 "analysis", comment=_SUPER + "; NaN if a limit is straight"),
        Quantity("mean_speed", "net speed of the gait's limit cycle (chord per period / T)",
                 "m s-1", "swim", comment=_GAIT),
        Quantity("mean_v1", "mean forward velocity v1 on the limit cycle", "m s-1", "swim",
                 comment=_GAIT),
        Quantity("mean_power", "mean actuator power on the limit cycle", "kg m s-3", "swim",
                 comment=_GAIT),
        Quantity("cost_of_transport", "actuator work per distance on the limit cycle",
                 "kg s-2", "swim", comment=_GAIT + "; inf for a gait that goes nowhere"),
        Quantity("heading_drift", "heading change per period on the limit cycle", "rad",
                 "swim", comment=_GAIT),
        Quantity("multiplier", "largest modulus of the limit cycle's Floquet multipliers",
                 "1", "swim", comment=_GAIT),
    )
}  # fmt: skip
"""Every quantity a sweep can compute, by name."""

STATUS = Quantity(
    "status", "whether the point was computed", "1", "sleigh", "i1",
    ("ok", "undefined_state", "refused"),
    "undefined_state: initial.energy_fraction with h0 = inf; refused: the analysis refused the "
    "point (e.g. its quadrature budget near Z = L1 = 0), its quantities are NaN or -1",
    undefined=False,
)  # fmt: skip
"""Always written: 0 where every quantity was computed."""

GROUPS = ("sleigh", "state", "region", "analysis", "swim")
"""Groups from the cheapest to the costliest; ``analysis`` gives everything ``region`` gives."""


def _codes(q: Quantity, value) -> int:
    if value is None:
        return 0 if q.name in ("boundary", "region", "planar_motion") else -1
    if isinstance(value, bool):
        return int(value)
    if q.name == "cusps":
        return int(value)
    return q.flags.index(value)


def _record_value(q: Quantity, value):
    if q.dtype == "f8":
        return np.nan if value is None else float(value)
    return _codes(q, value)


def _region_record(sleigh: Sleigh, state: State) -> dict:
    r = region(sleigh, state)
    return {
        "regime": r.regime.value, "region": r.label, "boundary": r.boundary,
        "r_plus": r.r_plus, "r_minus": r.r_minus, "same_direction": r.same_direction,
        "cusps": r.cusps,
    }  # fmt: skip


def _per_point(record: Callable[[Sleigh, State], dict]):
    """An evaluator that calls ``record(sleigh, state)`` for each defined state."""

    def evaluator(sleigh: Sleigh, omega, v1, names: Sequence[str]) -> dict[str, np.ndarray]:
        out = {n: np.full(omega.shape, QUANTITIES[n].fill, QUANTITIES[n].dtype) for n in names}
        for i in np.flatnonzero(np.isfinite(omega)) if names else ():
            rec = record(sleigh, State(float(omega[i]), float(v1[i])))
            for n in names:
                out[n][i] = _record_value(QUANTITIES[n], rec[n])
        return out

    return evaluator


def _constants(sleigh: Sleigh, omega, v1, names: Sequence[str]) -> dict[str, np.ndarray]:
    return {n: np.full(omega.shape, getattr(sleigh, n), dtype=float) for n in names}


def _state(sleigh: Sleigh, omega, v1, names: Sequence[str]) -> dict[str, np.ndarray]:
    values = {"omega": omega, "v1": v1, "h": energy(omega, v1, sleigh.J, sleigh.M, sleigh.L2)}
    return {n: np.asarray(values[n], dtype=float) for n in names}


VECTORISED = ("period", "delta_theta", "delta_x", "delta_y", "planar_motion", "r_plus",
              "r_minus", "centre_distance")  # fmt: skip
"""Quantities from :mod:`~hydrosleigh.analysis.vectorised` (compiled closed forms)."""


def _vectorised(sleigh: Sleigh, w, v, names: Sequence[str]) -> dict[str, np.ndarray]:
    """The :data:`VECTORISED` ``names`` of the defined states ``w, v``.

    Raises
    ------
    ValueError
        If the scalar analysis refused a state (``refused``): the sweep then computes the
        design point by point and gives that point status ``refused``.
    """
    values: dict[str, np.ndarray] = {}
    refused = np.zeros(w.shape, bool)
    if {"period", "delta_theta", "delta_x", "delta_y", "planar_motion"} & set(names):
        m = vectorised.monodromies(sleigh, w, v)
        refused |= m.refused
        # a relative equilibrium has no period: a circle, or a straight line (as ``analyze``)
        kind = vectorised.invariants(sleigh, w, v).kind
        still = np.isin(kind, [vectorised.KINDS.index(k) for k in ("equilibrium", "uniform")])
        straight = (w == 0.0) & (v != 0.0)
        motion = np.where(straight, _MOTIONS.index("unbounded"), _MOTIONS.index("periodic"))
        values.update(period=m.period, delta_theta=m.delta_theta, delta_x=m.delta_x,
                      delta_y=m.delta_y)  # fmt: skip
        values["planar_motion"] = np.where(still, motion, m.motion + 1)
    if {"r_plus", "r_minus"} & set(names):
        r = vectorised.limit_radii(sleigh, w, v)
        values.update(r_plus=r.r_plus, r_minus=r.r_minus)
    if "centre_distance" in names:
        d = vectorised.centre_distances(sleigh, w, v)
        values["centre_distance"] = d.distance
        refused |= d.refused
    if refused.any():
        i = int(np.argmax(refused))
        raise ValueError(f"the analysis refused {int(refused.sum())} state(s), the first "
                         f"(omega, v1) = ({float(w[i])!r}, {float(v[i])!r})")  # fmt: skip
    return {n: values[n] for n in names}


def _compiled(per_point: Callable) -> Callable:
    """``per_point`` with the :data:`VECTORISED` quantities from the compiled closed forms."""

    def evaluator(sleigh: Sleigh, omega, v1, names: Sequence[str]) -> dict[str, np.ndarray]:
        fast = [n for n in names if n in VECTORISED]
        out = per_point(sleigh, omega, v1, [n for n in names if n not in VECTORISED])
        rows = np.flatnonzero(np.isfinite(omega))
        for n, value in _vectorised(sleigh, omega[rows], v1[rows], fast).items():
            out[n] = np.full(omega.shape, QUANTITIES[n].fill, QUANTITIES[n].dtype)
            out[n][rows] = value
        return out

    return evaluator


def _swim(sleigh: Sleigh, omega, v1, names: Sequence[str], gait) -> dict[str, np.ndarray]:
    """The limit cycle's means of the gait ``(actuation, drag)``, at every defined state.

    Raises
    ------
    ValueError
        If the search does not converge (the points get status ``refused``).
    """
    from hydrosleigh.analysis.swimming import CycleNotFoundError, gait_cycles

    actuation, drag = gait
    try:
        cycle = gait_cycles(sleigh, [actuation], drag)
    except CycleNotFoundError as exc:
        raise ValueError(str(exc)) from None
    return {n: np.where(np.isfinite(omega), cycle[n][0], np.nan) for n in names}


EVALUATORS: dict[str, Callable] = {
    "sleigh": _constants,
    "state": _state,
    "region": _compiled(_per_point(_region_record)),
    "analysis": _compiled(_per_point(analyze)),
    "swim": _swim,
}
"""``group -> evaluator(sleigh, omega, v1, names) -> {name: array}``: the states of one
design (NaN where undefined) in, one array per requested name out; ``swim``'s takes the
design's ``gait = (actuation, drag)`` too."""


def evaluate(sleigh: Sleigh, omega, v1, names: Sequence[str],
             gait=(None, None)) -> dict[str, np.ndarray]:  # fmt: skip
    """The quantities ``names`` for the states ``(omega, v1)`` of one design, whose gait
    is ``(actuation, drag)``.

    ``region`` quantities come from the ``analysis`` evaluator when that one runs anyway.
    """
    omega, v1 = np.asarray(omega, dtype=float), np.asarray(v1, dtype=float)
    groups = {QUANTITIES[n].group for n in names}
    out: dict[str, np.ndarray] = {}
    for group in GROUPS:
        wanted = [n for n in names if QUANTITIES[n].group == group]
        if group == "analysis":
            wanted += [n for n in names if QUANTITIES[n].group == "region"]
        elif group == "region" and "analysis" in groups:
            continue
        if wanted:
            extra = (gait,) if group == "swim" else ()
            out.update(EVALUATORS[group](sleigh, omega, v1, wanted, *extra))
    return out
