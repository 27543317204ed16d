"""What a sweep is: a base configuration, the parameters it varies, the quantities it computes.

A parameter is named ``table.key`` (or ``table.key[i]`` for one component of a pair) after
the tables of a run configuration (:func:`~hydrosleigh.io.load_config`): ``fin.angle``,
``fin.contact[0]``, ``fluid.kappa``, ``body.B``, ``sleigh.L2``, ``initial.v1``, ... Two more
initial-condition parameters exist only in sweeps: ``initial.energy_fraction`` (the energy as a
fraction of each design's ``h0``) and ``initial.angle`` (the direction of ``(omega, v1)``);
see :func:`~hydrosleigh.analysis.state_at_energy`. The points are either a grid (the product
of :class:`Axis` values, in C order: the last axis varies fastest) or a :class:`Sample` of
uniform random points. Points are numbered ``0 .. size - 1`` and cut into chunks of
``chunk`` points, the unit of work and of resumption.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.sweep.quantities import GROUPS, QUANTITIES, STATUS, Quantity

__all__ = ["PARAMETERS", "Axis", "Sample", "SweepSpec", "parse_parameter"]

FORMAT_VERSION = 1
"""Version of the layout of a sweep's output folder; part of the digest."""

PARAMETERS: dict[str, tuple[str, str]] = {
    "sleigh.J": ("kg m", "J: moment of inertia about the contact point"),
    "sleigh.M": ("kg m-1", "M: mass entry of the tensor"),
    "sleigh.N": ("kg m-1", "N: transverse mass entry of the tensor"),
    "sleigh.L1": ("kg", "L1: coupling of omega and v2"),
    "sleigh.L2": ("kg", "L2: coupling of omega and v1 (the tensor holds -L2)"),
    "sleigh.Z": ("kg m-1", "Z: coupling of v1 and v2"),
    "sleigh.rho": ("kg m-3", "fluid density rho"),
    "sleigh.alpha": ("m3 s-1", "circulation constant alpha (E:circ_constants)"),
    "sleigh.beta": ("m3 s-1", "circulation constant beta (E:circ_constants)"),
    "sleigh.kappa": ("m2 s-1", "circulation kappa"),
    "body.A": ("m", "major semi-axis A"),
    "body.B": ("m", "minor semi-axis B"),
    "body.density": ("kg m-3", "density of the uniform body"),
    "body.mass": ("kg m-1", "mass of the body"),
    "body.inertia": ("kg m", "moment of inertia of the body about its centre of mass"),
    "body.centre_of_mass[0]": ("m", "centre of mass, major-axis coordinate"),
    "body.centre_of_mass[1]": ("m", "centre of mass, minor-axis coordinate"),
    "body.digits": ("1", "NACA four-digit code mptt as a number (12 is 0012)"),
    "fin.contact[0]": ("m", "contact point of the fin, major-axis coordinate r"),
    "fin.contact[1]": ("m", "contact point of the fin, minor-axis coordinate s"),
    "fin.angle": ("rad", "fin angle upsilon from the major axis"),
    "fluid.rho": ("kg m-3", "fluid density rho"),
    "fluid.kappa": ("m2 s-1", "circulation kappa"),
    "initial.omega": ("rad s-1", "initial angular velocity omega"),
    "initial.v1": ("m s-1", "initial forward velocity v1"),
    "initial.energy_fraction": ("1", "initial energy as a fraction of h0"),
    "initial.angle": ("rad", "direction of (omega, v1) in the phase plane"),
    "actuation.amplitude": ("rad", "amplitude of the rotor's periodic angle law"),
    "actuation.frequency": ("s-1", "frequency f of the rotor's law"),
    "actuation.skew": ("1", "second harmonic of the rotor's sine law"),
    "actuation.rotor_inertia": ("kg m", "J_r: moment of inertia of the rotor"),
    "drag.c_omega": ("kg m s-1", "linear drag coefficient of the turning rate omega"),
    "drag.c_v": ("kg m-1 s-1", "linear drag coefficient of the forward velocity v1"),
}
"""Every parameter a sweep may vary: ``name -> (units, long_name)``."""

