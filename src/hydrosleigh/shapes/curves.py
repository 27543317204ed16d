"""Ellipses, polygons, Fourier curves and measured outlines (closed by a periodic spline)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.shapes._geometry import Arc, Shape, points, self_intersects, signed_area

__all__ = ["Ellipse", "FourierCurve", "Outline", "Polygon"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class Ellipse(Shape):
    """The ellipse ``(x/A)^2 + (y/B)^2 <= 1``: centre at the origin, major axis along x.

    Parameters
    ----------
    A, B
        Semi-axes, ``A >= B > 0`` (``A == B`` is a circle).
    """

    A: float
    B: float
    reoriented: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "A", check.length("A", self.A))  # the size: no underflow
        object.__setattr__(self, "B", check.positive("B", self.B))
        if self.A < self.B:
            raise ValueError(
                f"A must be >= B (A is the major semi-axis), got A={self.A}, B={self.B}"
            )
        if self.B < 1e-100 * self.A:
            raise ValueError("A, B: need B >= 1e-100 A")

    @property
    def periodic(self) -> bool:
        return True

    @property
    def interior_point(self) -> complex:
        """The centre."""
        return 0j

    @cached_property
    def _moments(self) -> tuple[float, complex, np.ndarray]:
        """In closed form: area ``pi A B``, centroid 0, ``int x^2 dA = pi A^3 B / 4``."""
        A, B = self.A, self.B
        return math.pi * A * B, 0j, np.diag([math.pi * A**3 * B / 4, math.pi * A * B**3 / 4])

    @property
    def arcs(self) -> tuple[Arc, ...]:
        A, B = self.A, self.B

        def evaluate(s):
            angle = TWO_PI * np.asarray(s)
            cos, sin = np.cos(angle), np.sin(angle)
            z = A * cos + 1j * B * sin
            return z, TWO_PI * (-A * sin + 1j * B * cos), -(TWO_PI**2) * z

        return (Arc(evaluate, analytic=True),)


@dataclass(frozen=True, eq=False)
class Polygon(Shape):
    """A simple polygon; every vertex is a corner.

    Parameters
    ----------
    vertices
        At least three points, as pairs ``(x, y)`` or complex numbers, in order around the
        polygon (the first is not repeated at the end). A clockwise polygon is reversed and
        ``reoriented`` is set.
    """

    vertices: np.ndarray
    reoriented: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        z = points("vertices", self.vertices)
        area = signed_area(z)
        if self_intersects(z):
            raise ValueError("vertices: the polygon intersects itself")
        if abs(area) <= 1e-12 * float(np.max(np.abs(z - z.mean()))) ** 2:
            raise ValueError("vertices: the polygon has zero area")
        if area < 0.0:
            z = z[::-1].copy()
            object.__setattr__(self, "reoriented", True)
        z.setflags(write=False)
        object.__setattr__(self, "vertices", z)  # the boundary itself, checked above

    @property
    def arcs(self) -> tuple[Arc, ...]:
        z = self.vertices
        return tuple(_segment(a, b) for a, b in zip(z, np.roll(z, -1), strict=True))

    # exact for straight edges, O(n): a 20 000-gon is built in milliseconds, not seconds
    @cached_property
    def _polygon(self) -> np.ndarray:
        """The vertices: the boundary itself, for the checks and point location."""
        return self.vertices

    @cached_property
    def _arc_lengths(self) -> np.ndarray:
        return np.abs(np.roll(self.vertices, -1) - self.vertices)

    @cached_property
    def _moments(self) -> tuple[float, complex, np.ndarray]:
        """Green's theorem edge by edge, exactly: with ``c = x0 y1 - x1 y0`` per edge,
        ``S = sum c / 2``, ``int x dA = sum (x0 + x1) c / 6``,
        ``int x^2 dA = sum c (x0^2 + x0 x1 + x1^2) / 12``,
        ``int x y dA = sum c (x0 y1 + 2 x0 y0 + 2 x1 y1 + x1 y0) / 24``."""
        x0, y0 = self.vertices.real, self.vertices.imag
        x1, y1 = np.roll(x0, -1), np.roll(y0, -1)
        c = x0 * y1 - x1 * y0
        first = complex(np.sum((x0 + x1) * c) / 6.0, np.sum((y0 + y1) * c) / 6.0)
        xx = float(np.sum(c * (x0 * x0 + x0 * x1 + x1 * x1)) / 12.0)
        yy = float(np.sum(c * (y0 * y0 + y0 * y1 + y1 * y1)) / 12.0)
        xy = float(np.sum(c * (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0)) / 24.0)
        return float(np.sum(c) / 2.0), first, np.array([[xx, xy], [xy, yy]])


def _segment(a: complex, b: complex) -> Arc:
    def evaluate(s):
        s = np.asarray(s, dtype=float)
        return a + (b - a) * s, np.full(s.shape, b - a, dtype=complex), np.zeros(s.shape, complex)

    def relative(x, at_end):
        return (a - b if at_end else b - a) * np.asarray(x, dtype=float)

    return Arc(evaluate, relative=relative)


@dataclass(frozen=True, eq=False)
class FourierCurve(Shape):
    """The smooth closed curve ``z(t) = sum_k c_k exp(i k t)``, ``0 <= t < 2 pi``.

    Parameters
    ----------
    modes
        The coefficients, as a mapping ``{k: c_k}`` (``k`` an integer, ``c_k`` a complex
        number) or as rows ``[k, Re c_k, Im c_k]``. A curve traced clockwise is reversed
        (``k -> -k``) and ``reoriented`` is set. The curve must be regular (``z' != 0``) and
        simple.
    """

    modes: tuple[tuple[int, complex], ...]
    reoriented: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        modes = _fourier_modes(self.modes)
        k = np.array([m[0] for m in modes])
        c = np.array([m[1] for m in modes])
        area = math.pi * float(np.sum(k * np.abs(c) ** 2))
        radius = float(np.sum(np.abs(c[k != 0])))
        if abs(area) <= 1e-12 * radius * radius:
            raise ValueError("modes: the curve has zero area")
        if area < 0.0:
            modes = tuple(sorted((-kk, cc) for kk, cc in modes))
            object.__setattr__(self, "reoriented", True)
        object.__setattr__(self, "modes", modes)
        t = TWO_PI * np.arange(self._resolution) / self._resolution
        speed = np.abs(self.arcs[0].evaluate(t / TWO_PI)[1])
        if speed.min() <= 1e-9 * speed.max():
            raise ValueError("modes: the curve is not regular (z'(t) = 0 somewhere: a cusp)")
        self._check_boundary()

    @property
    def _resolution(self) -> int:
        return max(2048, 64 * max(abs(k) for k, _ in self.modes))

    @property
    def periodic(self) -> bool:
        return True

    @property
    def arcs(self) -> tuple[Arc, ...]:
        k = np.array([m[0] for m in self.modes], dtype=float)
        c = np.array([m[1] for m in self.modes])

        def evaluate(s):
            e = np.exp(1j * TWO_PI * np.multiply.outer(np.asarray(s), k))
            ik = 1j * TWO_PI * k
            return e @ c, e @ (ik * c), e @ (ik * ik * c)

        return (Arc(evaluate, analytic=True),)


def _fourier_modes(value) -> tuple[tuple[int, complex], ...]:
    """``{k: c}`` or rows ``[k, re, im]`` as sorted ``((k, c), ...)``; validated."""
    if isinstance(value, Mapping):
        items = list(value.items())
    else:
        try:
            rows = check.reals("modes", value)
        except (TypeError, ValueError):
            raise TypeError("modes must be a mapping {k: c_k} or rows [k, re, im] of real "
                            "numbers") from None  # fmt: skip
        if rows.ndim != 2 or rows.shape[1] != 3:
            raise ValueError(f"modes as rows must have shape (n, 3), got {rows.shape}")
        items = [(r[0], complex(r[1], r[2])) for r in rows]
    out = {}
    for k, c in items:
        if isinstance(k, bool) or not isinstance(k, int | np.integer | float | np.floating):
            raise TypeError(f"modes: k must be an integer, got {k!r}")
        if not math.isfinite(k) or k != int(k):
            raise ValueError(f"modes: k must be an integer, got {k!r}")
        c = check.complex_number(f"modes: c_{int(k)}", c)
        if abs(c) > 1e50:
            raise ValueError(f"modes: c_{int(k)} is too large (|c| <= 1e50)")
        if int(k) in out:
            raise ValueError(f"modes: k = {int(k)} is given twice")
        if abs(int(k)) > 4096:
            raise ValueError(f"modes: |k| must be <= 4096, got {int(k)}")
        out[int(k)] = c
    if not any(k != 0 and c != 0 for k, c in out.items()):
        raise ValueError("modes: need a non-zero c_k with k != 0")
    return tuple(sorted(out.items()))


@dataclass(frozen=True, eq=False)
class Outline(Shape):
    """Measured points closed by the periodic cubic spline through them.

    The spline is parametrised by chord length (the cumulative distance between consecutive
    points), so it is twice continuously differentiable; it is one periodic arc whose
    ``breaks`` are the points.

    Parameters
    ----------
    points
        At least three points, as pairs ``(x, y)`` or complex numbers, in order around the
        body (the first is not repeated at the end). A clockwise outline is reversed and
        ``reoriented`` is set.
    """

    points: np.ndarray
    reoriented: bool = field(default=False, init=False)
    _spline: tuple = field(default=(), init=False, repr=False)

    def __post_init__(self) -> None:
        z = points("points", self.points)
        if self_intersects(z):
            raise ValueError("points: the polygon through the points intersects itself")
        if signed_area(z) < 0.0:
            z = z[::-1].copy()
            object.__setattr__(self, "reoriented", True)
        z.setflags(write=False)
        object.__setattr__(self, "points", z)
        object.__setattr__(self, "_spline", _periodic_spline(z))
        self._check_boundary()

    @property
    def periodic(self) -> bool:
        return True

    @property
    def arcs(self) -> tuple[Arc, ...]:
        z = self.points
        knots, h, second = self._spline
        length = knots[-1]
        nxt = np.roll(z, -1)
        second_next = np.roll(second, -1)
        slope = (nxt - z) / h - h * (2.0 * second + second_next) / 6.0
        jump = (second_next - second) / h

        def evaluate(s):
            sigma = np.clip(np.asarray(s, dtype=float), 0.0, 1.0) * length
            k = np.clip(np.searchsorted(knots, sigma, side="right") - 1, 0, z.size - 1)
            tau = sigma - knots[k]
            value = z[k] + tau * (slope[k] + tau * (0.5 * second[k] + tau * jump[k] / 6.0))
            d1 = slope[k] + tau * (second[k] + 0.5 * tau * jump[k])
            d2 = second[k] + tau * jump[k]
            return value, length * d1, length * length * d2

        return (Arc(evaluate, breaks=tuple(knots[1:-1] / length)),)


def _periodic_spline(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knots (cumulative chord length, from 0 to the total), chord lengths and the second
    derivatives of the periodic cubic spline through ``z``."""
    h = np.abs(np.roll(z, -1) - z)
    knots = np.concatenate([[0.0], np.cumsum(h)])
    slope = (np.roll(z, -1) - z) / h
    rhs = 6.0 * (slope - np.roll(slope, 1))
    h_prev = np.roll(h, 1)
    second = _solve_cyclic_tridiagonal(h_prev, 2.0 * (h_prev + h), h, rhs)
    return knots, h, second


def _solve_cyclic_tridiagonal(lower, diag, upper, rhs):
    """Solve the cyclic tridiagonal system ``lower[k] x[k-1] + diag[k] x[k] + upper[k] x[k+1]
    = rhs[k]`` (indices mod n) by the Thomas algorithm and the Sherman-Morrison formula.

    The matrix must be strictly diagonally dominant (no pivoting).
    """
    n = diag.size
    gamma = -diag[0]
    d = diag.astype(float).copy()
    d[0] -= gamma
    d[-1] -= lower[0] * upper[-1] / gamma
    u = np.zeros(n)
    u[0], u[-1] = gamma, upper[-1]
    x = _thomas(lower, d, upper, rhs.astype(complex))
    q = _thomas(lower, d, upper, u.astype(complex))
    beta = lower[0] / gamma
    return x - q * ((x[0] + beta * x[-1]) / (1.0 + q[0] + beta * q[-1]))


def _thomas(lower, diag, upper, rhs):
    """Tridiagonal solve (the cyclic corners excluded)."""
    n = diag.size
    c = np.empty(n)
    d = np.empty(n, dtype=complex)
    c[0] = upper[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for k in range(1, n):
        m = diag[k] - lower[k] * c[k - 1]
        c[k] = upper[k] / m
        d[k] = (rhs[k] - lower[k] * d[k - 1]) / m
    x = np.empty(n, dtype=complex)
    x[-1] = d[-1]
    for k in range(n - 2, -1, -1):
        x[k] = d[k] - c[k] * x[k + 1]
    return x
