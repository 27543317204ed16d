"""Run configurations in TOML: a sleigh, an initial state and the run's settings.

A file gives the sleigh either by its tensor (``[sleigh]``) or as a body of any shape with a
fin in a fluid (``[body]``, ``[fin]``, ``[fluid]``, built by :meth:`Sleigh.from_body`), then
``[initial]`` and optionally ``[run]``. Every refusal is a :class:`ConfigError` whose message
names the table and key, e.g. ``"[run] t_final must be > 0, got -1.0"``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import platform
import tomllib
from collections import OrderedDict
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
import scipy

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.actuation import Actuation, Drag, MovingMass, read_samples
from hydrosleigh.dynamics.shedding import Shedding, shed
from hydrosleigh.dynamics.vortices import PointVortices
from hydrosleigh.flow import ConvergenceError, PotentialFlow
from hydrosleigh.integrate import (
    DEFAULT_MAX_SAMPLES,
    DEFAULT_MAX_STEPS,
    State,
    Trajectory,
    WorkBudgetError,
    simulate,
)
from hydrosleigh.model import Body, Sleigh
from hydrosleigh.shapes import (
    Ellipse,
    FourierCurve,
    JoukowskiFoil,
    KarmanTrefftzFoil,
    Naca4,
    Outline,
    Polygon,
    Shape,
)

__all__ = [
    "EXAMPLE",
    "SHAPES",
    "Config",
    "ConfigError",
    "RunSettings",
    "load_config",
    "load_config_document",
    "load_config_text",
    "read_points",
    "run_summary",
    "vortex_columns",
]

EXAMPLE = """\
# hydrosleigh run configuration: the sleigh by its tensor in the fin frame.
[sleigh]
J = 2.5
M = 1.2
L1 = 0.4
L2 = 0.2
Z = -0.6
N = 3.0
rho = 1.0
alpha = -0.9

[initial]
omega = 0.0
v1 = 0.8
theta = 0.0
x = 0.0
y = 0.0