_NOT_SWEPT = {
    "run": "the [run] settings do not change any quantity a sweep computes",
    "initial.theta": "the pose does not change any quantity a sweep computes",
    "initial.x": "the pose does not change any quantity a sweep computes",
    "initial.y": "the pose does not change any quantity a sweep computes",
    "initial.v2": "the reduced analysis keeps v2 = 0 (the fin forbids side slip)",
    "body.shape": "parameters are numbers; the shape is set in the base configuration",
}
_NAME = re.compile(r"^([a-z_]+)\.([A-Za-z_0-9]+)(?:\[([01])\])?$")
MAX_POINTS = 2**48
"""No sweep has more points than this (the disk-space check usually refuses far fewer)."""

DEFAULT_MAX_POINTS = 1_000_000
"""The work budget of ``hydrosleigh sweep`` and ``atlas`` (``--max-points``): at most this
many points."""

EPS = float(np.finfo(float).eps)
_COST = {"sleigh": 1, "state": 1, "region": 16, "analysis": 128, "swim": 512}
"""Relative cost of a point of each evaluator group: ``2**16 / cost`` points are about a
second of work on one core."""
SECONDS_PER_DESIGN = 1e-3
"""About the time to build one design (its configuration and sleigh): measured 1 ms."""
SHAPE_PARAMETERS = ("body.digits",)
"""Parameters that change the shape: each design solves its flow."""
SECONDS_PER_SHAPE = 0.1
"""About the time to build a design of a new shape: the flow solve of a NACA section
(measured 0.06 to 0.13 s of CPU time)."""


def parse_parameter(name: str) -> tuple[str, str, int | None]:
    """``"fin.contact[1]" -> ("fin", "contact", 1)``; refuses names no sweep can vary."""
    if not isinstance(name, str):
        raise TypeError(f"a parameter name must be a string, got {type(name).__name__}")
    m = _NAME.match(name)
    if m is None:
        raise ValueError(
            f"parameter {name!r} is not of the form table.key or table.key[i] "
            "(e.g. fin.angle, fin.contact[0])"
        )
    table, key, index = m[1], m[2], m[3]
    for prefix in (table, f"{table}.{key}"):
        if prefix in _NOT_SWEPT:
            raise ValueError(f"parameter {name!r} cannot be swept: {_NOT_SWEPT[prefix]}")
    if name not in PARAMETERS:
        hint = ""
        if f"{name}[0]" in PARAMETERS:
            hint = f"; sweep one component, {name}[0] or {name}[1]"
        raise ValueError(f"unknown parameter {name!r}{hint} (known: {', '.join(PARAMETERS)})")
    return table, key, None if index is None else int(index)


