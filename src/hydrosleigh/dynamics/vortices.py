"""Free point vortices around the sleigh's body: the body-vortex system, with or without fin.

The body (any shape, through its exterior conformal map in the fin frame), its circulation
``kappa`` and ``N`` point vortices of strengths ``Gamma_k`` in an unbounded ideal fluid. The
terms are compiled (:mod:`hydrosleigh.dynamics._vortex_kernels`, loaded on first use); this
module holds their parameters and the map between a configuration and the solver's state.
The model and its derivation are in ``docs/vortices.md``.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from hydrosleigh import _validate as check
from hydrosleigh.dynamics.actuation import Actuation, Drag, rotor_law, rotor_torque
from hydrosleigh.flow.conformal import ConformalMap, ExteriorMap

__all__ = ["PointVortices", "actuated_vortex_rhs", "fin_frame_map", "forced_field"]

EVENTS = ("vortex_near_boundary", "vortex_collision")
"""The terminal events of a run with vortices."""


def fin_frame_map(boundary: ExteriorMap, contact=(0.0, 0.0), angle: float = 0.0) -> ConformalMap:
    """The map of ``boundary`` (shape frame) seen in the fin frame of a fin at ``contact``
    with ``angle`` (:class:`~hydrosleigh.model.Body`): ``F = e^(-i angle) (f - contact)``,
    by its Laurent coefficients (``boundary.laurent()``)."""
    if not isinstance(boundary, ExteriorMap):
        raise TypeError(f"boundary must be an ExteriorMap, got {type(boundary).__name__}")
    r, s = check.point("contact", contact)
    turn = cmath.exp(-1j * check.real("angle", angle))
    a = turn * np.asarray(boundary.laurent(), dtype=complex)
    a[1] -= turn * complex(r, s)
    return ConformalMap(a)


@dataclass(frozen=True)
class PointVortices:
    """``N >= 0`` point vortices in the fluid around the sleigh's body.

    Parameters
    ----------
    boundary
        The body's exterior conformal map ``Z = F(zeta)`` in the fin frame
        (:func:`fin_frame_map`; :meth:`around` builds it from a body).
    positions
        ``(N, 2)``: the vortices in the space frame at the start of the run.
    strengths
        ``(N,)``: their circulations, counter-clockwise positive (the sign rule of ``kappa``).
    min_distance
        A run stops (terminal event ``"vortex_near_boundary"``) when a vortex comes within
        about this distance of the boundary (``(|zeta| - 1) |F'(zeta)|``), and
        (``"vortex_collision"``) when two vortices come this close. Default ``1e-3 |c|``.
    """

    boundary: ConformalMap
    positions: np.ndarray
    strengths: np.ndarray
    min_distance: float | None = None
    _h: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.boundary, ConformalMap):
            raise TypeError(f"boundary must be a ConformalMap, got {type(self.boundary).__name__}")
        gam = check.reals("strengths", self.strengths)
        if gam.ndim > 1:
            raise ValueError(f"strengths must be 1-D, got shape {gam.shape}")
        gam = np.atleast_1d(gam)
        bad = np.flatnonzero(~np.isfinite(gam))
        if bad.size:
            raise ValueError(f"strengths: vortex {bad[0]} has a non-finite strength {gam[bad[0]]}")
        pos = check.reals("positions", self.positions)
        if pos.size == 0 and gam.size == 0:
            pos = pos.reshape(0, 2)
        if pos.shape != (gam.size, 2):
            raise ValueError(
                f"positions must have shape (N, 2) = ({gam.size}, 2) for {gam.size} strengths, "
                f"got shape {pos.shape}"
            )
        bad = np.flatnonzero(~np.all(np.isfinite(pos), axis=1))
        if bad.size:
            raise ValueError(f"positions: vortex {bad[0]} at {pos[bad[0]].tolist()} is not finite")
        size = abs(self.boundary.c)
        distance = 1e-3 * size if self.min_distance is None else self.min_distance
        distance = check.positive("min_distance", distance)
        close = sorted(cKDTree(pos).query_pairs(distance)) if gam.size > 1 else ()
        if close:
            j, k = close[0]
            raise ValueError(
                f"positions: vortices {j} and {k} are within min_distance={distance:g} "
                f"of each other ({pos[j].tolist()}, {pos[k].tolist()})"
            )
        b = self.boundary.coefficients
        size = 1 << (2 * b.size).bit_length()  # h_m = sum_n conj(b_n) b_(n+m), m >= 1, by FFT
        h = np.fft.ifft(np.abs(np.fft.fft(b, size)) ** 2)[1 : b.size]
        for name, value in (("positions", pos), ("strengths", gam), ("min_distance", distance),
                            ("_h", h.astype(complex))):  # fmt: skip
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def around(cls, body, positions, strengths, *, boundary: ExteriorMap | None = None,
               min_distance: float | None = None) -> PointVortices:  # fmt: skip
        """Vortices around ``body`` (:class:`~hydrosleigh.model.Body`): its map in the fin
        frame, from ``boundary`` (the shape frame's map), by default
        :meth:`ConformalMap.from_shape` of its shape."""
        from hydrosleigh.model import Body  # the model imports the dynamics

        if not isinstance(body, Body):
            raise TypeError(f"body must be a hydrosleigh.model.Body (a shape with its fin: "
                            f"Body.from_mass), got {type(body).__name__}")  # fmt: skip
        if boundary is None:
            boundary = ConformalMap.from_shape(body.shape)
        return cls(fin_frame_map(boundary, body.contact, body.angle), positions, strengths,
                   min_distance)  # fmt: skip

    @property
    def count(self) -> int:
        """``N``."""
        return int(self.strengths.size)

    def circle_plane(self, pose, seeds=None) -> np.ndarray:
        """The vortices' ``zeta`` for the body at ``pose = (theta, x, y)`` (Newton's method,
        from ``seeds`` where given: nearby ``zeta``, for vortices close to a sharp edge); a
        ``ValueError`` names a vortex inside the body, on its boundary or within
        ``min_distance`` of it."""
        theta, x, y = (float(v) for v in pose)
        zeta = np.empty(self.count, complex)
        seeds = [None] * self.count if seeds is None else list(seeds)
        for k, (px, py) in enumerate(self.positions.tolist()):
            body_frame = cmath.exp(-1j * theta) * complex(px - x, py - y)
            zeta[k] = _inverse(self.boundary, body_frame, seeds[k])
            where = "inside the body or on its boundary"
            if np.isfinite(zeta[k]):
                gap = (abs(zeta[k]) - 1.0) * abs(self.boundary.derivative(zeta[k]))
                where = "" if gap > self.min_distance else (
                    f"within min_distance={self.min_distance:g} of the boundary")  # fmt: skip
            if where:
                raise ValueError(f"positions: vortex {k} at {[px, py]} is {where}")
        return zeta

    def stream_function(self, zeta, xi, kappa: float, vortex_zeta) -> np.ndarray:
        """The stream function of the flow seen from the body, at circle-plane points
        ``zeta``: ``Im W - Im(conj(V) F) + omega |F|^2 / 2`` for the body's velocity ``xi =
        (omega, v1, v2)``, circulation ``kappa`` and these vortices at ``vortex_zeta``
        (``W`` of "The flow" in ``docs/vortices.md``); constant on the boundary."""
        zeta = np.asarray(zeta, dtype=complex)
        b, h = self.boundary.coefficients, self._h
        omega, vel = float(xi[0]), complex(xi[1], xi[2])
        f = self.boundary(zeta)
        s = sum(h[m - 1] * zeta ** (-float(m)) for m in range(1, h.size + 1))
        w = -vel * np.conj(b[0]) / zeta + np.conj(vel) * (f - b[0] * zeta - b[1]) - 1j * omega * s
        psi = w.imag - (np.conj(vel) * f).imag + 0.5 * omega * np.abs(f) ** 2
        psi -= kappa * np.log(np.abs(zeta)) / (2.0 * math.pi)
        for g, zk in zip(self.strengths, np.asarray(vortex_zeta, dtype=complex), strict=True):
            psi -= g * (np.log(np.abs(zeta - zk)) - np.log(np.abs(zeta - 1.0 / np.conj(zk)))
                        + np.log(np.abs(zeta))) / (2.0 * math.pi)  # fmt: skip
        return psi

    def arguments(self, sleigh, fin: bool) -> tuple:
        """The compiled terms' parameters ``(Iinv, rho, kappa, alpha, beta, gam, b, h, fin)``."""
        Iinv, rho, kappa, alpha, beta = sleigh.full_args
        return (Iinv, rho, kappa, alpha, beta, np.array(self.strengths),
                np.array(self.boundary.coefficients), np.array(self._h), bool(fin))  # fmt: skip

    def events(self, args: tuple) -> list:
        """The two terminal events on the solver's state (see ``min_distance``)."""
        from hydrosleigh.dynamics._vortex_kernels import clearance

        b, h, distance, size = args[6], args[7], self.min_distance, 6 + 2 * self.count

        def vortex_near_boundary(t, y):  # y: the state, with further entries after it
            return clearance(y[:size], b, h)[0] - distance

        def vortex_collision(t, y):
            return clearance(y[:size], b, h)[1] - distance

        for fn in (vortex_near_boundary, vortex_collision):
            fn.terminal, fn.direction = True, -1
        return [vortex_near_boundary, vortex_collision]

    def series(self, ys: np.ndarray, args: tuple) -> dict[str, np.ndarray]:
        """Named series at the solver's states ``ys``: ``vortex_x``, ``vortex_y`` (``(N, T)``,
        space frame), ``energy``, the space-frame impulses ``impulse_x``, ``impulse_y``,
        ``angular_impulse`` (about the origin) and ``fin_force``."""
        from hydrosleigh.dynamics._vortex_kernels import invariants

        ys = np.ascontiguousarray(ys[: 6 + 2 * self.count], dtype=float)
        zeta = ys[6::2] + 1j * ys[7::2]
        z = (ys[4] + 1j * ys[5]) + np.exp(1j * ys[3]) * self.boundary(zeta)
        rows = invariants(ys, *args)
        out = {"vortex_x": z.real, "vortex_y": z.imag, "energy": rows[0]}
        if not args[-1]:
            out |= {"impulse_x": rows[1], "impulse_y": rows[2], "angular_impulse": rows[3]}
        return out | {"fin_force": rows[4]}


def actuated_vortex_rhs(t: float, y: np.ndarray, Iinv: np.ndarray, rho: float, kappa: float,
                        alpha: float, beta: float, gam: np.ndarray, b: np.ndarray, h: np.ndarray,
                        fin: bool, actuation: Actuation, drag: Drag,
                        target: tuple[float, float] | None = None) -> np.ndarray:  # fmt: skip
    """The body-vortex field with a rotor, drag and thrust
    (:class:`~hydrosleigh.dynamics.actuation.Actuation`, ``Drag``) as terms of the body's
    equations; the state is the vortex system's followed by the rotor's entries
    ``(psi, psi', z, W, Q)`` of :data:`~hydrosleigh.dynamics.actuation.STATE`."""
    dy = np.empty(y.size)
    forced_field(t, y, (Iinv, rho, kappa, alpha, beta, gam, b, h, fin), actuation, drag, target,
                 dy)  # fmt: skip
    return dy


def forced_field(t: float, y: np.ndarray, args: tuple, actuation: Actuation, drag: Drag,
                 target: tuple[float, float] | None, dy: np.ndarray) -> float:  # fmt: skip
    """Write :func:`actuated_vortex_rhs` into ``dy``; return the fin's multiplier. The rotor's
    acceleration ``phi''`` enters the angular momentum's equation as the torque ``-J_r phi''``
    beside the drag's; thrust and drag enter the impulse along the fin; the motor's power
    ``tau phi' + F v1`` and the dissipated power are the last two rates."""
    from hydrosleigh.dynamics._vortex_kernels import field

    Iinv, n = args[0], y.size - 5
    omega, v1 = Iinv[0] @ y[:3], Iinv[1] @ y[:3]
    rate, acc, psi_acc, e = rotor_law(t, y[3:6], y[n + 1], y[n + 2], actuation, target)
    lam = field(y[:n], *args, drag.torque(omega) - actuation.rotor_inertia * acc,
                drag.force(v1) + actuation.thrust, dy[:n])  # fmt: skip
    torque = rotor_torque(Iinv[0] @ dy[:3], acc, rate, actuation, drag)
    dy[n:] = (y[n + 1], psi_acc, e, torque * rate + actuation.thrust * v1,
              drag.power(omega, v1, rate))  # fmt: skip
    return lam


def _map_at(a: np.ndarray, zeta: complex) -> tuple[complex, complex]:
    """``F(zeta)`` and ``F'(zeta)`` of the Laurent coefficients ``a`` by sums against the
    powers of ``1 / zeta``: one vectorised pass (Horner's rule, a Python loop, takes 30 ms
    over a foil's 32769 terms; no BLAS dot, whose threads stall on a loaded machine)."""
    powers = np.exp(-cmath.log(zeta) * np.arange(a.size))  # 4 times faster than **
    f = a[0] * zeta + np.sum(a[1:] * powers[:-1])
    return complex(f), complex(a[0] - np.sum(a[2:] * np.arange(1.0, a.size - 1) * powers[2:]))


def _inverse(boundary: ConformalMap, z: complex, seed: complex | None = None) -> complex:
    """``zeta`` with ``|zeta| > 1`` and ``F(zeta) = z`` by Newton's method, its steps halved
    while they would leave ``|zeta| > 1``, from ``seed`` and then from the root of the first
    three terms, else :meth:`ConformalMap.inverse`; NaN when there is none (``z`` inside the
    body or on it)."""
    a = boundary.coefficients
    a1 = a[2] if a.size > 2 else 0.0
    roots = np.roots([a[0], a[1] - z, a1]) if a1 != 0 else np.array([(z - a[1]) / a[0]])
    scale = abs(z) + abs(a[0])
    first = complex(roots[np.argmax(np.abs(roots))])
    for zeta in ([] if seed is None else [complex(seed)]) + [first]:
        for _ in range(200):
            if not abs(zeta) > 1.0 + 1e-15:
                break
            f, df = _map_at(a, zeta)
            step = (f - z) / df
            for _ in range(60):
                if abs(zeta - step) > 1.0 + 1e-15:
                    break
                step *= 0.5
            zeta -= step
            if abs(step) * abs(a[0]) <= 1e-15 * scale:
                if abs(zeta) > 1.0:
                    return zeta
                break
    try:  # near a sharp edge neither start may do: the map's own, seeded from a polar grid
        zeta = complex(boundary.inverse(z))
    except ValueError:
        return complex(math.nan, math.nan)
    return zeta if abs(zeta) > 1.0 else complex(math.nan, math.nan)