[run]
t_final = 50.0
samples = 2001
rtol = 1e-12
atol = 1e-14
"""
"""The example configuration that ``hydrosleigh simulate --example`` runs."""


MAX_CONFIG_BYTES = 1 << 20
"""The largest configuration file read (1 MiB): a run configuration is a few hundred bytes."""


class ConfigError(ValueError):
    """A configuration that breaks a rule; the message names the table and key."""


@dataclass(frozen=True)
class RunSettings:
    """How long to integrate, how many samples to keep and the solver's tolerances.

    ``t_final, rtol, atol > 0`` and finite, ``samples`` an integer ``>= 2``; a bad value
    raises a ``ValueError`` or ``TypeError`` naming it.
    """

    t_final: float = 50.0
    samples: int = 2001
    rtol: float = 1e-12
    atol: float = 1e-14

    def __post_init__(self) -> None:
        for name in ("t_final", "rtol", "atol"):
            object.__setattr__(self, name, check.positive(name, getattr(self, name)))
        object.__setattr__(self, "samples", check.count("samples", self.samples, minimum=2))


@dataclass(frozen=True)
class Config:
    """A validated run configuration (see :func:`load_config`)."""

    sleigh: Sleigh
    initial: State
    run: RunSettings = RunSettings()
    body: Body | None = None
    flow: PotentialFlow | None = None
    notes: tuple[str, ...] = ()
    actuation: Actuation | None = None
    drag: Drag | None = None
    vortices: PointVortices | None = None
    fin: bool = True
    shedding: dict[str, float] | None = None

    def __post_init__(self) -> None:
        for name, kind in (("sleigh", Sleigh), ("initial", State), ("run", RunSettings)):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(
                    f"{name} must be a {kind.__name__}, got {type(getattr(self, name)).__name__}"
                )
        if self.body is not None and not isinstance(self.body, Body):
            raise TypeError(f"body must be a Body or None, got {type(self.body).__name__}")

    def simulate(
        self,
        system: str = "reduced",
        method: str = "DOP853",
        *,
        max_steps: int = DEFAULT_MAX_STEPS,
        max_samples: int = DEFAULT_MAX_SAMPLES,
        progress: Callable[[float], None] | None = None,
    ) -> Trajectory:
        """Integrate over ``[0, t_final]``, sampled at ``samples`` evenly spaced times.

        ``max_steps``, ``max_samples`` and ``progress`` are those of
        :func:`~hydrosleigh.integrate.simulate`; ``samples`` above ``max_samples`` is
        refused before any memory is taken. With ``[[vortex]]`` entries, ``[shedding]`` or
        ``[fin] constraint = false`` the configuration sets the system: ``"constrained"`` with
        the fin, ``"chaplygin-lamb"`` without (the default ``"reduced"`` gives way to it);
        with ``[shedding]`` the run is :meth:`shed`'s, merged by
        :meth:`~hydrosleigh.dynamics.shedding.Shedding.trajectory`.
        """
        if self.shedding is not None:
            return self.shed(system, method, max_steps=max_steps,
                             max_samples=max_samples).trajectory()  # fmt: skip
        system, r = self._system(system), self._checked_run(max_samples)
        return simulate(
            self.sleigh,
            self.initial,
            (0.0, r.t_final),
            system=system,
            method=method,
            t_eval=np.linspace(0.0, r.t_final, r.samples),
            rtol=r.rtol,
            atol=r.atol,
            max_steps=max_steps,
            max_samples=max_samples,
            progress=progress,
            actuation=self.actuation,
            drag=self.drag,
            vortices=self.vortices,
        )

    def shed(self, system: str = "reduced", method: str = "DOP853", *,
             max_steps: int = DEFAULT_MAX_STEPS,
             max_samples: int = DEFAULT_MAX_SAMPLES) -> Shedding:  # fmt: skip
        """The ``[shedding]`` run (:func:`~hydrosleigh.dynamics.shedding.shed`) over
        ``[0, t_final]``: ``[shedding] interval`` and ``offset``, the ``[[vortex]]`` entries
        (or none) at the start, each interval sampled at the spacing of ``[run] samples``
        (at least its two ends); ``max_steps`` is each segment's budget."""
        if self.shedding is None:
            raise ConfigError("shed needs a [shedding] table")
        system, r = self._system(system), self._checked_run(max_samples)
        interval = self.shedding["interval"]
        per = max(2, round((r.samples - 1) * min(interval, r.t_final) / r.t_final) + 1)
        vortices = self.vortices or PointVortices.around(self.body, np.empty((0, 2)), [])
        return shed(self.sleigh, self.initial, (0.0, r.t_final), vortices, system=system,
                    samples=per, method=method, rtol=r.rtol, atol=r.atol, max_steps=max_steps,
                    max_samples=max_samples, **self.shedding)  # fmt: skip

    def _system(self, system: str) -> str:
        """``system``, or the one that ``[[vortex]]``, ``[shedding]`` or ``[fin] constraint =
        false`` implies (refused if it is another than ``"reduced"``)."""
        if self.vortices is None and self.shedding is None and self.fin:
            return system
        implied = "constrained" if self.fin else "chaplygin-lamb"
        if system not in ("reduced", implied):
            why = "[fin] constraint = false" if not self.fin else (
                "[[vortex]]" if self.shedding is None else "[shedding]")  # fmt: skip
            raise ConfigError(f"{why} runs the {implied} system, not {system!r}")
        return implied

    def _checked_run(self, max_samples: int) -> RunSettings:
        """``[run]``, its ``samples`` refused above ``max_samples``."""
        max_samples = check.count("max_samples", max_samples, minimum=1)
        if self.run.samples > max_samples:
            raise WorkBudgetError(
                f"[run] samples={self.run.samples} is more than max_samples={max_samples}; "
                "raise max_samples (--max-samples)"
            )
        return self.run

    def to_dict(self) -> dict[str, Any]:
        """Plain data: the sleigh's parameters, the initial state, the run and the body."""
        s = self.sleigh
        body = None
        if self.body is not None:
            b = self.body
            shape = {
                f.name: getattr(b.shape, f.name) for f in dataclasses.fields(b.shape) if f.init
            }
            body = {
                "shape": type(b.shape).__name__,
                "parameters": shape,
                "mass": b.mass,
                "inertia": b.inertia,
                "centre_of_mass": b.centre_of_mass,
                "contact": b.contact,
                "angle": b.angle,
            }
            if self.flow is not None:
                body["flow"] = {"nodes": self.flow.nodes, "error_estimate": self.flow.error}
        return {
            "sleigh": {f.name: getattr(s, f.name) for f in dataclasses.fields(s) if f.init},
            "initial": dataclasses.asdict(self.initial),
            "run": dataclasses.asdict(self.run),
            "body": body,
            "fin_constraint": self.fin,
            "vortices": None if self.vortices is None else [
                {"position": p.tolist(), "strength": float(g)}
                for p, g in zip(self.vortices.positions, self.vortices.strengths, strict=True)],
            "shedding": self.shedding,
            "notes": list(self.notes),
            **{name: _plain(getattr(self, name)) for name in ("actuation", "drag")
               if getattr(self, name) is not None},
        }  # fmt: skip