@dataclass(frozen=True)
class Axis:
    """One grid axis: explicit ``values``, or ``num`` points from ``start`` to ``stop``
    (both included), evenly spaced or, with ``log=True``, geometrically spaced."""

    name: str
    values: tuple[float, ...] | None = None
    start: float | None = None
    stop: float | None = None
    num: int | None = None
    log: bool = False

    def __post_init__(self) -> None:
        parse_parameter(self.name)
        where = f"axis {self.name}"
        if self.values is not None:
            if any(v is not None for v in (self.start, self.stop, self.num)) or self.log:
                raise ValueError(f"{where}: give values, or start, stop, num; not both")
            if isinstance(self.values, str | bytes) or not isinstance(self.values, Sequence):
                raise TypeError(f"{where}: values must be a list of numbers")
            values = tuple(check.real(f"{where} values[{i}]", v) for i, v in enumerate(self.values))
            if not values:
                raise ValueError(f"{where}: values is empty (the grid would have no point)")
            if len(set(values)) != len(values):
                raise ValueError(f"{where}: values must be distinct")
            object.__setattr__(self, "values", values)
            return
        if self.start is None or self.stop is None or self.num is None:
            raise ValueError(f"{where}: give values, or all of start, stop, num")
        object.__setattr__(self, "start", check.real(f"{where} start", self.start))
        object.__setattr__(self, "stop", check.real(f"{where} stop", self.stop))
        num = self.num
        if isinstance(num, bool) or not isinstance(num, int | np.integer):
            raise TypeError(f"{where}: num must be an integer, got {num!r}")
        if num < 1:
            raise ValueError(f"{where}: num must be >= 1, got {num} (the grid would be empty)")
        if num > MAX_POINTS:
            raise ValueError(f"{where}: num = {num} exceeds {MAX_POINTS} points")
        object.__setattr__(self, "num", int(num))
        if num > 1 and self.start == self.stop:
            raise ValueError(f"{where}: start = stop with num > 1 repeats one value")
        if not isinstance(self.log, bool):
            raise TypeError(f"{where}: log must be true or false")
        if self.log and (self.start <= 0 or self.stop <= 0):
            raise ValueError(f"{where}: a log axis needs start, stop > 0")
        if num > 1 and not self._distinct():
            raise ValueError(f"{where}: the {num} points are not distinct in floating point")

    def _distinct(self) -> bool:
        """Whether the ``num`` points are distinct in floating point, from their spacing
        (without computing them): it must exceed four rounding units (``math.ulp``, which
        counts subnormal numbers right) of the largest."""
        start, stop, steps = self.start, self.stop, self.num - 1
        if self.log:  # computed as powers: the logarithms' rounding counts too
            ratio = abs(math.log(stop / start)) / steps  # relative spacing of the points
            low = min(start, stop)
            return (ratio > 4 * EPS * (1.0 + abs(math.log(start)) + abs(math.log(stop)))
                    and low * math.expm1(ratio) > 4 * math.ulp(low))  # fmt: skip
        spacing = abs(stop / steps - start / steps)
        return spacing > 4 * math.ulp(max(abs(start), abs(stop)))

    def __len__(self) -> int:
        return len(self.values) if self.values is not None else self.num

    def array(self) -> np.ndarray:
        """The axis values (computed once per process)."""
        return _axis_values(self)

    def to_dict(self) -> dict:
        if self.values is not None:
            return {"values": list(self.values)}
        return {"start": self.start, "stop": self.stop, "num": self.num, "log": self.log}


