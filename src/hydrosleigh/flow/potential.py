"""The exterior potential flow of a rigid planar body: Kirchhoff potentials, added inertia,
the circulatory flow and its centre, fields, pressure, force, the Kutta circulation and the
flow of a point vortex (paper, section 2.1).

Conventions. Points are complex ``z = x + i y`` in the shape frame, which is the body frame
of every field unless a pose is given. The boundary is counter-clockwise, the normal ``n``
points into the fluid and ``d psi/ds = d phi/dn``. The body moves with
``xi = (omega, v1, v2)`` (the velocity of the shape-frame origin in shape axes); the fluid's
potential is ``Phi = omega phi_omega + v1 phi_1 + v2 phi_2 + kappa phi_0`` with ``phi_0`` the
circulatory flow of unit circulation (counter-clockwise).
"""

from __future__ import annotations

import math
import os
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cached_property
from itertools import chain, count, takewhile

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.flow import _trapezoid as trapezoid
from hydrosleigh.flow._boundary import (
    _GMRES,
    ORDER,
    BoundarySolver,
    capacity,
    gradable,
    graded_size,
    memory,
    mesh,
    minimum_nodes,
    panel_order,
)
from hydrosleigh.flow._panels import _projection
from hydrosleigh.se2 import change_of_frame, change_of_frame_circulation
from hydrosleigh.shapes import Shape

__all__ = ["ConvergenceError", "Field", "PotentialFlow"]

TWO_PI = 2.0 * math.pi
# bytes the solver may hold by default: a polygon of 10 000 vertices needs 6.0 GB by the
# estimate (_boundary.memory; 4.8 GB measured), one of 20 000 is refused
_MEMORY = 6 * 1024**3
# the trapezoidal rule on smooth periodic arcs: nodes from _PERIODIC_START, doubled up to
# _PERIODIC (a dense solve of ms; beyond it, panels, which grade towards the curvature)
_PERIODIC_START = 32
_PERIODIC = 512
# Legendre coefficients of the carrying panels below this (relative to the largest) are
# rounding: on smooth shapes they floor at 1e-15 to 4e-15 (measured)
_ROUNDING = 32 * np.finfo(float).eps


