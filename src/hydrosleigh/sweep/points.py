"""From parameter values to sleighs and initial states, and one chunk of work.

A point's *design* is the values of its non-``initial`` parameters: they are written into
the base document, which :mod:`hydrosleigh.io.config` validates and turns into a sleigh
(once per design and chunk). The ``initial`` parameters give the state: ``omega, v1``
directly, or the energy ``initial.energy_fraction * h0`` along the direction
``initial.angle`` (each defaults to the base state's energy or direction).
"""

from __future__ import annotations

import copy
import itertools
import json
import math

import numpy as np

from hydrosleigh.analysis import state_energy
from hydrosleigh.dynamics.reduced import energy
from hydrosleigh.io.config import Config, ConfigError
from hydrosleigh.io.config import load_config_document as config_from_document
from hydrosleigh.shapes import Naca4
from hydrosleigh.sweep.quantities import QUANTITIES, evaluate
from hydrosleigh.sweep.spec import (
    PARAMETERS,
    SECONDS_PER_DESIGN,
    SHAPE_PARAMETERS,
    SweepSpec,
    parse_parameter,
)

__all__ = [
    "PREFLIGHT_DESIGNS",
    "SweepPointError",
    "compute_chunk",
    "design_config",
    "design_of",
    "preflight",
]

PREFLIGHT_DESIGNS = 4096
""":func:`preflight` builds every design of a grid with at most this many designs."""


class SweepPointError(RuntimeError):
    """A point of the sweep could not be computed; the message names the point."""


def _with(base, overrides: dict[str, float]) -> dict:
    """A copy of ``base`` with ``overrides`` (``table.key[i] -> value``) written in."""
    doc = copy.deepcopy(dict(base))
    for name, value in overrides.items():
        table, key, index = parse_parameter(name)
        if table == "initial":
            continue
        tab = doc.setdefault(table, {})
        if not isinstance(tab, dict):
            raise ConfigError(f"[{table}] must be a table, got {type(tab).__name__}")
        if index is None:
            tab[key] = _digits(value) if name == "body.digits" else float(value)
            continue
        pair = tab.get(key)
        if not isinstance(pair, list | tuple) or len(pair) != 2:
            raise ConfigError(f"{name} needs [{table}] {key} = [x, y] in the base configuration")
        pair = list(pair)
        pair[index] = float(value)
        tab[key] = pair
    return doc


def _digits(value) -> str:
    """A NACA code given as a number (``12`` is ``"0012"``) as its four digits."""
    code = float(value)
    if not (code.is_integer() and 0 <= code <= 9999):
        raise ConfigError(f"body.digits must be an integer from 0 to 9999 (a NACA code, 12 is "
                          f"0012), got {value!r}")  # fmt: skip
    return f"{int(code):04d}"


def design_config(base, overrides: dict[str, float]) -> Config:
    """The validated configuration of one design (``initial`` overrides are ignored).

    Raises
    ------
    ConfigError
        If the model refuses the design, also when building it overflows.
    """
    try:
        with np.errstate(over="raise", invalid="raise"):
            return config_from_document(_with(base, overrides))
    except FloatingPointError as exc:
        raise ConfigError(f"the design overflows floating point ({exc})") from None


def initial_velocities(config: Config, values: dict[str, np.ndarray], n: int):
    """``(omega, v1)`` arrays of ``n`` points of one design (NaN where undefined).

    With ``initial.energy_fraction`` or ``initial.angle``, the state is the direction
    ``(cos angle, sin angle)`` (default: the base state's ``(omega, v1)``) scaled to the
    energy ``fraction * h0`` (default: the base state's energy), as in
    :func:`~hydrosleigh.analysis.state_at_energy`; undefined if ``h0 = inf``.
    """
    sleigh, base = config.sleigh, config.initial
    fraction, angle = values.get("initial.energy_fraction"), values.get("initial.angle")
    if fraction is None and angle is None:
        omega = values.get("initial.omega", np.full(n, base.omega))
        v1 = values.get("initial.v1", np.full(n, base.v1))
        return np.asarray(omega, dtype=float), np.asarray(v1, dtype=float)
    if angle is None:
        d_omega, d_v1 = np.full(n, base.omega), np.full(n, base.v1)
    else:
        d_omega, d_v1 = np.cos(angle), np.sin(angle)
    if fraction is None:
        h = np.full(n, state_energy(sleigh, base.omega, base.v1))
    elif math.isinf(sleigh.h0):
        return np.full(n, np.nan), np.full(n, np.nan)
    else:
        h = np.asarray(fraction, dtype=float) * sleigh.h0
    scale = np.sqrt(h / energy(d_omega, d_v1, sleigh.J, sleigh.M, sleigh.L2))
    return scale * d_omega, scale * d_v1


def _describe(values: dict[str, np.ndarray], i: int, start: int) -> str:
    where = ", ".join(f"{k}={float(v[i])!r}" for k, v in values.items())
    return f"sweep point {start + i} ({where})"


