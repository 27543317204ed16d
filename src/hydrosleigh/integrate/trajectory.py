"""The one result type of a simulation, numerical or exact."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.reduced import energy
from hydrosleigh.model.sleigh import Sleigh

__all__ = ["COLUMNS", "Trajectory"]

COLUMNS = ("t", "omega", "v1", "theta", "x", "y")
"""Columns of the CSV export, in order."""


def _frozen(a) -> np.ndarray | None:
    if a is None:
        return None
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Trajectory:
    """A solution of one of the sleigh's systems, sampled at ``t``.

    Attributes
    ----------
    t, omega, v1, theta, x, y
        Samples (read-only arrays). ``(x, y)`` is the contact point, ``theta`` the heading.
    v2, fin_force
        Lateral velocity and the fin's side force ``lambda`` (unreduced systems only).
    sleigh
        The model that was solved.
    system, method
        Which equations (``"reduced"``, ``"constrained"``, ``"chaplygin-lamb"``,
        ``"kirchhoff"``) and how (a scipy method name or ``"exact"``).
    stats
        Solver statistics (``nfev``, ``njev``, ``nlu``, ``status``, ``message``, ...).
    events
        Times of the detected events, by name.
    extra
        Further named series of an extended system (read-only arrays whose last axis runs
        along ``t``); the one-dimensional ones are CSV columns after ``t, omega, ..., y``.
    """

    t: np.ndarray
    omega: np.ndarray
    v1: np.ndarray
    theta: np.ndarray
    x: np.ndarray
    y: np.ndarray
    sleigh: Sleigh
    system: str
    method: str
    stats: Any = field(default_factory=dict)
    events: Any = field(default_factory=dict)
    v2: np.ndarray | None = None
    fin_force: np.ndarray | None = None
    extra: Any = field(default_factory=dict)
    dense: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for name in ("t", "omega", "v1", "theta", "x", "y", "v2", "fin_force"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        object.__setattr__(self, "stats", MappingProxyType(dict(self.stats)))
        events = {k: _frozen(v) for k, v in dict(self.events).items()}
        object.__setattr__(self, "events", MappingProxyType(events))
        extra = {k: _frozen(v) for k, v in dict(self.extra).items()}
        object.__setattr__(self, "extra", MappingProxyType(extra))

    @property
    def energy(self) -> np.ndarray:
        """Kinetic energy ``xi^T I xi / 2`` at the samples.

        On ``v2 = 0`` it is the reduced energy ``H`` (E:Working_Hydro_Sleigh_Equations).
        """
        s = self.sleigh
        if self.v2 is None:
            return energy(self.omega, self.v1, s.J, s.M, s.L2)
        xi = np.vstack([self.omega, self.v1, self.v2])
        return 0.5 * np.einsum("it,ij,jt->t", xi, s.tensor, xi)

    def evaluate(self, t) -> np.ndarray:
        """Dense output: rows ``(omega, v1, theta, x, y)`` at times ``t`` inside the span."""
        if self.dense is None:
            raise ValueError("this trajectory has no dense output: simulate(dense_output=True)")
        times = check.times("t", t)
        lo, hi = min(self.t[0], self.t[-1]), max(self.t[0], self.t[-1])
        slack = 1e-12 * max(1.0, abs(lo), abs(hi))
        if np.any((times < lo - slack) | (times > hi + slack)):
            raise ValueError(f"t must lie in the integrated span [{lo}, {hi}]")
        return self.dense(times if np.ndim(t) else times[0])

    def columns(self) -> dict[str, np.ndarray]:
        """The CSV columns ``t, omega, v1, theta, x, y`` and the one-dimensional
        :attr:`extra` series, as a dict of arrays."""
        columns = {name: getattr(self, name) for name in COLUMNS}
        return columns | {k: v for k, v in self.extra.items() if v.ndim == 1}

    def to_csv(self, path) -> None:
        """Write :meth:`columns` to ``path`` (atomically)."""
        from hydrosleigh.io.files import write_csv

        write_csv(path, self.columns())

    def to_xarray(self):
        """An ``xarray.Dataset`` indexed by ``t`` (needs the ``data`` extra: xarray)."""
        try:
            import xarray as xr
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_xarray needs xarray: pip install 'hydrosleigh[data]'") from exc
        data = {n: ("t", getattr(self, n)) for n in COLUMNS[1:]}
        for n in ("v2", "fin_force"):
            if getattr(self, n) is not None:
                data[n] = ("t", getattr(self, n))
        data["energy"] = ("t", self.energy)
        s = self.sleigh
        attrs = {"system": self.system, "method": self.method}
        for name in ("J", "M", "L1", "L2", "Z", "N", "rho", "alpha", "beta", "kappa"):
            if getattr(s, name) is not None:
                attrs[name] = getattr(s, name)
        attrs.update({f"stats_{k}": v for k, v in self.stats.items() if isinstance(v, int | float)})
        return xr.Dataset(data, coords={"t": self.t}, attrs=attrs)