def _plain(terms) -> dict[str, Any]:
    """The init fields of an :class:`Actuation`, :class:`Drag` or :class:`MovingMass` as
    plain data."""
    out = {}
    for f in dataclasses.fields(terms):
        value = getattr(terms, f.name)
        if f.init and value is not None:
            if isinstance(value, np.ndarray):
                value = value.tolist()
            elif dataclasses.is_dataclass(value):
                value = _plain(value)
            out[f.name] = getattr(value, "__name__", repr(value)) if callable(value) else value
    return out


def _text(name: str, value) -> str:
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {type(value).__name__} {value!r}")
    return value


def _rows(name: str, value) -> list:
    """Rows of real numbers (a string or a boolean among them is refused, not converted)."""
    if not isinstance(value, list) or not all(isinstance(v, list) for v in value):
        raise TypeError(f"{name} must be a list of rows [[...], ...], got {value!r}")
    return [[check.real(f"{name}[{i}][{j}]", v) for j, v in enumerate(row)]
            for i, row in enumerate(value)]  # fmt: skip


def _flag(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be true or false, got {value!r}")
    return value


def _kappa(name: str, value) -> float | str:
    if value == "kutta":
        return value
    if isinstance(value, str):
        raise ValueError(f'{name} must be a number or "kutta", got {value!r}')
    return check.real(name, value)


MAX_POINTS = 20_000
"""The most points a measured outline (``[body] file``) may have: its checks and the flow
solver's polygon of it grow with the points (``4 n`` of them), and so do the solver's nodes
(about five a point: 5000 for 1000 points, on the fast multipole path beyond 3072)."""

MAX_POINTS_BYTES = 100 * MAX_POINTS
"""The largest points file read: 100 bytes a row (two numbers of 17 digits, comments)."""


def read_points(path: str | PathLike[str]) -> np.ndarray:
    """The points of a measured outline: a CSV file of columns ``x, y`` (an optional header
    line, comma-separated, ``#`` comments), as complex numbers; at most :data:`MAX_POINTS`
    rows and :data:`MAX_POINTS_BYTES` bytes, refused from the file's size before it is
    read, and only a regular file (a FIFO or a device could never end)."""
    try:
        check.regular_file("[body] file", path, MAX_POINTS_BYTES)
        with open(path, encoding="utf-8") as f:
            rows = [line.strip() for line in f if line.strip() and not line.startswith("#")]
    except UnicodeDecodeError as exc:
        raise ConfigError(f"[body] file {path}: not UTF-8 text ({exc.reason})") from None
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    if rows and not rows[0][0].isdigit() and rows[0][0] not in "+-.":
        rows = rows[1:]  # a header line such as "x,y"
    if len(rows) > MAX_POINTS:
        raise ConfigError(f"[body] file {path}: {len(rows)} points, more than {MAX_POINTS}; "
                          "thin the outline out")  # fmt: skip
    points = []
    for number, line in enumerate(rows, 1):
        cells = [c.strip() for c in line.split(",")]
        try:
            x, y = (float(c) for c in cells)
        except ValueError:
            raise ConfigError(
                f"[body] file {path}: row {number} must be two numbers x, y, got {line!r}"
            ) from None
        points.append(complex(x, y))
    return np.array(points, dtype=complex)


# shape name -> (its keys in [body], the constructor from the checked values and the folder
# of the configuration file)
_Shape = tuple[dict, Callable[[dict, Path | None], Shape]]
SHAPES: dict[str, _Shape] = {
    "ellipse": (
        {"A": (check.positive, True), "B": (check.positive, True)},
        lambda t, _: Ellipse(t["A"], t["B"]),
    ),
    "polygon": ({"vertices": (_rows, True)}, lambda t, _: Polygon(t["vertices"])),
    "points": ({"file": (_text, True)}, lambda t, base: Outline(read_points(
        Path(t["file"]) if base is None else base / t["file"]))),
    "fourier": ({"modes": (_rows, True)}, lambda t, _: FourierCurve(t["modes"])),
    "joukowski": (
        {"centre": (check.point, True), "scale": (check.length, False)},
        lambda t, _: JoukowskiFoil(complex(*t["centre"]), t.get("scale", 1.0)),
    ),
    "karman-trefftz": (
        {"centre": (check.point, True), "scale": (check.length, False),
         "trailing_edge_angle": (check.real, True)},
        lambda t, _: KarmanTrefftzFoil(complex(*t["centre"]), t.get("scale", 1.0),
                                       t["trailing_edge_angle"]),
    ),
    "naca": (
        {"digits": (_text, True), "chord": (check.length, False)},
        lambda t, _: Naca4(t["digits"], t.get("chord", 1.0)),
    ),
}  # fmt: skip
"""The shapes of ``[body] shape``, with their keys: ``ellipse`` (``A, B``), ``polygon``
(``vertices = [[x, y], ...]``), ``points`` (``file``: a CSV of ``x, y`` relative to the
configuration file), ``fourier`` (``modes = [[k, re, im], ...]`` of
``z(t) = sum c_k exp(i k t)``), ``joukowski`` (``centre = [x, y]`` of the circle, ``scale``
lambda), ``karman-trefftz`` (the same and ``trailing_edge_angle`` in radians), ``naca``
(``digits = "2412"``, ``chord``)."""


# key -> (check, required) for each table.
_Schema = dict[str, tuple[Callable[[str, Any], Any], bool]]
_SLEIGH: _Schema = {
    **{k: (check.real, True) for k in ("J", "M", "L1", "L2", "Z", "alpha")},
    "rho": (check.positive, True),
    **{k: (check.real, False) for k in ("N", "beta", "kappa")},
}
_BODY: _Schema = {
    "shape": (_text, True),
    "density": (check.positive, False),
    "mass": (check.positive, False),
    "inertia": (check.positive, False),
    "centre_of_mass": (check.point, False),
    "nodes": (check.nodes, False),
    "tolerance": (check.tolerance, False),
    "max_nodes": (check.nodes, False),
}
_FIN: _Schema = {"contact": (check.point, True), "angle": (check.real, True),
                 "constraint": (_flag, False)}  # fmt: skip
_FLUID: _Schema = {"rho": (check.positive, True), "kappa": (_kappa, True)}
_INITIAL: _Schema = {
    **{k: (check.real, True) for k in ("omega", "v1")},
    **{k: (check.real, False) for k in ("theta", "x", "y", "v2")},
}
_RUN: _Schema = {
    "t_final": (check.positive, False),
    "samples": (lambda name, value: check.count(name, value, minimum=2), False),
    "rtol": (check.positive, False),
    "atol": (check.positive, False),
}
_ACTUATION: _Schema = {
    "law": (_text, False),
    "samples": (_text, False),
    "waypoints": (_rows, False),
    "mass_centre": (check.point, False),
    "mass_stroke": (check.point, False),
    **{k: (check.real, False) for k in ("mass", "mass_frequency", "mass_phase")},
    **{k: (check.real, False) for k in ("rotor_inertia", "amplitude", "frequency", "bias",
                                        "skew", "sharpness", "heading", "kp", "ki", "servo",
                                        "radius", "thrust")},
}  # fmt: skip
_DRAG: _Schema = {k: (check.real, False)
                  for k in ("c_omega", "c_v", "c_omega2", "c_v2", "c_rotor")}  # fmt: skip
_VORTEX: _Schema = {"position": (check.point, True), "strength": (check.real, True)}
_SHEDDING: _Schema = {"interval": (check.positive, True), "offset": (check.positive, False)}
_TABLES = {
    "sleigh": _SLEIGH,
    "body": _BODY,
    "fin": _FIN,
    "fluid": _FLUID,
    "initial": _INITIAL,
    "run": _RUN,
    "actuation": _ACTUATION,
    "drag": _DRAG,
    "vortex": _VORTEX,
    "shedding": _SHEDDING,
}


def _table(doc: dict, name: str, schema: _Schema | None = None,
           label: str | None = None) -> dict[str, Any]:  # fmt: skip
    """The checked values of table ``[name]`` (empty if the table is absent); messages name
    it ``label`` (``"[name]"`` by default)."""
    table = doc.get(name, {})
    label = f"[{name}]" if label is None else label
    if not isinstance(table, dict):
        raise ConfigError(f"{label} must be a table, got {type(table).__name__}")
    schema = _TABLES[name] if schema is None else schema
    for key in table:
        if key not in schema:
            raise ConfigError(f"unknown key {label} {key} (known keys: {', '.join(schema)})")
    for key, (_, required) in schema.items():
        if required and key not in table:
            raise ConfigError(f"missing key {label} {key}")
    out = {}
    for key, value in table.items():
        try:
            out[key] = schema[key][0](f"{label} {key}", value)
        except (TypeError, ValueError) as exc:
            raise ConfigError(str(exc)) from None
    return out


def _build(table: str, constructor: Callable, *args, **kwargs):
    """``constructor(*args, **kwargs)``, with its refusals reported against ``[table]``."""
    try:
        return constructor(*args, **kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"[{table}] {exc}") from None


def _body_schema(doc: dict) -> tuple[str, _Schema]:
    """The shape named in ``[body]`` and the keys that table takes with it."""
    table = doc.get("body")
    shape = table.get("shape") if isinstance(table, dict) else None
    if shape is None:
        raise ConfigError("missing key [body] shape")
    if not isinstance(shape, str) or shape not in SHAPES:
        raise ConfigError(f"[body] shape: unknown shape {shape!r}; the known shapes are "
                          f"{', '.join(SHAPES)}")  # fmt: skip
    return shape, {**_BODY, **SHAPES[shape][0]}


_SOLVED: OrderedDict[str, tuple[Shape, PotentialFlow | None]] = OrderedDict()
_SOLVED_MAX = 8


def _shape_and_flow(name: str, table: dict, base: Path | None, kutta: bool, solver: dict):
    """The shape of ``[body]`` and its solved flow (``None`` for an ellipse, unless the Kutta
    condition needs it). The last few are kept, keyed by the shape's keys (and a points
    file's size and time), so that configurations that differ only in the fin, the fluid or
    the mass (a sweep) solve the flow once."""
    keys = {k: table[k] for k in SHAPES[name][0] if k in table}
    if name == "points":
        path = Path(keys["file"]) if base is None else base / keys["file"]
        with contextlib.suppress(OSError):
            info = path.stat()
            keys["file"] = [str(path.absolute()), info.st_size, info.st_mtime_ns]
    key = json.dumps([name, keys, solver, kutta or name != "ellipse"], sort_keys=True)
    if key in _SOLVED:
        _SOLVED.move_to_end(key)
        return _SOLVED[key]
    try:
        shape = SHAPES[name][1](table, base)
        solved = not isinstance(shape, Ellipse) or kutta
        check.shape_scale(f"[body] {', '.join(SHAPES[name][0])}", shape, solved=solved)
    except (TypeError, ValueError) as exc:
        message, keys = str(exc), tuple(SHAPES[name][0])
        if not message.startswith(("[", *keys)):  # e.g. "Naca4: the shape has zero area"
            message = f"{', '.join(keys)}: {message}"
        raise ConfigError(message if message.startswith("[") else f"[body] {message}") from None
    flow = None
    if solved:
        try:
            flow = _build("body", PotentialFlow, shape, **solver)
        except ConvergenceError as exc:
            raise ConvergenceError(
                f"[body] {exc} (in the configuration: raise [body] tolerance, now "
                f"{solver['tol']:g}, or [body] max_nodes, or set [body] nodes)"
            ) from None
    _SOLVED[key] = (shape, flow)
    while len(_SOLVED) > _SOLVED_MAX:
        _SOLVED.popitem(last=False)
    return shape, flow


def _body_sleigh(doc: dict, initial: State, base: Path | None):
    """The body, its solved flow (``None`` for an ellipse) and the sleigh of a ``[body]``."""
    name, schema = _body_schema(doc)
    table = _table(doc, "body", schema)
    fin, fluid = _table(doc, "fin"), _table(doc, "fluid")
    solver = {"nodes": table.get("nodes"), "tol": table.get("tolerance", 1e-10),
              "max_nodes": table.get("max_nodes")}  # fmt: skip
    shape, flow = _shape_and_flow(name, table, base, fluid["kappa"] == "kutta", solver)
    mass = {k: table[k] for k in ("density", "mass", "inertia", "centre_of_mass") if k in table}
    body = _build("body", Body.from_mass, shape, **mass, contact=fin["contact"],
                  angle=fin["angle"])  # fmt: skip
    notes = []
    if shape.reoriented:
        notes.append(f"[body] the {name} outline was given clockwise and has been reversed")
    kappa = fluid["kappa"]
    if kappa == "kutta":
        if shape.trailing_edge is None:
            raise ConfigError(f"[fluid] kappa = \"kutta\" needs a shape with a sharp trailing "
                              f"edge (joukowski, karman-trefftz, naca), not {name}")  # fmt: skip
        xi = body.velocity_in_shape_frame((initial.omega, initial.v1, initial.v2))
        kappa = float(flow.kutta_circulation(xi))
        notes.append(f"[fluid] kappa = {kappa!r}: the Kutta circulation of the initial velocity")
    sleigh = _build("fluid", Sleigh.from_body, body, rho=fluid["rho"], kappa=kappa, flow=flow)
    return body, flow, sleigh, tuple(notes)


def _vortices(doc: dict, body: Body | None, initial: State) -> PointVortices | None:
    """The ``[[vortex]]`` entries (``position``, ``strength``) around ``body`` at ``initial``;
    messages name an entry by its index (0, 1, ...), the ``index`` of ``vortices.csv``."""
    entries = doc.get("vortex")
    if entries is None:
        return None
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ConfigError("[[vortex]] must be an array of tables, each with position = [x, y] "
                          "and strength")  # fmt: skip
    if body is None:
        raise ConfigError("[[vortex]] goes with [body] (the vortices move around its shape), "
                          "not with [sleigh]")  # fmt: skip
    rows = [_table({"vortex": e}, "vortex", label=f"[[vortex]] {i}") for i, e in enumerate(entries)]
    try:
        vortices = PointVortices.around(body, [r["position"] for r in rows],
                                        [r["strength"] for r in rows])  # fmt: skip
        vortices.circle_plane(initial.pose)
    except ValueError as exc:
        message = str(exc)
        for prefix in ("positions: vortices ", "positions: vortex ", "strengths: vortex "):
            message = message.removeprefix(prefix)
        raise ConfigError(f"[[vortex]] {message}") from None
    return vortices


def load_config_document(
    doc: dict, base: str | PathLike[str] | None = None, *, require_initial: bool = True
) -> Config:
    """A :class:`Config` from a parsed TOML document (see :func:`load_config`); ``base`` is
    the folder that relative file names (``[body] file``) are read from. Without
    ``require_initial`` a missing ``[initial]`` is the state at rest (for commands that
    describe the body alone)."""
    if not isinstance(doc, dict):
        raise TypeError(f"doc must be a dict (a parsed TOML document), got {type(doc).__name__}")
    for name in doc:
        if name not in _TABLES:
            raise ConfigError(f"unknown table [{name}] (known tables: {', '.join(_TABLES)})")
    if ("sleigh" in doc) == ("body" in doc):
        raise ConfigError("give exactly one of [sleigh] (a tensor) or [body] (with [fin], [fluid])")
    if "initial" not in doc and require_initial:
        raise ConfigError("missing table [initial]")
    initial = _build("initial", State, **_table(doc, "initial")) if "initial" in doc else None
    if initial is None:
        fluid = doc.get("fluid")
        if isinstance(fluid, dict) and fluid.get("kappa") == "kutta":
            raise ConfigError('[fluid] kappa = "kutta" needs [initial]: the circulation is the '
                              "Kutta condition's for the initial velocity")  # fmt: skip
        initial = State(0.0, 0.0)
    run = RunSettings(**_table(doc, "run"))
    base = None if base is None else Path(base)
    terms = _terms(doc, base)
    if "sleigh" in doc:
        for name in ("fin", "fluid"):
            if name in doc:
                raise ConfigError(f"[{name}] goes with [body], not with [sleigh]")
        sleigh = _build("sleigh", Sleigh, **_table(doc, "sleigh"))
        _vortices(doc, None, initial)
        if "shedding" in doc:
            raise ConfigError("[shedding] goes with [body] (a shape with a sharp trailing "
                              "edge), not with [sleigh]")  # fmt: skip
        return Config(sleigh=sleigh, initial=initial, run=run, **terms)
    for name in ("fin", "fluid"):
        if name not in doc:
            raise ConfigError(f"missing table [{name}]: [body] needs [fin] and [fluid]")
    body, flow, sleigh, notes = _body_sleigh(doc, initial, base)
    fin = _table(doc, "fin").get("constraint", True)
    vortices = _vortices(doc, body, initial)
    if vortices is not None and getattr(terms.get("actuation"), "moving_mass", None):
        raise ConfigError("[actuation] mass does not go with [[vortex]]: the moving mass "
                          "changes the body's inertia tensor, which the vortex system holds "
                          "fixed")  # fmt: skip
    return Config(sleigh=sleigh, initial=initial, run=run, body=body, flow=flow, notes=notes,
                  vortices=vortices, fin=fin, shedding=_shedding(doc, body, terms),
                  **terms)  # fmt: skip


def _shedding(doc: dict, body: Body, terms: dict) -> dict[str, float] | None:
    """The checked ``[shedding]`` table (``interval``, optionally ``offset``), refused for
    a body without a sharp trailing edge and with ``[actuation]`` or ``[drag]``."""
    if "shedding" not in doc:
        return None
    table = _table(doc, "shedding")
    if "interval" in table and body.shape.trailing_edge is None:
        raise ConfigError("[shedding] interval needs a body with a sharp trailing edge "
                          "(joukowski, karman-trefftz, naca), not "
                          f"{type(body.shape).__name__}")  # fmt: skip
    if terms:
        raise ConfigError(f"[shedding] does not go with [{next(iter(terms))}]")
    return table


def _terms(doc: dict, base: Path | None) -> dict[str, Any]:
    """``actuation`` and ``drag`` of the tables ``[actuation]`` and ``[drag]`` (if given);
    ``[actuation] samples`` is a CSV file of ``t, phi`` relative to the configuration."""
    terms = {}
    if "actuation" in doc:
        table = _table(doc, "actuation")
        if "samples" in table:
            path = Path(table["samples"]) if base is None else base / table["samples"]
            try:
                check.regular_file("[actuation] samples", path, MAX_POINTS_BYTES)
                table["samples"] = read_samples(path)
            except (OSError, ValueError) as exc:
                raise ConfigError(f"[actuation] samples {path}: {exc}") from None
        mover = {k[5:]: table.pop(k) for k in list(table) if k.startswith("mass_")}
        if "mass" in table:
            mover = _build("actuation", MovingMass, table.pop("mass"), **mover)
            table["moving_mass"] = mover
        elif mover:
            raise ConfigError(f"[actuation] mass_{next(iter(mover))} needs [actuation] mass")
        terms["actuation"] = _build("actuation", Actuation, **table)
    if "drag" in doc:
        terms["drag"] = _build("drag", Drag, **_table(doc, "drag"))
    return terms


def _parse(text: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"invalid TOML: {exc}") from None
    except RecursionError:
        raise ConfigError("invalid TOML: nested too deeply") from None


def load_config_text(text: str, base: str | PathLike[str] | None = None) -> Config:
    """A :class:`Config` from TOML text (see :func:`load_config`); relative file names are
    read from the folder ``base`` (the current folder by default).

    Raises
    ------
    ConfigError
        If the text is not TOML or breaks a rule; the message names the key.
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    return load_config_document(_parse(text), base)


def load_config(path: str | PathLike[str], *, require_initial: bool = True) -> Config:
    """Read and validate a TOML run configuration.

    Parameters
    ----------
    path
        A TOML file with ``[sleigh]`` (``J, M, L1, L2, Z, rho, alpha`` and optionally
        ``N, beta, kappa``) or ``[body]`` (``shape = "ellipse", A, B`` and ``density``, or
        ``mass, inertia`` and optionally ``centre_of_mass``) with ``[fin]`` (``contact,
        angle``) and ``[fluid]`` (``rho, kappa``); then ``[initial]`` (``omega, v1`` and
        optionally ``theta, x, y, v2``) and optionally ``[run]`` (``t_final, samples, rtol,
        atol``), ``[actuation]`` (the keys of
        :class:`~hydrosleigh.dynamics.actuation.Actuation`; ``samples`` a CSV file of
        ``t, phi``; ``mass`` and ``mass_centre, mass_stroke, mass_frequency, mass_phase`` a
        :class:`~hydrosleigh.dynamics.actuation.MovingMass`) and ``[drag]`` (``c_omega, c_v,
        c_omega2, c_v2, c_rotor``), ``[[vortex]]`` (``position, strength``) and
        ``[shedding]`` (``interval`` and optionally ``offset``: a body with a sharp
        trailing edge sheds vortices, :meth:`Config.shed`). :data:`EXAMPLE` is a complete
        file.

    Returns
    -------
    Config

    Raises
    ------
    ConfigError
        A ``ValueError`` naming the table, key and rule: unknown or missing keys, values that
        are not finite numbers, ``rho <= 0``, a tensor that is not positive definite,
        ``A < B``, ``t_final, rtol, atol <= 0``, ``samples`` not an integer >= 2, ...
    OSError
        If the file cannot be read.
    """
    if not isinstance(path, str | PathLike):
        raise TypeError(f"path must be a str or a path, got {type(path).__name__}")
    try:
        check.regular_file("the configuration", path, MAX_CONFIG_BYTES)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    with open(path, "rb") as f:
        data = f.read(MAX_CONFIG_BYTES + 1)
    if len(data) > MAX_CONFIG_BYTES:
        raise ConfigError(f"{path}: a configuration is at most {MAX_CONFIG_BYTES} bytes")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return load_config_document(_parse(text), Path(path).parent, require_initial=require_initial)


def _relative_drift(q: np.ndarray) -> float | None:
    """``max |q(t) - q(0)| / |q(0)|`` over the rows' norm (``None`` if ``q(0) = 0``)."""
    q = np.atleast_2d(q)
    size = float(np.linalg.norm(q[:, 0]))
    return float(np.max(np.linalg.norm(q - q[:, :1], axis=0))) / size if size > 0 else None


def _vortex_summary(trajectory: Trajectory) -> dict[str, Any]:
    """The ``vortices`` table of ``summary.json``: the total energy's drift and, without the
    fin, the larger of the linear and the angular impulse's drifts; none for an actuated or
    dissipative run, whose energy and impulses change (``energy_balance`` checks it)."""
    extra = trajectory.extra
    out = {"count": int(extra["vortex_x"].shape[0]), "energy_initial": float(extra["energy"][0])}
    if "energy_residual" in extra:
        return out
    out["energy_max_relative_drift"] = _relative_drift(extra["energy"])
    if "impulse_x" in extra:
        drifts = (_relative_drift(np.vstack([extra["impulse_x"], extra["impulse_y"]])),
                  _relative_drift(extra["angular_impulse"]))  # fmt: skip
        out["impulse_max_relative_drift"] = max((d for d in drifts if d is not None), default=None)
    return out


def _shedding_summary(run: Shedding) -> dict[str, Any]:
    """The ``vortices`` table of a ``[shedding]`` run: the drifts of :func:`_vortex_summary`
    over each segment (the largest), the number shed, the total circulation
    ``kappa + sum Gamma`` at the end and its largest change, and the Kutta residual."""
    parts = [_vortex_summary(s) for s in run.segments]
    gam = np.asarray(run.vortices.strengths)
    free = gam[: gam.size - run.strengths.size].sum()  # the [[vortex]] entries'
    total = np.r_[run.segments[0].sleigh.kappa, run.kappa] + free
    total[1:] += np.cumsum(run.strengths)
    out = {"count": int(gam.size), "shed": int(run.strengths.size),
           "energy_initial": parts[0]["energy_initial"]}  # fmt: skip
    for key in ("energy_max_relative_drift", "impulse_max_relative_drift"):
        values = [p[key] for p in parts if p.get(key) is not None]
        if key in parts[0]:
            out[key] = max(values, default=None)
    out["circulation_total"] = float(total[-1])
    out["circulation_max_drift"] = float(np.abs(total - total[0]).max())
    out["kutta_residual_max"] = float(run.kutta_residual.max(initial=0.0))
    return out


def _vortex_table(config: Config, trajectory: Trajectory, shedding: Shedding | None) -> dict:
    """``{"vortices": ...}`` for a run with ``[[vortex]]`` entries or ``[shedding]``."""
    if shedding is not None:
        return {"vortices": _shedding_summary(shedding)}
    return {} if config.vortices is None else {"vortices": _vortex_summary(trajectory)}


def vortex_columns(trajectory: Trajectory) -> dict[str, np.ndarray]:
    """The columns ``t, index, x, y`` of ``vortices.csv``: one row per vortex per sample at
    which it exists (a shed vortex from its release on, where the paths are not ``NaN``)."""
    x, y = trajectory.extra["vortex_x"], trajectory.extra["vortex_y"]
    n = x.shape[0]
    rows = ~np.isnan(x.T.ravel())
    return {"t": np.repeat(trajectory.t, n)[rows],
            "index": np.tile(np.arange(n), trajectory.t.size)[rows],
            "x": x.T.ravel()[rows], "y": y.T.ravel()[rows]}  # fmt: skip


def run_summary(
    config: Config,
    trajectory: Trajectory,
    notes: Sequence[str] = (),
    shedding: Shedding | None = None,
) -> dict[str, Any]:
    """The contents of ``summary.json`` for a run of ``config``.

    Parameters, the derived constants ``D, E, h0, h1, h2`` (E:h_1h_2; ``inf`` where they are
    infinite), the initial energy and the largest relative energy drift
    ``max |H(t) - H(0)| / H(0)`` (``None`` if ``H(0) = 0``), the solver's statistics with the
    tolerances it used, the versions of the packages that produced them, and ``notes``: the
    trajectory's (e.g. a raised ``rtol``, numerical warnings of the solver) and ``notes``;
    for a run with ``[actuation]`` or ``[drag]``, ``energy_balance``
    (:func:`~hydrosleigh.analysis.swimming.energy_balance`); with ``[[vortex]]`` entries
    ``vortices`` (the drifts), or for the ``shedding`` run that made ``trajectory`` the
    drifts over each interval, the number shed and the total circulation.
    """
    from hydrosleigh import __version__
    from hydrosleigh.analysis.swimming import energy_balance

    s = config.sleigh
    energy = trajectory.energy
    h_initial = float(energy[0])
    drift = float(np.max(np.abs(energy - h_initial))) / h_initial if h_initial > 0 else None
    stats = dict(trajectory.stats)
    forced = "energy_residual" in trajectory.extra  # an actuated or dissipative run
    balance = {"energy_balance": energy_balance(trajectory)} if forced else {}
    all_notes = [*stats.pop("notes", ()), *notes]
    return {
        "parameters": config.to_dict(),
        "derived": {name: getattr(s, name) for name in ("D", "E", "h0", "h1", "h2")},
        "energy": {"initial": h_initial, "max_relative_drift": drift},
        **balance,
        **_vortex_table(config, trajectory, shedding),
        "integrator": {
            "system": trajectory.system,
            "method": trajectory.method,
            "t_span": [float(trajectory.t[0]), float(trajectory.t[-1])],
            "samples": len(trajectory.t),
            **stats,
        },
        "notes": all_notes,
        "versions": {
            "hydrosleigh": __version__,
            "python": platform.python_version(),
            "numpy": np.__version__,
            "scipy": scipy.__version__,
        },
    }