def _machine_memory() -> float:
    """Bytes of this machine's physical memory (``inf`` where the system does not say): what
    a given ``max_nodes`` may use, so that the estimate, not the out-of-memory killer,
    refuses a mesh no budget of nodes can hold."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return math.inf


class ConvergenceError(RuntimeError):
    """The error estimate did not reach the tolerance within the node budget."""


@dataclass(frozen=True, eq=False)
class Field:
    """The flow at points ``z`` (arrays of ``z``'s shape, NaN inside the body): the velocity
    potential and stream function of the absolute flow, the stream function of the flow
    relative to the body, the velocity ``u + i v`` and ``p - p_inf`` (``None`` when no
    acceleration was given). ``pose`` places the shape frame in space (``None``: the points
    are in the shape frame). See :meth:`PotentialFlow.field`."""

    z: np.ndarray
    pose: tuple[float, float, float] | None
    potential: np.ndarray
    stream_function: np.ndarray
    relative_stream_function: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray | None


def _data(z: np.ndarray) -> np.ndarray:
    """The stream functions on the body of the modes omega, v1, v2 and of the bounded part of
    the circulatory flow, at points of the scaled frame (its origin inside the body)."""
    return np.column_stack([-0.5 * np.abs(z) ** 2, z.imag, -z.real, np.log(np.abs(z)) / TWO_PI])


@dataclass(frozen=True, eq=False)
class _Resolution:
    """The coefficients from one discretisation of ``nodes`` unknowns: the added inertia
    for rho = 1 (shape frame), the same in the scaled frame ``zeta = (z - c)/L``
    (``c = shape.interior_point``, ``L = shape.size``; its entries divided by ``L^2, L^3,
    L^4``), the centre of circulation, the asymmetry of the tensor and ``defect``, how
    well the nodes resolve the curve and the density (0 on panels; on a periodic grid the
    Fourier tail of both, see :class:`_trapezoid.Periodic`)."""

    nodes: int
    tensor: np.ndarray
    scaled: np.ndarray
    centre: complex
    asymmetry: float
    defect: float


@dataclass(frozen=True, eq=False)
class _Density:
    """What the fields sum, in the scaled frame: a solver on panels, the weighted density on
    its coarse nodes, the density and ``w = phi + i psi`` on its graded mesh (four columns;
    the bounded part of the circulatory flow)."""

    solver: BoundarySolver
    hat: np.ndarray
    mu: np.ndarray
    w: np.ndarray


def _columns(size: float, centre: complex) -> np.ndarray:
    """``T`` with ``w_shape = w_scaled @ T`` for the columns omega, v1, v2 and circulation:
    ``psi_omega = -|z|^2/2`` is ``L^2 psi'_omega + L (x_c psi'_2 - y_c psi'_1)`` plus a
    constant, ``psi_1 = L psi'_1``, ``psi_2 = L psi'_2``."""
    t = np.diag([size * size, size, size, 1.0])
    t[1, 0] = -size * centre.imag
    t[2, 0] = size * centre.real
    return t


def _summary(nodes: int, z, dz, weight, phi, moment: complex, size: float, centre: complex,
             defect: float = 0.0) -> _Resolution:  # fmt: skip
    """The tensor from ``phi`` (three columns) at nodes ``z`` with ``dz`` and the weights
    (scaled frame), and the centre of circulation from ``moment = oint mu_0 dzeta``."""
    dpsi = np.column_stack([-(np.conj(z) * dz).real, dz.imag, -dz.real])
    # the tensor in the scaled frame carried to the shape frame's origin, then the units:
    # T = T1 diag(L^2, L, L) (see _columns), so no power of L is formed before the end
    t1 = _columns(1.0, centre / size)[:3, :3]
    scaled = t1.T @ (-(phi.T @ (dpsi * weight[:, None]))) @ t1
    asymmetry = float(np.abs(scaled - scaled.T).max() / np.abs(scaled).max())
    scale = np.array([size * size, size, size])
    raw = scale[:, None] * (0.5 * (scaled + scaled.T)) * scale[None, :]
    # w_0 = log(z - c)/(2 pi i) + a/(z - c) + ...: the centre of circulation is c - 2 pi i a,
    # a = L (1/2 pi) oint mu dzeta (see docs/fluid.md)
    a = size * moment / TWO_PI
    return _Resolution(nodes, raw, 0.5 * (scaled + scaled.T), complex(centre - TWO_PI * 1j * a),
                       asymmetry, defect)  # fmt: skip


def _resolve(solver: BoundarySolver, size: float, centre: complex):
    """The coefficients and the density on the panels of ``solver``."""
    coarse, fine = solver.panels, solver.fine
    tilde, hat = solver.solve(_data(coarse.z))
    mu, w = solver.boundary(tilde, hat, _data(fine.z))
    res = _summary(coarse.size, fine.z, fine.dz, fine.weight, w[:, :3].real,
                   hat[:, 3] @ (coarse.dz * coarse.weight), size, centre)  # fmt: skip
    return res, _Density(solver, hat, mu, w)


def _periodic(shape: Shape, size: float, centre: complex, n: int):
    """The coefficients and the solution on the trapezoidal grid of ``n`` nodes."""
    sol = trapezoid.solve(shape, centre, size, n, _data)
    res = _summary(n, sol.z, sol.dz, sol.weight, sol.w[:, :3].real,
                   sol.mu[:, 3] @ sol.dz / n, size, centre, sol.defect)  # fmt: skip
    return res, sol


def _smooth(shape: Shape) -> bool:
    """One periodic arc without a corner, a cusp or breaks (knots of a spline)."""
    return shape.periodic and shape.trailing_edge is None and not shape.arcs[0].breaks


def _tail(panels, values: np.ndarray) -> tuple[float, float]:
    """How well the polynomials of the panels hold ``values`` (nodal, columns) and the curve:
    the largest of their last two Legendre coefficients on every panel and the largest of
    all, relative to the largest value (and to the size of the shape, 1 in the scaled
    frame)."""
    both = np.column_stack([values / np.abs(values).max(), panels.z])
    coef = np.abs(np.einsum("kj,pjc->pkc", _projection(panels.order),
                            both.reshape(panels.count, panels.order, -1)))  # fmt: skip
    return float(coef[:, -2:].max()), float(coef.max())


def _difference(a: _Resolution, b: _Resolution, size: float) -> float:
    """The change from resolution ``b`` to ``a`` (see ``PotentialFlow.error``)."""
    tensor = np.abs(a.scaled - b.scaled).max() / np.abs(a.scaled).max()
    return float(max(tensor, abs(a.centre - b.centre) / size, a.asymmetry, b.asymmetry,
                     a.defect))  # fmt: skip


def _converge(steps, tol: float, size: float, hopeless=None):
    """``(step, estimate, converged)``: the first of the successive ``steps`` (a resolution
    and its solution) whose change from the one before is below ``tol``, or the last when
    they run out first (``None`` if there was none) or when ``hopeless(estimates)``."""
    previous, estimate, history = next(steps, None), math.inf, []
    for current in steps:
        estimate = _difference(current[0], previous[0], size)
        if estimate < tol:
            return current, estimate, True
        previous = current
        history.append(estimate)
        if hopeless is not None and hopeless(history):
            break
    return previous, estimate, False


def _hopeless(estimates: list[float], tol: float, left: int) -> bool:
    """Whether trapezoidal estimates would stay above ``tol`` for ``left`` more doublings of
    the nodes: the error falls like ``exp(-a N)``, so the change of ``log(estimate)`` doubles
    from one doubling to the next (estimates that do not fall yet: hopeless)."""
    if len(estimates) < 2:
        return False
    slope = math.log(estimates[-1] / estimates[-2])
    if slope >= 0.0:
        return True
    return math.log(estimates[-1]) + slope * (2 ** (left + 1) - 2) > math.log(tol)


def _stalled(estimates: list[float]) -> bool:
    """Whether panel estimates fall by less than four times a refinement above ``_STALL``: on
    resolved panels the error falls by thousands (a corner that compression fails to resolve:
    by 1.0 to 2.4, measured), and near rounding it scatters."""
    return len(estimates) >= 2 and _STALL < estimates[-1] > 0.25 * estimates[-2]


_STALL = 1e-11  # above the estimates' rounding floor on panels (1e-13 to 1e-12 measured)


_LARGEST = 1e100  # parameters beyond this would overflow in squares (pressure, tensors)


def _bounded(name: str, value: float) -> float:
    if abs(value) > _LARGEST:
        raise ValueError(f"{name} must be at most {_LARGEST:g} in magnitude, got {value}")
    return value


def _vector(name: str, value, length: int) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {length} real numbers") from None
    if v.shape != (length,):
        raise ValueError(f"{name} must have {length} components, got shape {v.shape}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be finite, got {v}")
    _bounded(name, float(np.abs(v).max()))
    return v


def _scalar(name: str, value, positive: bool = False) -> float:
    return _bounded(name, check.positive(name, value) if positive else check.real(name, value))


@contextmanager
def _no_overflow(names: str):
    """Turn an overflow of a result into a ``ValueError`` that names the parameters."""
    try:
        with np.errstate(over="raise", invalid="raise"):
            yield
    except FloatingPointError:
        raise ValueError(f"{names} are too large: the result overflows") from None


def _origin(value) -> tuple[float, float]:
    x, y = check.point("origin", value)
    _bounded("origin", max(abs(x), abs(y)))
    return x, y


def _targets(name: str, z) -> np.ndarray:
    a = check.numbers(name, z, "complex numbers x + i y").astype(complex)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    if a.size:
        _bounded(name, float(np.abs(a).max()))
    return a


class PotentialFlow:
    """The solved exterior potential flow of a rigid body.

    A second-kind boundary integral equation for the stream function, discretised by the
    Nystrom method on panels of Gauss-Legendre nodes (16; 8 on shapes of more than 32
    corners; from 4 on the knot intervals of a spline), compressed at corners by RCIP and
    factored once; every mode, the circulatory flow and point vortices are right-hand sides.
    By default a smooth periodic shape (no corner, cusp or knots) is solved by the
    trapezoidal rule instead, which converges exponentially, doubling its nodes from 32 up
    to 512 (then panels); its density is carried to panels for the fields when they are
    first asked for. See ``docs/fluid.md``.

    Parameters
    ----------
    shape
        A :class:`hydrosleigh.shapes.Shape`.
    nodes
        Number of coarse boundary nodes (a multiple of 16, at least the corners' own): the
        panels away from the corners are spread by arc length (where the corners' own panels,
        which follow their neighbours, allow no mesh of exactly that many, the nearest: at
        most 32 nodes off; the corners compressed). ``None`` starts from panels
        that follow the arc length and the turning of the tangent and splits every panel
        until the error estimate is below ``tol`` (or, on a smooth periodic shape, doubles
        the trapezoidal nodes); where a corner between curved arcs is compressed and the
        estimate stalls (above 1e-11, it falls by less than four times a refinement), it
        starts again with those corners graded in the mesh (:func:`_boundary.corners`), and
        keeps that solve if it converges or gets a lower estimate.
    tol
        Target of the error estimate when ``nodes`` is ``None``.
    max_nodes
        Largest number of coarse nodes tried; ``None``: the meshes whose estimated memory
        (:func:`_boundary.memory`: ``40 N^2`` bytes up to 3072 nodes, the dense matrix; beyond
        them the fast multipole path, ``O(N)`` in the coarse and the graded nodes) is within
        a budget of 6 GiB, so that the nodes follow the geometry (a polygon of 10 000 vertices
        starts at 320 000). A ``nodes`` or a first mesh beyond the budget is refused with the
        estimate before anything is allocated; the panels that carry a trapezoidal density
        to the fields stay within it too. A given ``max_nodes`` is a budget of nodes, within
        this machine's physical memory instead of 6 GiB.

    Attributes
    ----------
    nodes
        Number of coarse boundary nodes (the unknowns) of the returned solution.
    method
        The solver of the returned solution: ``"trapezoidal"`` or ``"panels"``.
    error
        Error estimate: the largest of the change of the added-inertia tensor (entries scaled
        by ``diag(L^2, L, L)``, ``L = shape.size``, relative to its largest entry), of the
        centre of circulation (relative to ``L``) between the returned mesh and the one with
        half its panels (every panel merged with its neighbour; on the knots of a spline,
        one node a panel less; on the trapezoidal grid every other node), and of the
        asymmetry of both tensors; on the trapezoidal grid also the Fourier coefficients of
        the curve and the density in the top eighth of the band.
        The quadratures converge geometrically, so the change measures the error of the
        coarser solution and bounds that of the returned one (``tests/test_flow_convergence.py``
        and ``tests/test_flow_periodic.py`` check it against independent references).
    """

    def __init__(
        self,
        shape: Shape,
        nodes: int | None = None,
        tol: float = 1e-10,
        *,
        max_nodes: int | None = None,
    ) -> None:
        if not isinstance(shape, Shape):
            raise TypeError(f"shape must be a hydrosleigh.shapes.Shape, got {type(shape).__name__}")
        self.shape = shape
        self.tol = check.positive("tol", tol)
        self._explicit = max_nodes is not None
        self._memory = _machine_memory() if self._explicit else _MEMORY
        budget = capacity(_MEMORY)
        self._trapezoidal = None
        if max_nodes is None:
            # every arc has two panels, four between two corners: refuse before meshing
            least = ORDER * (2 if shape.periodic else 4) * len(shape.arcs)
            least = least * panel_order(shape) // ORDER
            if least > budget:
                raise ConvergenceError(self._refusal(math.inf, least, budget, memory(least)))
        if max_nodes is not None:
            # the meshes that follow the geometry
            fewest = minimum_nodes(shape, panel_order(shape))
            budget = check.count("max_nodes", max_nodes, minimum=fewest)
        self._budget = budget
        size, centre = shape.size, shape.interior_point
        if nodes is not None:
            smallest = minimum_nodes(shape)  # nodes= spreads panels of ORDER nodes
            nodes = check.count("nodes", nodes, minimum=smallest)
            if nodes % ORDER:
                raise ValueError(f"nodes must be a multiple of {ORDER}, got {nodes}")
            if nodes > budget or memory(nodes) > self._memory:
                raise ValueError(
                    f"nodes={nodes} needs about {memory(nodes) / 1e9:.3g} GB ({memory(nodes)} "
                    f"bytes), beyond the budget of {budget} nodes ({self._memory / 1e9:.3g} GB, or "
                    "max_nodes)"
                )
            half = max(smallest, ORDER * ((nodes // ORDER + smallest // ORDER) // 2))
            fine = _resolve(self._solver(mesh(shape, centre, size, nodes)), size, centre)
            coarse = _resolve(self._solver(mesh(shape, centre, size, half)), size, centre)
            self._set(fine, _difference(fine[0], coarse[0], size))
            return
        if _smooth(shape):
            # the trapezoidal rule, doubling the nodes while the dense solve stays cheap
            doublings = int(math.log2(min(budget, _PERIODIC) / _PERIODIC_START))
            steps = (
                _periodic(shape, size, centre, _PERIODIC_START << k) for k in range(doublings + 1)
            )
            step, estimate, done = _converge(steps, self.tol, size, lambda history: _hopeless(
                history, self.tol, doublings - len(history)))  # fmt: skip
            if done:
                self._set(step, estimate)
                return

        def need(p) -> int:  # bytes, from the mesh alone (before its solver allocates)
            return memory(p.size, graded_size(p))

        def fits(p) -> bool:
            return p.size <= budget and need(p) <= self._memory

        def refine(graded=False, hopeless=None):
            # a spline's knot panels while their first refinement fits the budget
            knots = not any(arc.breaks for arc in shape.arcs) or (
                mesh(shape, centre, size, refine=1, graded=graded).size <= budget
            )
            meshes = (mesh(shape, centre, size, refine=depth, knots=knots, graded=graded)
                      for depth in count())  # fmt: skip
            first = next(meshes)
            if not fits(first):
                raise ConvergenceError(self._refusal(math.inf, first.size, budget, need(first)))
            meshes = chain([first], takewhile(fits, meshes))
            steps = (_resolve(self._solver(p), size, centre) for p in meshes)
            return _converge(steps, self.tol, size, hopeless)

        # compression can fail at some corners (_boundary.corners): where the estimates stall
        # well above rounding, the solve starts again with them graded in the mesh
        stalls: list[bool] = []

        def stalled(history) -> bool:
            stalls.append(_stalled(history))
            return stalls[-1]

        step, estimate, done = refine(hopeless=stalled if gradable(shape) else None)
        if not done and any(stalls):
            try:
                again = refine(graded=True)
            except ConvergenceError:  # its first mesh past the budget: the first one's refusal
                again = None
            if again is not None and (again[2] or again[1] < estimate):
                step, estimate, done = again
        if not done:
            raise ConvergenceError(self._refusal(estimate, step[0].nodes, budget,
                                                 memory(step[0].nodes)))  # fmt: skip
        self._set(step, estimate)

    def _solver(self, panels) -> BoundarySolver:
        """The solver of a mesh, its iterations (many unknowns) to 1e-3 of ``tol``."""
        return BoundarySolver(panels, max(_GMRES, 1e-3 * self.tol))

    def _set(self, step, estimate: float) -> None:
        """Keep a resolution and its solution (a density on panels, or the trapezoidal one,
        carried to panels when a field is first asked for)."""
        self._res, self.error, self.nodes = step[0], estimate, step[0].nodes
        if isinstance(step[1], _Density):
            self.method = "panels"
            self.__dict__["_density"] = step[1]
        else:
            self.method = "trapezoidal"
            self._trapezoidal = step[1]

    @cached_property
    def _density(self) -> _Density:
        """The trapezoidal density on panels that hold it and the curve to ``1e-3 tol`` or to
        rounding (their Legendre coefficients below ``_ROUNDING`` or no longer falling), within
        the budget of nodes (a point vortex factors the panels' system); every field is
        summed on panels, a smooth shape has no graded ones."""
        sol = self._trapezoidal
        size, centre = self.shape.size, self.shape.interior_point
        panels, previous = mesh(self.shape, centre, size), math.inf
        if panels.size > self._budget:
            panels = mesh(self.shape, centre, size, ORDER * (self._budget // ORDER))
        for depth in count(1):
            hat = trapezoid.interpolate(sol.mu, panels.s)
            tail, largest = _tail(panels, hat)
            if (tail <= max(1e-3 * self.tol, _ROUNDING * largest) or tail > 0.5 * previous
                    or 2 * panels.size > self._budget):  # fmt: skip
                break
            panels, previous = mesh(self.shape, centre, size, refine=depth), tail
        solver = self._solver(panels)
        fine = solver.fine.s
        return _Density(solver, hat, trapezoid.interpolate(sol.mu, fine),
                        trapezoid.interpolate(sol.w, fine))  # fmt: skip

    def _refusal(self, estimate: float, nodes: int, budget: int, need: int) -> str:
        name = repr(self.shape)
        name = name if len(name) <= 60 else name[:57] + "..."
        reached = f"the error estimate is {estimate:.1e}"
        if math.isinf(estimate):
            reached = "no estimate yet"
        limit = f"{budget} nodes"
        if math.isfinite(self._memory):
            limit += f", {self._memory / 1e9:.3g} GB" + (" of memory" if self._explicit else "")
        return (f"PotentialFlow({name}): {reached} at {nodes} nodes (about {need / 1e9:.3g} GB, "
                f"{need} bytes), above tol={self.tol:g}, and the next mesh would exceed the "
                f"budget ({limit}); raise max_nodes or tol")  # fmt: skip

    def __repr__(self) -> str:
        return f"PotentialFlow({self.shape!r}, nodes={self.nodes}, error={self.error:.1e})"

    # ---- coefficients ---------------------------------------------------------------------
    def added_inertia(self, rho: float = 1.0, origin=(0.0, 0.0), angle: float = 0.0) -> np.ndarray:
        """The added-inertia tensor ``-rho oint phi_i dphi_j/dn ds`` (order omega, v1, v2)
        in the body frame with origin ``origin`` (shape coordinates) and first axis at
        ``angle`` from the shape's x axis (:func:`hydrosleigh.se2.change_of_frame`)."""
        rho = _scalar("rho", rho, positive=True)
        origin = _origin(origin)
        angle = check.real("angle", angle)
        with _no_overflow("rho, origin"):
            return change_of_frame(rho * self._res.tensor, origin, angle)

    @property
    def centre_of_circulation(self) -> complex:
        """The point ``c = oint z dphi_0`` (shape frame) where ``alpha = beta = 0``."""
        return self._res.centre

    def circulation_constants(
        self, kappa: float, origin=(0.0, 0.0), angle: float = 0.0
    ) -> tuple[float, float]:
        """``(alpha, beta)`` of (E:Kirchhoff_1_2D_circulation) in a body frame.

        In the shape frame ``alpha + i beta = -kappa c`` (errata E2: the sign under which the
        printed Chaplygin-Lamb equations hold; the paper's definition (E:circ_constants) gives
        the opposite sign), then :func:`hydrosleigh.se2.change_of_frame_circulation`.
        """
        kappa = _scalar("kappa", kappa)
        origin = _origin(origin)
        angle = check.real("angle", angle)
        c = self._res.centre
        with _no_overflow("kappa, origin"):
            return change_of_frame_circulation(
                -kappa * c.real, -kappa * c.imag, kappa, origin, angle
            )

    # ---- fields ---------------------------------------------------------------------------
    def inside(self, z) -> np.ndarray:
        """True for points (shape frame) inside the body, where the fields are NaN: the
        winding number of the boundary, with the panels' exact integrals near them, so exact
        at any distance from the boundary (points on it count as outside)."""
        z = _targets("z", z)
        none = np.zeros((self._density.hat.shape[0], 0))
        return self._evaluate(z.ravel(), none, None)[2].reshape(z.shape)

    def _evaluate(self, z: np.ndarray, hat: np.ndarray, mu: np.ndarray | None):
        """``w``, ``dw/dz`` (scaled frame columns) and the inside mask at shape-frame points."""
        size, centre = self.shape.size, self.shape.interior_point
        zeta = (z - centre) / size
        w, dw, winding = self._density.solver.evaluate(zeta, hat, mu)
        return w, dw / size, np.abs(winding - 1.0) < 0.5

    def _modes(self, z_body: np.ndarray):
        """``w`` and ``dw/dz`` of the three Kirchhoff modes and of the unit circulatory flow
        at body points (rows), NaN inside the body."""
        res = self._density
        flat = z_body.ravel()
        w, dw, inside = self._evaluate(flat, res.hat, res.mu)
        t = _columns(self.shape.size, self.shape.interior_point)
        w, dw = w @ t, dw @ t
        offset = flat[~inside] - self.shape.interior_point
        w[~inside, 3] += np.log(offset) / (TWO_PI * 1j)
        dw[~inside, 3] += 1.0 / (TWO_PI * 1j * offset)
        w[inside] = np.nan
        dw[inside] = np.nan
        return w, dw

    def _boundary_values(self):
        """Nodes ``z``, ``dz/du``, weights, ``w`` (the circulatory flow whole) and ``dw/du`` on
        the graded mesh, in the shape frame."""
        res = self._density
        fine = res.solver.fine
        size, centre = self.shape.size, self.shape.interior_point
        w = res.w @ _columns(size, centre)
        rates = fine.derivative(w)
        w[:, 3] += (np.log(fine.z) + math.log(size)) / (TWO_PI * 1j)
        rates[:, 3] += fine.dz / (TWO_PI * 1j * fine.z)
        return centre + size * fine.z, size * fine.dz, fine.weight, w, rates

    @staticmethod
    def _frame(z, pose):
        """Body coordinates of the points, the rotation back to the space frame and its angle."""
        if pose is None:
            return z, 1.0, 0.0
        theta, x, y = _vector("pose", pose, 3)
        turn = complex(math.cos(theta), math.sin(theta))
        return (z - complex(x, y)) / turn, turn, float(theta)

    def complex_potential(self, z, xi, kappa: float = 0.0, pose=None) -> np.ndarray:
        """``w = Phi + i psi`` of the absolute flow at points ``z`` (NaN inside the body).

        Points are in the shape frame, or in the space frame when ``pose = (theta, x, y)``
        places the shape frame there. ``Phi`` of the circulatory part is
        ``kappa arg(z - z_c)/(2 pi)`` plus a single-valued part, ``z_c = shape.interior_point``,
        with the principal branch of the angle measured from the frame's x axis (a cut from
        ``z_c`` along the negative x direction of the body frame, or of the space frame with
        a pose; the space-frame branch is the one whose time derivative enters Bernoulli's
        equation, see :meth:`pressure`)."""
        f = self.field(z, xi, kappa, pose=pose)
        return f.potential + 1j * f.stream_function

    def field(self, z, xi, kappa: float = 0.0, xi_dot=None, rho: float = 1.0, pose=None) -> Field:
        """Every field at the points ``z`` from one evaluation of the boundary sums: see
        :class:`Field` (:meth:`potential`, :meth:`stream_function`, :meth:`velocity` and
        :meth:`pressure` each return one of them). The pressure needs ``xi_dot``; without it
        ``Field.pressure`` is ``None``."""
        z = _targets("z", z)
        coef = self._coefficients(xi, kappa)
        zb, turn, theta = self._frame(z, pose)
        w, dw = self._modes(zb)
        total = w @ coef + coef[3] * theta / TWO_PI
        omega, v1, v2 = coef[:3]
        flat = zb.ravel()
        rigid = v1 * flat.imag - v2 * flat.real - 0.5 * omega * np.abs(flat) ** 2
        pressure = None
        if xi_dot is not None:
            rate = _vector("xi_dot", xi_dot, 3)
            rho = _scalar("rho", rho, positive=True)
            with _no_overflow("xi, xi_dot, kappa, rho"):
                pressure = self._bernoulli(flat, w, dw, coef, rate, rho).reshape(z.shape)
        return Field(
            z=z, pose=None if pose is None else tuple(float(v) for v in _vector("pose", pose, 3)),
            potential=total.real.reshape(z.shape), stream_function=total.imag.reshape(z.shape),
            relative_stream_function=(total.imag - rigid).reshape(z.shape),
            velocity=(np.conj(dw @ coef) * turn).reshape(z.shape), pressure=pressure,
        )  # fmt: skip

    def potential(self, z, xi, kappa: float = 0.0, pose=None) -> np.ndarray:
        """The velocity potential ``Phi`` (see :meth:`complex_potential`)."""
        return self.field(z, xi, kappa, pose=pose).potential

    def stream_function(self, z, xi, kappa: float = 0.0, pose=None, relative: bool = False):
        """The stream function ``psi`` of the absolute flow, or with ``relative=True`` of the
        flow relative to the body, ``psi - (v1 Y - v2 X - omega (X^2 + Y^2)/2)``, which is
        constant on the body (the body is one of its streamlines)."""
        f = self.field(z, xi, kappa, pose=pose)
        return f.relative_stream_function if relative else f.stream_function

    def velocity(self, z, xi, kappa: float = 0.0, pose=None) -> np.ndarray:
        """The fluid velocity ``u + i v`` (in the space frame when a pose is given)."""
        return self.field(z, xi, kappa, pose=pose).velocity

    def pressure(self, z, xi, xi_dot, kappa: float = 0.0, rho: float = 1.0, pose=None):
        """``p - p_inf`` by the unsteady Bernoulli equation, in body coordinates

        .. math:: p - p_\\infty = -\\rho\\Big(\\sum_i \\dot\\xi_i\\phi_i
                  - \\nabla\\Phi\\cdot V_B(X) + \\frac{\\kappa\\omega}{2\\pi}
                  + \\frac{|\\nabla\\Phi|^2}{2}\\Big)

        with ``V_B = (v1 - omega Y, v2 + omega X)`` the velocity of the body point at ``X``.
        The term ``kappa omega/(2 pi)`` is the rate of the branch of ``phi_0`` fixed in the
        body (it makes ``p -> p_inf`` at infinity; it exerts no force or torque).
        """
        return self.field(z, xi, kappa, xi_dot, rho, pose).pressure

    @staticmethod
    def _bernoulli(zb, w, dw, coef, rate, rho):
        omega, v1, v2, kappa = coef
        u = np.conj(dw @ coef)
        body = complex(v1, v2) + 1j * omega * zb
        unsteady = w[:, :3].real @ rate
        return -rho * (
            unsteady - (np.conj(u) * body).real + kappa * omega / TWO_PI + 0.5 * np.abs(u) ** 2
        )

    def force(self, xi, xi_dot, kappa: float = 0.0, rho: float = 1.0) -> np.ndarray:
        """``(torque, F1, F2)`` that the pressure exerts on the body, shape frame (torque
        about the origin): ``F = -oint p n ds``, ``torque = -oint p (X n2 - Y n1) ds``, by the
        Gauss rule on the graded mesh.

        Spectrally accurate on smooth boundaries and on foils with their Kutta circulation;
        where the velocity is singular (a convex corner, a trailing edge without the Kutta
        circulation) the pressure is barely integrable or not at all, and the sum converges
        slowly. See ``docs/fluid.md``.
        """
        rho = _scalar("rho", rho, positive=True)
        coef = self._coefficients(xi, kappa)
        rate = _vector("xi_dot", xi_dot, 3)
        z, dz, weight, w, rates = self._boundary_values()
        # next to a corner the velocity (dw/du)/(dz/du) is a ratio of two vanishing numbers:
        # the nodes of the panels shorter than 1e-9 of the size are left out
        keep = np.abs(dz) * 2.0 > 1e-9 * self.shape.size
        z, dz, weight, w, rates = z[keep], dz[keep], weight[keep], w[keep], rates[keep]
        with _no_overflow("xi, xi_dot, kappa, rho"):
            p = self._bernoulli(z, w, rates / dz[:, None], coef, rate, rho)
            f = 1j * np.sum(p * dz * weight)
            torque = float(np.sum(p * (np.conj(z) * dz).real * weight))
        return np.array([torque, f.real, f.imag])

    def _coefficients(self, xi, kappa) -> np.ndarray:
        omega, v1, v2 = _vector("xi", xi, 3)
        return np.array([omega, v1, v2, _scalar("kappa", kappa)])

    # ---- the Kutta condition ----------------------------------------------------------------
    @cached_property
    def _singular(self) -> np.ndarray:
        if self.shape.trailing_edge is None:
            raise ValueError(
                f"{type(self.shape).__name__} has no sharp trailing edge: the Kutta condition "
                "needs one (a foil)"
            )
        return _singular(self.shape, self._density) @ _columns(
            self.shape.size, self.shape.interior_point
        )

    def kutta_circulation(self, xi) -> float:
        """The circulation ``kappa`` that makes the velocity finite at the trailing edge for
        the body velocity ``xi`` (the Kutta condition). Raises ``ValueError`` for shapes
        without a sharp trailing edge."""
        if self.shape.trailing_edge is None:
            raise ValueError(
                f"{type(self.shape).__name__} has no sharp trailing edge: the Kutta condition "
                "needs one (a foil)"
            )
        coef = self._coefficients(xi, 0.0)
        s = self._singular
        return float((-(s[:3] @ coef[:3]) / s[3]).real)

    # ---- point vortices ---------------------------------------------------------------------
    def _vortex(self, z_vortex):
        zv = _targets("z_vortex", z_vortex)
        if zv.shape != ():
            raise TypeError(f"z_vortex must be one complex number, got shape {zv.shape}")
        zv = complex(zv)
        if self.inside(np.array([zv]))[0]:
            raise ValueError(f"z_vortex must be outside the body, got {zv}")
        solver = self._density.solver
        size, centre = self.shape.size, self.shape.interior_point
        v = (zv - centre) / size
        coarse = solver.panels
        tilde, hat = solver.solve((np.log(np.abs(coarse.z - v)) / TWO_PI)[:, None])
        mu = solver.density(tilde, hat)
        return zv, hat, mu

    def vortex_flow(self, z, z_vortex):
        """``(w, u + i v)`` of the flow of a unit point vortex at ``z_vortex`` (counter-clockwise)
        outside the body, with the body a streamline and no circulation around it:
        ``w = log(z - z_v)/(2 pi i) + w_b`` with ``w_b`` bounded and zero at infinity."""
        z = _targets("z", z)
        zv, hat, mu = self._vortex(z_vortex)
        flat = z.ravel()
        w, dw, inside = self._evaluate(flat, hat, mu)
        far = np.where(inside, zv + 1.0, flat) - zv
        w = w[:, 0] + np.log(far) / (TWO_PI * 1j)
        dw = dw[:, 0] + 1.0 / (TWO_PI * 1j * far)
        w[inside] = np.nan
        dw[inside] = np.nan
        return w.reshape(z.shape), np.conj(dw).reshape(z.shape)


def _singular(shape: Shape, res: _Density) -> np.ndarray:
    """The coefficient of the singular part of the velocity at the trailing edge, for each
    column (three modes, unit circulation; scaled frame); the Kutta condition makes their
    combination vanish.

    At a wedge of interior angle ``tau`` (``0`` for a cusp) it is the coefficient of
    ``(z - z_te)^nu``, ``nu = pi/(2 pi - tau)``, in a least-squares
    fit of ``w`` at points of the fluid within ``0.05 size`` of the edge (five radii, 25
    angles) by the powers ``(z - z_te)^(j nu + k)`` up to 8 (the expansion of a function
    analytic in the wedge's exterior, its branch cut inside the body).
    """
    te = shape.trailing_edge
    nu = math.pi / (2.0 * math.pi - te.angle)
    radius = 0.05
    edge = (te.point - shape.interior_point) / shape.size
    half = math.pi - 0.5 * te.angle  # the fluid's half sector
    rho, arg = np.meshgrid([0.15, 0.3, 0.5, 0.75, 1.0], half * np.linspace(-0.95, 0.95, 25))
    rho, arg = rho.ravel(), arg.ravel()
    points = edge + radius * rho * np.exp(1j * arg) * te.direction
    w, _, winding = res.solver.evaluate(points, res.hat, res.mu)
    fluid = np.abs(winding) < 0.5  # a cambered foil's surface can cross the sector
    w, rho, arg = w[fluid], rho[fluid], arg[fluid]
    w[:, 3] += np.log(points[fluid]) / (TWO_PI * 1j)
    exponents = sorted(
        {round(j * nu + k, 12) for j in range(12) for k in range(6) if j * nu + k <= 6.0}
    )
    basis = np.column_stack([rho**a * np.exp(1j * a * arg) for a in exponents])
    coef, *_ = np.linalg.lstsq(basis, w, rcond=None)
    return coef[exponents.index(round(nu, 12))]