@functools.lru_cache(maxsize=64)
def _axis_values(axis: Axis) -> np.ndarray:
    if axis.values is not None:
        out = np.array(axis.values, dtype=float)
    elif axis.log:
        out = np.geomspace(axis.start, axis.stop, axis.num)
    else:
        out = np.linspace(axis.start, axis.stop, axis.num)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Sample:
    """``count`` points drawn uniformly from the box ``ranges = ((name, low, high), ...)``.

    Point ``i`` uses the draws ``i P .. i P + P - 1`` of ``numpy.random.PCG64(seed)`` (``P``
    parameters), so every chunk is reproducible on its own, whatever the chunk size.
    """

    count: int
    ranges: tuple[tuple[str, float, float], ...]
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("count", "seed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise TypeError(f"sample {name} must be an integer, got {value!r}")
        if self.count < 1:
            raise ValueError(f"sample count must be >= 1, got {self.count} (no point)")
        if self.count > MAX_POINTS:
            raise ValueError(f"sample count {self.count} exceeds {MAX_POINTS} points")
        if self.seed < 0:
            raise ValueError(f"sample seed must be >= 0, got {self.seed}")
        if not self.ranges:
            raise ValueError("a sample needs at least one parameter range")
        ranges = []
        for item in self.ranges:
            try:
                name, low, high = item
            except (TypeError, ValueError):
                raise TypeError(f"a sample range is (name, low, high), got {item!r}") from None
            parse_parameter(name)
            low, high = check.real(f"{name} low", low), check.real(f"{name} high", high)
            if not low < high:
                raise ValueError(f"sample range of {name} needs low < high, got [{low}, {high}]")
            ranges.append((name, low, high))
        object.__setattr__(self, "ranges", tuple(ranges))

    def draw(self, start: int, stop: int) -> np.ndarray:
        """The parameter values of points ``start .. stop - 1``, shape ``(n, P)``."""
        bits = np.random.PCG64(self.seed)
        bits.advance(start * len(self.ranges))
        u = np.random.Generator(bits).random((stop - start, len(self.ranges)))
        low = np.array([r[1] for r in self.ranges])
        high = np.array([r[2] for r in self.ranges])
        return low + (high - low) * u


def check_budget(
    points: int, seconds: float, max_points: int, option: str = "max_points",
    what: str = "the sweep",
) -> None:  # fmt: skip
    """Refuse (:class:`~hydrosleigh.integrate.WorkBudgetError`) work of more than
    ``max_points`` points, with the estimate ``seconds`` (see :meth:`SweepSpec.seconds`) and
    the ``option`` that allows more; before any work or memory is spent on the points."""
    from hydrosleigh.integrate.budget import WorkBudgetError

    max_points = check.count(option, max_points)
    if points > max_points:
        raise WorkBudgetError(
            f"{what} has {points} points, about {seconds:.3g} s on one core: more than "
            f"{option}={max_points}; raise {option}"
        )


def default_chunk(quantities: Sequence[str]) -> int:
    """Points per chunk: about a second of work per chunk on one core."""
    return 2**16 // max(_COST[QUANTITIES[q].group] for q in quantities)


@dataclass(frozen=True)
class SweepSpec:
    """A sweep: ``base`` (a run-configuration document, the TOML tables as a dict), the
    ``quantities`` to compute, and either a ``grid`` of axes or a random ``sample``.

    ``chunk`` (points per chunk) defaults to :func:`default_chunk`, or where the shape is
    swept to about a second of the designs' flow solves. Validated structurally
    here; :func:`hydrosleigh.sweep.points.preflight` checks the values against the model.
    """

    base: Mapping
    quantities: tuple[str, ...]
    grid: tuple[Axis, ...] = ()
    sample: Sample | None = None
    chunk: int | None = None
    _hash: str = field(default="", init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.base, Mapping):
            raise TypeError("base must be a run-configuration document (a dict of tables)")
        quantities = self.quantities
        if isinstance(quantities, str) or not isinstance(quantities, Sequence):
            raise TypeError("quantities must be a list of names")
        if not quantities:
            raise ValueError(f"quantities is empty (known: {', '.join(QUANTITIES)})")
        for q in quantities:
            if q not in QUANTITIES:
                raise ValueError(f"unknown quantity {q!r} (known: {', '.join(QUANTITIES)})")
        if len(set(quantities)) != len(quantities):
            raise ValueError("quantities must be distinct")
        object.__setattr__(self, "quantities", tuple(quantities))
        object.__setattr__(self, "grid", tuple(self.grid))
        if bool(self.grid) == (self.sample is not None):
            raise ValueError("give exactly one of a grid (axes) or a random sample")
        names = self.parameters
        if len(set(names)) != len(names):
            raise ValueError(f"a parameter is swept twice: {', '.join(names)}")
        initial = {n for n in names if n.startswith("initial.")}
        if "initial.energy_fraction" in initial and initial & {"initial.omega", "initial.v1"}:
            raise ValueError(
                "initial.energy_fraction sets the state's energy: do not sweep initial.omega "
                "or initial.v1 with it (sweep initial.angle for the direction)"
            )
        if "initial.angle" in initial and initial & {"initial.omega", "initial.v1"}:
            raise ValueError("initial.angle sets the direction of (omega, v1): do not sweep "
                             "initial.omega or initial.v1 with it")  # fmt: skip
        if self.size > MAX_POINTS:
            raise ValueError(f"the sweep has {self.size} points, more than {MAX_POINTS}")
        chunk = self.chunk
        if chunk is None:
            chunk = default_chunk(self.quantities)
            if self.design_seconds == SECONDS_PER_SHAPE:  # a second of their flow solves
                chunk = min(chunk, max(1, round(self.size / (self.designs * SECONDS_PER_SHAPE))))
        if isinstance(chunk, bool) or not isinstance(chunk, int | np.integer):
            raise TypeError(f"chunk must be an integer number of points, got {chunk!r}")
        if chunk < 1:
            raise ValueError(f"chunk must be >= 1 point, got {chunk}")
        object.__setattr__(self, "chunk", int(min(chunk, self.size)))
        text = json.dumps(self.to_dict(), sort_keys=True, allow_nan=False)
        object.__setattr__(self, "_hash", hashlib.sha256(text.encode()).hexdigest())

    # ---- shape of the work ------------------------------------------------------------
    @property
    def parameters(self) -> tuple[str, ...]:
        """Names of the swept parameters, in order."""
        if self.sample is not None:
            return tuple(r[0] for r in self.sample.ranges)
        return tuple(a.name for a in self.grid)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape, or ``(count,)`` for a sample."""
        if self.sample is not None:
            return (self.sample.count,)
        return tuple(len(a) for a in self.grid)

    @property
    def size(self) -> int:
        """Number of points."""
        return math.prod(self.shape)

    @property
    def designs(self) -> int:
        """Number of distinct designs (configurations) the points need, at most."""
        if self.sample is not None:
            swept = any(not p.startswith("initial.") for p in self.parameters)
            return self.sample.count if swept else 1
        return math.prod(len(a) for a in self.grid if not a.name.startswith("initial."))

    @property
    def design_seconds(self) -> float:
        """About the time to build one design: :data:`SECONDS_PER_SHAPE` when the shape is
        swept, else :data:`SECONDS_PER_DESIGN`."""
        shaped = any(p in SHAPE_PARAMETERS for p in self.parameters)
        return SECONDS_PER_SHAPE if shaped else SECONDS_PER_DESIGN

    def seconds(self) -> float:
        """About how long the sweep takes on one core (an estimate from the cost of its
        quantities' group and of its designs, to within a factor of a few)."""
        per_point = _COST[self.group_cost()] / 2**16
        return self.size * per_point + self.designs * self.design_seconds

    @property
    def n_chunks(self) -> int:
        return -(-self.size // self.chunk)

    def chunk_bounds(self, index: int) -> tuple[int, int]:
        """Points ``start .. stop - 1`` of chunk ``index``."""
        if not 0 <= index < self.n_chunks:
            raise IndexError(f"chunk {index} out of range 0 .. {self.n_chunks - 1}")
        start = index * self.chunk
        return start, min(start + self.chunk, self.size)

    def values(self, start: int, stop: int) -> dict[str, np.ndarray]:
        """Parameter values of the points ``start .. stop - 1``."""
        if self.sample is not None:
            drawn = self.sample.draw(start, stop)
            return {name: drawn[:, j] for j, name in enumerate(self.parameters)}
        idx = np.unravel_index(np.arange(start, stop), self.shape)
        return {a.name: a.array()[i] for a, i in zip(self.grid, idx, strict=True)}

    @property
    def outputs(self) -> dict[str, Quantity]:
        """The variables written at every point: the quantities, then ``status``."""
        return {**{q: QUANTITIES[q] for q in self.quantities}, "status": STATUS}

    def group_cost(self) -> str:
        """The costliest evaluator group the quantities need."""
        return max((QUANTITIES[q].group for q in self.quantities), key=GROUPS.index)

    # ---- identity ---------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Plain data that defines the sweep (the digest hashes it)."""
        from hydrosleigh import __version__

        out = {
            "format": FORMAT_VERSION,
            "hydrosleigh": __version__,
            "base": _plain(self.base),
            "quantities": list(self.quantities),
            "chunk": self.chunk,
        }
        if self.sample is not None:
            out["sample"] = {
                "count": int(self.sample.count), "seed": int(self.sample.seed),
                "ranges": [list(r) for r in self.sample.ranges],
            }  # fmt: skip
        else:
            out["grid"] = [{"name": a.name, **a.to_dict()} for a in self.grid]
        return out

    @property
    def digest(self) -> str:
        """SHA-256 of :meth:`to_dict`: two specs with one digest compute the same numbers."""
        return self._hash


def _plain(doc):
    """A TOML document as JSON data (tables, lists, numbers, strings, booleans)."""
    if isinstance(doc, Mapping):
        return {str(k): _plain(v) for k, v in doc.items()}
    if isinstance(doc, list | tuple):
        return [_plain(v) for v in doc]
    if isinstance(doc, float) and not math.isfinite(doc):
        raise ValueError(f"the base configuration holds a non-finite number {doc}")
    if isinstance(doc, np.generic):
        return doc.item()
    if doc is None or isinstance(doc, bool | int | float | str):
        return doc
    raise TypeError(f"the base configuration holds a {type(doc).__name__}: {doc!r}")
