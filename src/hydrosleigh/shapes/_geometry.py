"""Boundaries as counter-clockwise chains of smooth arcs, and what every shape derives from
them: area, centroid, second moments, mass properties, points for drawing, point location and
an interior point. Also the checks that every constructor runs (numpy only).

Points are complex numbers ``z = x + i y`` in the shape frame.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from hydrosleigh import _validate as check

__all__ = ["Arc", "MassProperties", "Shape", "TrailingEdge"]

_GAUSS = np.polynomial.legendre.leggauss(16)
_GRADED = 2.0 ** -np.arange(1, 40)
# Gauss-Legendre panels on every arc: 32 uniform ones, refined geometrically towards both ends
# (an arc can be singular there, like z - z_te ~ s^n at a Karman-Trefftz trailing edge) and
# split at the arc's breaks
_PANEL_ENDS = np.union1d(np.linspace(0.0, 1.0, 33), np.concatenate([_GRADED, 1.0 - _GRADED]))


@dataclass(frozen=True, eq=False)
class Arc:
    """One smooth piece of a boundary, parametrised by ``s`` in ``[0, 1]``.

    Parameters
    ----------
    evaluate
        ``evaluate(s) -> (z, dz/ds, d2z/ds2)``, complex arrays of the shape of ``s``.
    breaks
        Parameters inside ``(0, 1)`` where the arc is less smooth than elsewhere (the knots of
        a spline); quadratures put panel ends there.
    relative
        Optional ``relative(x, at_end)``: ``z(x) - z(0)``, or ``z(1 - x) - z(1)`` when
        ``at_end``, accurate to rounding relative to itself for small ``x``. Close to a corner
        or a cusp, points in absolute coordinates lose the digits that the distance between
        the two sides needs; the flow solver uses these offsets instead.
    analytic
        True when ``evaluate`` (and ``relative``) are analytic in ``s`` on a strip around
        ``[0, 1]`` and accept complex ``s``: the flow solver then continues the arc off the
        real axis to correct its quadrature where two parts of the boundary come close.
    """

    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
    breaks: tuple[float, ...] = ()
    relative: Callable[[np.ndarray, bool], np.ndarray] | None = None
    analytic: bool = False


@dataclass(frozen=True)
class MassProperties:
    """Mass, moment of inertia about the centroid and centroid of a uniform body."""

    mass: float
    inertia: float
    centroid: complex


@dataclass(frozen=True)
class TrailingEdge:
    """A sharp trailing edge: where a Kutta condition can be imposed.

    Attributes
    ----------
    point
        Its position.
    arc, s
        It is the start of arc ``arc`` (``s = 0``) and the end of the arc before it.
    angle
        Interior angle of the wedge, in ``[0, pi)``; ``0`` is a cusp.
    direction
        Unit complex number along the bisector of the wedge, pointing out of the body.
    """

    point: complex
    arc: int
    s: float
    angle: float
    direction: complex


class Shape:
    """Geometry shared by every shape: a closed counter-clockwise chain of smooth arcs.

    Subclasses are frozen dataclasses that define :attr:`arcs` and set ``reoriented``.
    Consecutive arcs meet at corners; a shape with :attr:`periodic` true is one smooth
    periodic arc and has no corner.
    """

    reoriented: bool

    @property
    def arcs(self) -> tuple[Arc, ...]:
        """The arcs, counter-clockwise; arc ``k`` ends where arc ``k + 1`` starts."""
        raise NotImplementedError

    @property
    def periodic(self) -> bool:
        """True when the boundary is one periodic arc, analytic (or at least smooth) in its
        parameter, without a corner (``z'`` may vanish at a cusp of an analytic arc)."""
        return False

    @property
    def trailing_edge(self) -> TrailingEdge | None:
        """The sharp trailing edge of a foil, ``None`` for other shapes."""
        return None

    # ---- integrals over the body, by Green's theorem on the boundary ------------------------
    @cached_property
    def _arc_quadratures(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """For each arc, points ``z`` and weights ``dz`` of a composite Gauss-Legendre rule."""
        x, w = _GAUSS
        out = []
        for arc in self.arcs:
            ends = np.union1d(_PANEL_ENDS, arc.breaks)
            a, b = ends[:-1, None], ends[1:, None]
            z, dz, _ = arc.evaluate((0.5 * (a + b) + 0.5 * (b - a) * x).ravel())
            out.append((z, dz * (0.5 * (b - a) * w).ravel()))
        return out

    @cached_property
    def _boundary_quadrature(self) -> tuple[np.ndarray, np.ndarray]:
        """Points ``z`` and weights ``dz`` of the rule on the whole boundary."""
        pieces = self._arc_quadratures
        return np.concatenate([p[0] for p in pieces]), np.concatenate([p[1] for p in pieces])

    @cached_property
    def _moments(self) -> tuple[float, complex, np.ndarray]:
        z, dz = self._boundary_quadrature
        x, y = z.real, z.imag
        dx, dy = dz.real, dz.imag
        area = float(np.sum(x * dy))
        first = complex(np.sum(0.5 * x * x * dy), -np.sum(0.5 * y * y * dx))
        xx = float(np.sum(x**3 * dy) / 3.0)
        yy = float(-np.sum(y**3 * dx) / 3.0)
        xy = float(np.sum(0.5 * x * x * y * dy))
        return area, first, np.array([[xx, xy], [xy, yy]])

    @property
    def area(self) -> float:
        """Area of the body (> 0)."""
        return self._moments[0]

    @property
    def centroid(self) -> complex:
        """Centroid (centre of area)."""
        return self._moments[1] / self._moments[0]

    @property
    def second_moments(self) -> np.ndarray:
        """``[[int x^2, int x y], [int x y, int y^2]] dA`` about the origin of the shape frame."""
        return self._moments[2].copy()

    def mass_properties(self, density: float) -> MassProperties:
        """Mass, moment of inertia about the centroid and centroid of a uniform body.

        .. math:: m = \\varrho S,\\qquad I = \\varrho\\int (x^2 + y^2)\\,dA - m|c|^2
        """
        density = check.positive("density", density)
        mass = density * self.area
        c = self.centroid
        inertia = density * float(np.trace(self._moments[2])) - mass * abs(c) ** 2
        return MassProperties(mass=mass, inertia=inertia, centroid=c)

    # ---- points ---------------------------------------------------------------------------
    @cached_property
    def _arc_lengths(self) -> np.ndarray:
        return np.array([np.sum(np.abs(dz)) for _, dz in self._arc_quadratures])

    @property
    def perimeter(self) -> float:
        """Length of the boundary."""
        return float(self._arc_lengths.sum())

    def outline(self, n: int = 512) -> np.ndarray:
        """``n`` points of the boundary, counter-clockwise, for drawing (the first is not
        repeated at the end). Every corner is one of the points."""
        n = check.count("n", n, minimum=3 * len(self.arcs))
        lengths = self._arc_lengths
        counts = _largest_remainder(n, lengths / lengths.sum(), minimum=3)
        pieces = []
        for arc, m in zip(self.arcs, counts, strict=True):
            pieces.append(arc.evaluate(np.arange(m) / m)[0])
        return np.concatenate(pieces)

    @property
    def _resolution(self) -> int:
        """Number of points of the polygon that checks and point location use."""
        breaks = sum(len(a.breaks) for a in self.arcs)
        return max(2048, 4 * breaks, 64 * len(self.arcs))

    @cached_property
    def _polygon(self) -> np.ndarray:
        """A dense polygon of the boundary."""
        return self.outline(self._resolution)

    @cached_property
    def size(self) -> float:
        """Half the diagonal of the bounding box: the length scale of the shape."""
        p = self._polygon
        return 0.5 * math.hypot(np.ptp(p.real), np.ptp(p.imag))

    def contains(self, z) -> np.ndarray:
        """True for points inside the body (crossing number of a dense polygon; points within
        about ``1e-7 * size`` of a curved boundary may go either way)."""
        z = np.asarray(z, dtype=complex)
        return _inside_polygon(z.ravel(), self._polygon).reshape(z.shape)

    def distance(self, z) -> np.ndarray:
        """Distance from points to the boundary (to a dense polygon of it)."""
        z = np.asarray(z, dtype=complex)
        return _distance_to_polygon(z.ravel(), self._polygon).reshape(z.shape)

    @cached_property
    def interior_point(self) -> complex:
        """A point well inside the body: about the farthest from the boundary of three
        successively finer grids (on a polygon of at most 512 points of the boundary)."""
        poly = self._polygon[:: max(1, self._polygon.size // 512)]
        lo = complex(poly.real.min(), poly.imag.min())
        reach = complex(poly.real.max(), poly.imag.max()) - lo
        centre, best = lo + 0.5 * reach, None
        grid = np.linspace(-0.5, 0.5, 25)
        for _ in range(3):
            cand = (centre + reach.real * grid[None, :] + 1j * reach.imag * grid[:, None]).ravel()
            cand = cand[_inside_polygon(cand, poly)]
            if cand.size:
                best = cand[np.argmax(_distance_to_polygon(cand, poly))]
                centre, reach = best, reach / 6.0
        if best is None:
            raise ValueError(f"{type(self).__name__}: found no interior point (too thin)")
        return complex(best)

    # ---- checks run by the constructors ----------------------------------------------------
    def _check_boundary(self) -> None:
        """Finite, non-zero area, not self-intersecting (ValueError otherwise)."""
        poly = self._polygon
        if not np.all(np.isfinite(poly)):
            raise ValueError(f"{type(self).__name__}: the boundary has non-finite points")
        scale = 0.5 * math.hypot(np.ptp(poly.real), np.ptp(poly.imag))
        if not self.area > 1e-12 * scale * scale:
            raise ValueError(f"{type(self).__name__}: the shape has zero area")
        if self_intersects(poly):
            raise ValueError(f"{type(self).__name__}: the boundary intersects itself")


# ---- helpers shared by the shapes ------------------------------------------------------------
def _largest_remainder(n: int, fractions: np.ndarray, minimum: int) -> np.ndarray:
    """Integers >= ``minimum`` that sum to ``n``, close to ``n * fractions``."""
    spare = n - minimum * fractions.size
    raw = spare * fractions
    counts = np.floor(raw).astype(int)
    order = np.argsort(counts - raw)
    counts[order[: spare - counts.sum()]] += 1
    return counts + minimum


def points(name: str, value, minimum: int = 3) -> np.ndarray:
    """A sequence of points (pairs ``(x, y)`` or complex numbers) as a complex array."""
    a = check.numbers(name, value, "a sequence of points (x, y) or complex numbers")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must have finite coordinates")
    if a.dtype.kind == "c":
        if a.ndim != 1:
            raise ValueError(f"{name} as complex numbers must be one-dimensional")
        z = a.astype(complex)
    else:
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"{name} must have shape (n, 2), got {a.shape}")
        z = a[:, 0].astype(float) + 1j * a[:, 1].astype(float)
    if z.size < minimum:
        raise ValueError(f"{name} needs at least {minimum} points, got {z.size}")
    scale = float(np.max(np.abs(z - z.mean())))
    gaps = np.abs(np.diff(z, append=z[:1]))
    if scale == 0.0 or np.any(gaps <= 1e-12 * scale):
        k = int(np.argmin(gaps))
        raise ValueError(
            f"{name} has coincident consecutive points (index {k} and {(k + 1) % z.size}; the "
            "last point is followed by the first: do not repeat it)"
        )
    if scale > 1e50:
        raise ValueError(f"{name} has coordinates too large (|z| <= 1e50)")
    centred = np.column_stack([z.real, z.imag]) - [z.real.mean(), z.imag.mean()]
    spread = np.linalg.svd(centred, compute_uv=False)
    if spread[-1] <= 1e-12 * spread[0]:
        raise ValueError(f"{name}: the points are collinear (zero area)")
    return z


def signed_area(polygon: np.ndarray) -> float:
    """Shoelace area, positive for a counter-clockwise polygon."""
    z = polygon - polygon.mean()
    return 0.5 * float(np.sum((np.conj(z) * np.roll(z, -1)).imag))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (np.conj(a) * b).imag


def self_intersects(polygon: np.ndarray) -> bool:
    """True if two edges of the closed polygon meet other than at a shared vertex.

    Sweep over edges sorted by their smallest x; only pairs whose x-ranges overlap are tested
    (touching counts; adjacent edges count when they fold back onto each other).
    """
    a = polygon
    b = np.roll(polygon, -1)
    n = a.size
    # adjacent edges folding back: a spike
    u, v = a - b, np.roll(b, -1) - b
    if np.any((_cross(u, v) == 0.0) & ((np.conj(u) * v).real > 0.0)):
        return True
    xmin = np.minimum(a.real, b.real)
    xmax = np.maximum(a.real, b.real)
    order = np.argsort(xmin)
    xs = xmin[order]
    stop = np.searchsorted(xs, xmax[order], side="right")
    counts = stop - np.arange(n) - 1
    i = np.repeat(np.arange(n), counts)
    offsets = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    j = i + 1 + offsets
    p, q = order[i], order[j]
    adjacent = ((p - q) % n == 1) | ((q - p) % n == 1)
    p, q = p[~adjacent], q[~adjacent]
    ymin_p, ymax_p = np.minimum(a[p].imag, b[p].imag), np.maximum(a[p].imag, b[p].imag)
    ymin_q, ymax_q = np.minimum(a[q].imag, b[q].imag), np.maximum(a[q].imag, b[q].imag)
    keep = (ymin_p <= ymax_q) & (ymin_q <= ymax_p)
    p, q = p[keep], q[keep]
    d1 = _cross(b[p] - a[p], a[q] - a[p])
    d2 = _cross(b[p] - a[p], b[q] - a[p])
    d3 = _cross(b[q] - a[q], a[p] - a[q])
    d4 = _cross(b[q] - a[q], b[p] - a[q])
    return bool(np.any((d1 * d2 <= 0.0) & (d3 * d4 <= 0.0)))


def _inside_polygon(z: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Crossing-number test of the points ``z`` against a closed polygon."""
    from hydrosleigh.shapes._kernels import inside_polygon

    return inside_polygon(np.ascontiguousarray(z, complex), np.ascontiguousarray(polygon, complex))


def _distance_to_polygon(z: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance from each point to the closed polygon's edges."""
    from hydrosleigh.shapes._kernels import distance_to_polygon

    return distance_to_polygon(np.ascontiguousarray(z, complex),
                               np.ascontiguousarray(polygon, complex))  # fmt: skip