def compute_chunk(spec: SweepSpec, index: int) -> dict[str, np.ndarray]:
    """Every quantity of chunk ``index``, its ``status`` (and, for a sample, the parameter
    values). A point the analysis refuses (a ``ValueError``, e.g. a quadrature budget) gets
    status 2 and fill values; the other points of its design are computed one by one.

    Raises
    ------
    SweepPointError
        If a design is not a valid configuration; the message names the point and its
        parameters.
    """
    start, stop = spec.chunk_bounds(index)
    n = stop - start
    values = spec.values(start, stop)
    design = [p for p in spec.parameters if not p.startswith("initial.")]
    out = {name: np.full(n, q.fill, q.dtype) for name, q in spec.outputs.items()}
    out["status"][:] = 0
    if design:
        keys = np.column_stack([values[p] for p in design])
        _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        groups = [np.flatnonzero(inverse.ravel() == g) for g in range(len(first))]
    else:
        groups = [np.arange(n)]
    for rows in groups:
        i0 = int(rows[0])
        point = {k: v[rows] for k, v in values.items()}
        try:
            config = design_config(spec.base, {p: values[p][i0] for p in design})
        except ValueError as exc:
            raise SweepPointError(f"{_describe(values, i0, start)}: {exc}") from None
        omega, v1 = initial_velocities(config, point, len(rows))
        out["status"][rows[np.isnan(omega)]] = 1
        gait = (config.actuation, config.drag)
        try:
            result = evaluate(config.sleigh, omega, v1, spec.quantities, gait)
        except (ValueError, ArithmeticError):  # find the points the analysis refuses
            result = {q: out[q][rows].copy() for q in spec.quantities}
            for k in range(len(rows)):
                try:
                    one = evaluate(config.sleigh, omega[k : k + 1], v1[k : k + 1],
                                   spec.quantities, gait)  # fmt: skip
                except (ValueError, ArithmeticError):
                    out["status"][rows[k]] = 2
                    continue
                for q, arr in one.items():
                    result[q][k] = arr[0]
        for q, arr in result.items():
            out[q][rows] = arr
    if spec.sample is not None:
        out.update({p: np.asarray(values[p], dtype=float) for p in spec.parameters})
    return out


def design_of(dataset) -> Config:
    """The configuration of a sweep's dataset, or of a slice of it with one design.

    The base configuration is read from the ``sweep_spec`` attribute, and the design
    parameters that are scalar coordinates (e.g. after ``ds.sel({"fin.angle": 0.4})``) are
    written into it; a design parameter that is still a dimension is refused.
    """
    try:
        base = json.loads(dataset.attrs["sweep_spec"])["base"]
    except (KeyError, TypeError, ValueError):
        raise ValueError("the dataset has no sweep_spec attribute: it is not a sweep") from None
    overrides = {}
    for name, coord in dataset.coords.items():
        if name.startswith("initial.") or name not in PARAMETERS:
            continue
        if coord.ndim:
            raise ValueError(f"the dataset holds several designs along {name}: select one")
        overrides[name] = float(coord)
    return design_config(base, overrides)


def preflight(spec: SweepSpec) -> Config:
    """Check the values against the model before any work; return the base configuration.

    Builds the base configuration, then each axis value (or sample bound) alone (of a NACA
    code, its section only), then every design of a grid of designs that take at most
    :data:`PREFLIGHT_DESIGNS` cheap ones' time (a new shape, a flow solve, counts as 100).
    An energy fraction needs a direction: ``initial.angle``, or a base state other than
    ``omega = v1 = 0``.

    Raises
    ------
    ValueError
        Naming the parameter, its value and the rule it broke.
    """
    try:
        base = config_from_document(dict(spec.base))
    except ConfigError as exc:
        raise ValueError(f"base configuration: {exc}") from None
    names = spec.parameters
    if (
        "initial.energy_fraction" in names
        and "initial.angle" not in names
        and base.initial.omega == 0.0
        and base.initial.v1 == 0.0
    ):
        raise ValueError(
            "initial.energy_fraction needs a direction: sweep initial.angle, or give the base "
            "[initial] a non-zero omega or v1"
        )
    if spec.sample is not None:
        choices = {r[0]: (r[1], r[2]) for r in spec.sample.ranges}
    else:
        choices = {a.name: tuple(a.array()) for a in spec.grid}
    swim = [q for q in spec.quantities if QUANTITIES[q].group == "swim"]
    gait = base.actuation
    if swim and (gait is None or gait.law not in ("sine", "square") or gait.moving_mass):
        raise ValueError(f"{swim[0]} needs a base [actuation] with a periodic law 'sine' or "
                         "'square' (no moving mass)")  # fmt: skip
    if "initial.energy_fraction" in choices and min(choices["initial.energy_fraction"]) < 0:
        raise ValueError("initial.energy_fraction must be >= 0 (an energy), got a negative value")
    design = {k: v for k, v in choices.items() if not k.startswith("initial.")}
    for name, options in design.items():
        for value in options:
            (_check_shape if name in SHAPE_PARAMETERS else _check_design)(spec, {name: value})
    count = math.prod(len(v) for v in design.values())
    # one axis of cheap designs: they were built above; new shapes: a flow solve each
    wanted = len(design) > 1 or any(name in SHAPE_PARAMETERS for name in design)
    if (spec.sample is None and wanted
            and count * spec.design_seconds <= PREFLIGHT_DESIGNS * SECONDS_PER_DESIGN):  # fmt: skip
        for combo in itertools.product(*design.values()):
            _check_design(spec, dict(zip(design, combo, strict=True)))
    return base


def _check_shape(spec: SweepSpec, overrides: dict[str, float]) -> None:
    """A design of a new NACA section: its code and its section only (its flow solve is the
    work of the sweep)."""
    try:
        body = _with(spec.base, overrides).get("body")
        if not isinstance(body, dict) or body.get("shape") != "naca":
            return _check_design(spec, overrides)  # refused there, by name
        Naca4(body["digits"], body.get("chord", 1.0))
    except (TypeError, ValueError) as exc:
        where = ", ".join(f"{k} = {float(v)!r}" for k, v in overrides.items())
        raise ValueError(f"{where}: {exc}") from None
    return None


def _check_design(spec: SweepSpec, overrides: dict[str, float]) -> None:
    try:
        design_config(spec.base, overrides)
    except ConfigError as exc:
        where = ", ".join(f"{k} = {float(v)!r}" for k, v in overrides.items())
        raise ValueError(f"{where}: {exc}") from None
