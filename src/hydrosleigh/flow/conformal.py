"""Exterior conformal maps ``z = f(zeta)`` from ``|zeta| > 1`` onto the fluid around a body.

A map is the fluid's geometry for point vortices: it carries the exterior's Green's function
(the images at ``1/conj(zeta)``), Routh's correction of a vortex's own velocity, the inverse
map and the Kirchhoff potentials with the added inertia. Every map offers ``f(zeta)``,
``derivative(zeta, order)`` (orders 0, 1, 2), ``c``, ``a0``, :meth:`ExteriorMap.inverse` and
``error`` (the boundary mismatch it reached). :meth:`ConformalMap.from_shape` builds one for
any :class:`hydrosleigh.shapes.Shape`: in closed form for the ellipse and the
Joukowski/Karman-Trefftz foils, by Wegmann's method for smooth curves, a Schwarz-Christoffel
map for polygons, a Karman-Trefftz factor and Wegmann's method for NACA sections. Method and
accuracy: ``docs/fluid.md`` (Conformal maps).
"""

from __future__ import annotations

import cmath
import math
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from hydrosleigh.flow.potential import ConvergenceError
from hydrosleigh.shapes import Ellipse, KarmanTrefftzFoil, Polygon, Shape
from hydrosleigh.shapes._geometry import _distance_to_polygon, _inside_polygon, signed_area

__all__ = [
    "ConformalMap",
    "ExteriorMap",
    "KarmanTrefftzMap",
    "SchwarzChristoffelMap",
    "TrailingEdgeMap",
]

TWO_PI = 2.0 * math.pi
_INVERSE_TOL = 1e-12  # |f(zeta) - z| <= this * (|c| + |z - a0|) after inverse
_FAR = 4.0  # where |z - a0| > _FAR |c| the Newton start (z - a0)/c is good
_BLOCK = 256  # coefficients summed at a time by ConformalMap.derivative
_CROWDED = 1e-200  # prevertex gaps below this are merged (Schwarz-Christoffel's crowding)
_TAIL = 1e-10  # the largest share of the added inertia a map's series may leave out


def _points(name: str, z) -> np.ndarray:
    """Complex points, finite (ValueError naming ``name`` otherwise)."""
    try:
        a = np.asarray(z, dtype=complex)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be complex numbers, got {z!r}") from None
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {a[~np.isfinite(a)].ravel()[:3]}")
    return a


class ExteriorMap:
    """What every exterior map shares: the inverse, the Green's function, Routh's correction,
    the Kirchhoff potentials and the added inertia, from ``f``, ``f'``, ``f''``, ``c``, ``a0``
    and the Laurent coefficients :meth:`laurent`.

    Subclasses define :meth:`derivative`, :attr:`c`, :attr:`a0` and :meth:`laurent`.

    Attributes
    ----------
    error
        The largest distance between ``f(e^{it})`` and the body's boundary, relative to the
        body's size (``shape.size``), measured at points between those the map was fitted on;
        0 for a map given by its coefficients (it is its own body).
    area
        The body's area where the map knows it exactly (a polygon's), else ``None``.
    """

    error: float = 0.0
    area: float | None = None  # the body's area where known exactly (a polygon's)
    _truncated = True  # laurent() cuts an infinite series (not a map given by coefficients)

    @property
    def c(self) -> complex:
        """The leading coefficient: ``f(zeta) ~ c zeta`` at infinity (``|c|`` is the body's
        logarithmic capacity)."""
        raise NotImplementedError

    @property
    def a0(self) -> complex:
        """The conformal centre: ``f(zeta) = c zeta + a0 + O(1/zeta)``."""
        raise NotImplementedError

    def derivative(self, zeta, order: int = 1):
        """The ``order``-th derivative of ``f`` at ``zeta`` (``order = 0``: ``f`` itself)."""
        raise NotImplementedError

    def laurent(self) -> np.ndarray:
        """Laurent coefficients ``(c, a0, a_1, a_2, ...)`` of ``f``, as many as its accuracy
        needs."""
        raise NotImplementedError

    def __call__(self, zeta):
        """``f(zeta)``."""
        return self.derivative(zeta, 0)

    # ---- the inverse ------------------------------------------------------------------------
    @cached_property
    def _seeds(self) -> tuple[cKDTree, np.ndarray, np.ndarray, float]:
        """Newton starts: a polar grid of ``1 < |zeta| <= _FAR`` and its image (off the
        circle, where ``f'`` may vanish); the polygon of 4096 points of the boundary and how
        far the boundary strays from it (its sag, measured at the mid-angles)."""
        radius = np.geomspace(1.001, _FAR, 33)
        angle = TWO_PI * (np.arange(512) + 0.5) / 512
        zeta = (radius[:, None] * np.exp(1j * angle)[None, :]).ravel()
        z = self(zeta)
        ring = self(np.exp(1j * np.pi * np.arange(8192) / 4096))
        polygon, middle = ring[::2], ring[1::2]
        sag = float(np.abs(middle - 0.5 * (polygon + np.roll(polygon, -1))).max())
        return cKDTree(np.column_stack([z.real, z.imag])), zeta, polygon, sag

    def inverse(self, z):
        """The exterior point ``zeta``, ``|zeta| >= 1``, with ``f(zeta) = z`` (vectorised).

        Newton's method from the nearest point of a polar grid (then from the next nearest
        ones, where it fails), damped so that ``|f - z|`` decreases and kept in ``|zeta| >=
        1``; converged when ``|f(zeta) - z| <= 1e-12 (|c| + |z - a0|)``. A point inside the
        body (it has no exterior preimage) raises ``ValueError`` naming ``z``; a point on the
        boundary, to the map's ``error``, gives ``|zeta| = 1``.
        """
        z = _points("z", z)
        flat = z.ravel()
        tree, seeds, polygon, sag = self._seeds
        deep = _inside_polygon(flat, polygon)
        deep[deep] = _distance_to_polygon(flat[deep], polygon) > 2.0 * sag + 1e-12 * abs(self.c)
        if np.any(deep):
            self._refuse(flat, np.flatnonzero(deep)[0], None)
        scale = abs(self.c) + np.abs(flat - self.a0)
        zeta = (flat - self.a0) / self.c
        near = np.flatnonzero(np.abs(zeta) < _FAR)
        order = tree.query(np.column_stack([flat[near].real, flat[near].imag]), k=6)[1]
        todo = np.ones(flat.size, dtype=bool)
        residual = np.full(flat.size, np.inf + 0j)
        # the boundary is known to error * shape.size <= 2.9 error |c| (the capacity is at
        # least a quarter of the diameter): a point that close to the circle's image is on it
        boundary = 4.0 * self.error * abs(self.c)
        for attempt in range(order.shape[1]):
            start = zeta.copy()
            start[near] = seeds[order[:, attempt]]
            trial, error = self._newton(start[todo], flat[todo])
            better = np.abs(error) < np.abs(residual[todo])
            where = np.flatnonzero(todo)[better]
            zeta[where], residual[where] = trial[better], error[better]
            on = (np.abs(zeta) <= 1.0 + 1e-15) & (np.abs(residual) <= boundary)
            todo = (np.abs(residual) > _INVERSE_TOL * scale) & ~on
            if not np.any(todo):
                return zeta.reshape(z.shape)[()]
        self._refuse(flat, np.flatnonzero(todo)[0], residual)

    @staticmethod
    def _refuse(flat, k, residual):
        how = "" if residual is None else f" (|f(zeta) - z| = {abs(residual[k]):.1e} at best)"
        raise ValueError(
            f"z must be outside the body: z = {flat[k]} (index {k}) has no exterior preimage{how}"
        )

    def _newton(self, zeta, z):
        """Damped Newton for ``f(zeta) = z`` from ``zeta``, kept in ``|zeta| >= 1``; returns
        the iterate and its residual ``f(zeta) - z``."""
        scale = abs(self.c) + np.abs(z - self.a0)
        zeta = np.where(np.abs(zeta) < 1.0, zeta / np.abs(zeta), zeta)
        residual = self(zeta) - z
        for _ in range(60):
            todo = np.abs(residual) > _INVERSE_TOL * scale
            if not np.any(todo):
                break
            step = np.zeros_like(zeta)
            with np.errstate(divide="ignore", invalid="ignore"):
                step[todo] = residual[todo] / self.derivative(zeta[todo], 1)
            step[~np.isfinite(step)] = 0.0
            moved = False
            for _ in range(20):  # halve the step where it does not reduce |f - z|
                live = np.flatnonzero(step)
                if not live.size:
                    break
                trial = zeta[live] - step[live]
                trial = np.where(np.abs(trial) < 1.0, trial / np.abs(trial), trial)
                new = self(trial) - z[live]
                better = np.abs(new) < np.abs(residual[live])
                zeta[live[better]], residual[live[better]] = trial[better], new[better]
                step[live[better]] = 0.0
                step[live[~better]] *= 0.5
                moved = moved or bool(np.any(better))
            if not moved:
                break
        return zeta, residual

    # ---- point vortices ---------------------------------------------------------------------
    def green(self, z, z0):
        """The exterior's Green's function ``G(z, z0) = log|(zeta - zeta0)/(zeta conj(zeta0)
        - 1)| / (2 pi)`` with ``zeta = f^-1(z)``: zero on the body, symmetric, ``G ~ log|z -
        z0|/(2 pi)`` at ``z0`` (``Laplacian G = delta``), bounded at infinity. The stream
        function of a vortex of strength ``Gamma`` at ``z0`` (counter-clockwise positive) with
        its image at ``1/conj(zeta0)``, the body a streamline ``psi = 0``, is ``-Gamma G``."""
        zeta, zeta0 = self.inverse(z), self.inverse(z0)
        with np.errstate(divide="ignore"):
            return np.log(np.abs(zeta - zeta0) / np.abs(zeta * np.conj(zeta0) - 1.0)) / TWO_PI

    def routh(self, zeta):
        """Routh's correction, per unit strength, of the velocity of a vortex at ``f(zeta)``:
        ``-f''(zeta) / (4 pi i f'(zeta)^2)``.

        Convention: ``u - i v`` of a vortex of strength ``Gamma`` (counter-clockwise positive)
        at ``z0 = f(zeta0)`` is ``dW/dzeta / f'(zeta0) + Gamma * routh(zeta0)``, where ``W`` is
        the complex potential in the ``zeta`` plane without the vortex's own
        ``Gamma log(zeta - zeta0)/(2 pi i)`` (images, other vortices, the body's motion).
        """
        d1, d2 = self.derivative(zeta, 1), self.derivative(zeta, 2)
        return -d2 / (4j * math.pi * d1 * d1)

    def vortex_velocity(self, z0, strength: float = 1.0, circulation: float = 0.0):
        """``u + i v`` of a point vortex at ``z0`` (vectorised) beside the body at rest, with
        ``circulation`` around the body (a contour around the body, not the vortex): the image
        ``-strength`` at ``1/conj(zeta0)``, ``circulation + strength`` at ``zeta = 0``, and
        :meth:`routh`."""
        zeta = self.inverse(z0)
        image = 1.0 / np.conj(zeta)
        dw = (-strength / (zeta - image) + (circulation + strength) / zeta) / (TWO_PI * 1j)
        return np.conj(dw / self.derivative(zeta, 1) + strength * self.routh(zeta))

    # ---- Kirchhoff potentials and added inertia ----------------------------------------------
    def _inertia_series(self) -> np.ndarray:
        """The Laurent coefficients the Kirchhoff potentials are summed from."""
        return self.laurent()

    @cached_property
    def _kirchhoff(self) -> np.ndarray:
        """Rows ``e`` (modes omega, v1, v2) of ``w = sum_{n>=1} e[n] zeta^-n``."""
        a = self._inertia_series()
        c, tail = a[0], a[2:]
        m = a.size
        e = np.zeros((3, m), dtype=complex)
        # v1: psi = Y = Im f; on |zeta| = 1, Im(c zeta) = Im(-conj(c)/zeta)
        e[1, 1 : m - 1] = tail
        e[1, 1] -= np.conj(c)
        # v2: psi = -X = Im(-i f)
        e[2] = -1j * e[1]
        e[2, 1] = -1j * (tail[0] + np.conj(c))
        # omega: psi = -|f|^2/2, |f|^2 = sum_n F_n zeta^n on |zeta| = 1 with
        # F_-n = sum_j a_(j+n) conj(a_j) (a_j multiplies zeta^(1-j)); w = -i sum F_-n zeta^-n
        size = 1 << (2 * m - 1).bit_length()
        spectrum = np.fft.fft(a, size)
        e[0, 1:] = -1j * np.fft.ifft(spectrum * np.conj(spectrum))[1:m]
        return e

    def kirchhoff(self, zeta, derivative: bool = False) -> np.ndarray:
        """The complex potentials ``w_omega, w_1, w_2`` (last axis) of the body's unit
        rotation and translations (Kirchhoff; the body a streamline of the relative flow, no
        circulation, ``w -> 0`` at infinity), at exterior points ``zeta``; or ``dw/dzeta``."""
        zeta = _points("zeta", zeta)
        e = self._kirchhoff
        n = np.arange(e.shape[1])
        flat = zeta.ravel()
        out = np.empty((flat.size, 3), dtype=complex)
        chunk = max(1, (1 << 20) // n.size)  # points at a time: at most 2^20 powers
        for start in range(0, flat.size, chunk):
            z = flat[start : start + chunk, None]
            w = z**-n
            out[start : start + chunk] = (-n * w / z if derivative else w) @ e.T
        return out.reshape(*zeta.shape, 3)

    def added_inertia(self, rho: float = 1.0) -> np.ndarray:
        """The 3x3 added-inertia tensor (order omega, v1, v2) in the shape frame:
        ``-rho oint phi_i dpsi_j = pi rho sum_n n Re(e_i[n] conj(e_j[n]))``; where the body's
        ``area`` is known exactly (a polygon's) the translational block in closed form,
        ``pi (2|c|^2 -+ 2 Re(c a_1)) - area`` and ``-2 pi Im(c a_1)`` (the series' sum
        ``sum_n n |a_n|^2 = |c|^2 - area/pi``). A ``ConvergenceError`` where the sum's
        terms beyond :meth:`laurent`'s, extrapolated from the power law of its last two
        octaves, exceed ``_TAIL`` of the entries: a polygon's reflex corner of interior angle
        ``(2 - mu) pi`` leaves coefficients like ``k^-(2 + mu)`` (a 40-point star of 322
        degrees: 2% short at 4096 terms)."""
        e = self._kirchhoff
        n = np.arange(e.shape[1])
        tensor = math.pi * ((e * n) @ np.conj(e).T).real
        terms = n * np.abs(e) ** 2
        if self.area is not None:
            c = self.c
            a1 = e[1, 1] + np.conj(c)  # e_1[1] = a_1 - conj(c) (_kirchhoff)
            q = 2.0 * math.pi * c * a1
            mean = 2.0 * math.pi * abs(c) ** 2 - self.area
            tensor[1:, 1:] = [[mean - q.real, -q.imag], [-q.imag, mean + q.real]]
            terms[1:] = 0.0
        if self._truncated:
            # entries scaled by diag(|c|^2, |c|, |c|), relative to the largest: the flow
            # solver's measure of its error (PotentialFlow.error)
            scale = abs(self.c) ** np.array([2.0, 1.0, 1.0])
            root = np.sqrt(math.pi * _series_tail(terms)) / scale  # Cauchy-Schwarz per pair
            share = float(np.max(root) ** 2 / np.max(np.abs(tensor / np.outer(scale, scale))))
            if not share <= _TAIL:
                raise ConvergenceError(
                    f"{self!r}: the added inertia's series leaves out {share:.1e} of the "
                    f"tensor after {e.shape[1]} terms (its coefficients decay too slowly, as "
                    "at a reflex corner); PotentialFlow(shape).added_inertia() solves for it"
                )
        return rho * tensor


class ConformalMap(ExteriorMap):
    """The map ``f(zeta) = c zeta + a0 + sum_{k>=1} a_k zeta^-k`` given by its Laurent
    coefficients ``coefficients = (c, a0, a_1, a_2, ...)``, ``c != 0``.

    ``|c|`` is the body's logarithmic capacity, ``a0`` its conformal centre.
    """

    _truncated = False  # the map is its series: its body's added inertia is the sum

    def __init__(self, coefficients, error: float = 0.0) -> None:
        a = np.asarray(coefficients, dtype=complex).ravel()
        if a.size < 2 or not np.all(np.isfinite(a)):
            raise ValueError(
                f"coefficients must be finite (c, a0, a_1, ...) with at least c and a0, got {a!r}"
            )
        if a[0] == 0:
            raise ValueError("coefficients: the leading coefficient c must be nonzero")
        self.coefficients = a
        self.error = float(error)
        self._powers = 1 - np.arange(a.size)

    def __repr__(self) -> str:
        return f"ConformalMap({self.coefficients.size} coefficients, error={self.error:.1e})"

    @property
    def c(self) -> complex:
        return complex(self.coefficients[0])

    @property
    def a0(self) -> complex:
        return complex(self.coefficients[1])

    def laurent(self) -> np.ndarray:
        return self.coefficients.copy()

    def derivative(self, zeta, order: int = 1):
        """The ``order``-th derivative of ``f`` at ``zeta`` (``order = 0``: ``f`` itself), by
        Horner's rule in ``1/zeta^256`` over blocks of 256 coefficients, each block summed
        by one matrix product with the powers ``1/zeta^r``, ``r < 256``."""
        zeta = np.asarray(zeta, dtype=complex)
        if not (isinstance(order, int) and order >= 0):
            raise ValueError(f"order must be an integer >= 0, got {order!r}")
        factor = np.ones(self.coefficients.size)
        for j in range(order):
            factor = factor * (self._powers - j)
        b = self.coefficients * factor  # b_j multiplies zeta^(1 - j - order)
        blocks = np.zeros(-(-(b.size - 1) // _BLOCK) * _BLOCK, dtype=complex)
        blocks[: b.size - 1] = b[1:]  # b_(j+1) multiplies w^j, w = 1/zeta
        blocks = blocks.reshape(-1, _BLOCK).T
        flat = zeta.ravel()
        out = np.empty(flat.size, dtype=complex)
        for start in range(0, flat.size, 4096):
            w = 1.0 / flat[start : start + 4096]
            powers = np.empty((w.size, _BLOCK), dtype=complex)
            powers[:, 0], powers[:, 1:] = 1.0, w[:, None]
            np.cumprod(powers, axis=1, out=powers)
            sums, step = powers @ blocks, powers[:, -1] * w
            part = np.zeros(w.size, dtype=complex)
            for column in sums.T[::-1]:
                part = part * step + column
            out[start : start + 4096] = (part + b[0] / w) * w**order
        out = out.reshape(zeta.shape)
        return out[()] if out.ndim == 0 else out

    def _on_circle(self, n: int) -> np.ndarray:
        """``f`` at the ``n`` points ``exp(2 pi i j/n)`` of the unit circle, by one FFT."""
        folded = np.zeros(n, dtype=complex)
        np.add.at(folded, self._powers % n, self.coefficients)
        return n * np.fft.ifft(folded)

    @classmethod
    def circle(cls, radius: float, centre: complex = 0.0) -> ConformalMap:
        """The circle ``|z - centre| = radius``: ``f = radius zeta + centre``."""
        return cls([radius, centre])

    @classmethod
    def ellipse(cls, A: float, B: float, centre: complex = 0.0) -> ConformalMap:
        """The ellipse of semi-axes ``A`` (along x) and ``B``:
        ``f = (A + B)/2 zeta + centre + (A - B)/2 / zeta``."""
        return cls([(A + B) / 2, centre, (A - B) / 2])

    @classmethod
    def from_shape(cls, shape: Shape, tol: float = 1e-10) -> ExteriorMap:
        """The exterior map of any shape, to the boundary mismatch ``tol`` (relative to
        ``shape.size``); ``error`` says what was reached (measured by :func:`_mismatch`).

        Ellipse: the closed form. Joukowski and Karman-Trefftz foils: their own map
        (:class:`KarmanTrefftzMap`). Polygons: a Schwarz-Christoffel map
        (:class:`SchwarzChristoffelMap`). Other foils (NACA): :class:`TrailingEdgeMap`
        (its corners opened by Karman-Trefftz factors). Smooth shapes: the Laurent series
        from the boundary correspondence by Wegmann's method, cut where the dropped tail
        sums to ``tol/2``. A map whose measured ``error`` exceeds ``tol`` (Wegmann's
        method at its ``2^18`` points, say) raises ``ConvergenceError`` naming the shape,
        the mismatch reached and the ``tol`` that would allow it.
        """
        if not isinstance(shape, Shape):
            raise TypeError(f"shape must be a hydrosleigh.shapes.Shape, got {type(shape).__name__}")
        if not (isinstance(tol, float | int) and 1e-15 <= tol < 1.0):
            raise ValueError(f"tol must be a number in [1e-15, 1), got {tol!r}")
        if isinstance(shape, Ellipse):
            out = cls.ellipse(shape.A, shape.B)
        elif isinstance(shape, KarmanTrefftzFoil):
            out = KarmanTrefftzMap(shape)
        elif isinstance(shape, Polygon):
            out = SchwarzChristoffelMap(shape.vertices, tol)
        elif shape.trailing_edge is None and not shape.periodic:
            raise ValueError(f"from_shape: no method yet for {type(shape).__name__}")
        else:
            try:
                if shape.trailing_edge is not None:
                    out = TrailingEdgeMap(shape, tol)
                else:
                    (arc,) = shape.arcs
                    out = cls(_wegmann(lambda s: arc.evaluate(s)[:2], shape.size, tol))
            except ConvergenceError as e:
                raise ConvergenceError(f"{e} for {shape!r}") from None
        out.error = _mismatch(out, shape)
        if not out.error <= tol:
            name = repr(shape)
            name = name if len(name) <= 60 else name[:57] + "..."
            raise ConvergenceError(
                f"from_shape({name}): the map's boundary mismatch is {out.error:.1e}, above "
                f"tol={tol:g} ({type(out).__name__}); raise tol above {out.error:.1e}"
            )
        return out


def _leading_edge(shape: Shape, edge: complex) -> tuple[complex, float, complex]:
    """The point of the boundary farthest from ``edge``, its radius of curvature and the unit
    normal into the body there."""
    best = (-1.0, None, 0.0)
    for arc in shape.arcs:
        s = np.linspace(0.0, 1.0, 4097)
        far = np.abs(arc.evaluate(s)[0] - edge)
        k = int(np.argmax(far))
        if far[k] > best[0]:
            best = (far[k], arc, s[k])
    _, arc, s = best
    z, dz, d2z = (complex(np.ravel(v)[0]) for v in arc.evaluate(np.array([s])))
    curvature = (np.conj(dz) * d2z).imag / abs(dz) ** 3
    return z, 1.0 / abs(curvature), 1j * dz / abs(dz)


def _series_tail(terms: np.ndarray) -> np.ndarray:
    """Per row of positive ``terms``, the sum of those beyond the last, extrapolated from the
    power law of the last two octaves (the ratio ``r`` of their sums: ``r/(1 - r)`` times
    the last one's; infinite where they do not fall); 0 where the last octave is at the
    rounding of the squares."""
    size = terms.shape[1]
    last, before = terms[:, size // 2 :].sum(1), terms[:, size // 4 : size // 2].sum(1)
    out = np.zeros(terms.shape[0])
    live = last > 1e-20 * terms.sum(1)
    ratio = last[live] / np.maximum(before[live], np.finfo(float).tiny)
    with np.errstate(divide="ignore"):
        out[live] = np.where(ratio < 1.0, last[live] * ratio / (1.0 - ratio), np.inf)
    return out


def _laurent_from_samples(values: np.ndarray) -> np.ndarray:
    """``(c, a0, a_1, ...)`` from ``f`` at ``N`` equispaced points ``exp(2 pi i j/N)`` of the
    unit circle (``a_k`` multiplies ``zeta^-k``; up to ``k = N/2 - 1``)."""
    spectrum = np.fft.fft(values) / values.size
    half = values.size // 2
    return np.concatenate([spectrum[1:2], spectrum[:1], spectrum[:half:-1]])


class KarmanTrefftzMap(ExteriorMap):
    """The closed-form map of a :class:`hydrosleigh.shapes.KarmanTrefftzFoil` (or
    :class:`~hydrosleigh.shapes.JoukowskiFoil`): the foil's Karman-Trefftz map of
    ``zeta' = R zeta + centre``, the unit circle onto its circle ``|zeta' - centre| = R``.

    Not a finite Laurent series; :meth:`laurent` samples it on the unit circle (geometric
    decay for a Joukowski foil, ``k^-(1 + n)`` at a wedge of exponent ``n = 2 - tau/pi``).

    Attributes
    ----------
    trailing_edge
        The trailing edge's preimage ``zeta_te`` on the unit circle.
    """

    def __init__(self, foil: KarmanTrefftzFoil) -> None:
        if not isinstance(foil, KarmanTrefftzFoil):
            raise TypeError(f"foil must be a KarmanTrefftzFoil, got {type(foil).__name__}")
        self.foil = foil
        self.radius = abs(foil.scale - foil.centre)
        self.trailing_edge = complex((foil.scale - foil.centre) / self.radius)

    def __repr__(self) -> str:
        return f"KarmanTrefftzMap({self.foil!r}, error={self.error:.1e})"

    @property
    def c(self) -> complex:
        # z ~ n^2 lambda^2 ... : at infinity (z - n l)/(z + n l) ~ 1 - 2 n l/z and the same for
        # zeta', so z ~ zeta' = R zeta + centre to leading order
        return complex(self.radius)

    @cached_property
    def a0(self) -> complex:
        # z = zeta' + O(1/zeta') for every n (the map is odd in its expansion at infinity)
        return complex(self.foil.centre)

    def derivative(self, zeta, order: int = 1):
        zeta = np.asarray(zeta, dtype=complex)
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0, 1 or 2, got {order!r}")
        z, dz, d2z, _ = self.foil._map(self.radius * zeta + self.foil.centre)
        out = (z, self.radius * dz, self.radius**2 * d2z)[order]
        return out[()] if out.ndim == 0 else out

    def laurent(self) -> np.ndarray:
        return self._laurent

    @cached_property
    def _laurent(self) -> np.ndarray:
        n = 1 << (10 if self.foil.trailing_edge_angle == 0.0 else 16)
        a = _laurent_from_samples(self(np.exp(TWO_PI * 1j * np.arange(n) / n)))
        keep = np.flatnonzero(np.abs(a) > 1e-17 * abs(a[0]))
        return a[: keep[-1] + 1]


def _exterior_part(values: np.ndarray) -> np.ndarray:
    """Boundary values of the function analytic in ``|zeta| > 1`` (bounded at infinity)
    whose real part on the circle is the real ``values``: ``u_0 + 2 sum_{k<0} u_k zeta^k``."""
    u = np.fft.fft(values)
    half = values.size // 2
    u[1 : half + 1] = 0.0
    u[half + 1 :] *= 2.0
    return np.fft.ifft(u)


def _wegmann(curve, size: float, tol: float) -> np.ndarray:
    """Laurent coefficients of the exterior map of a smooth periodic shape by Wegmann's
    method (Wegmann 1978; Henrici, *Applied and Computational Complex Analysis* III, 16.9).

    Unknown: the boundary correspondence ``S(t)`` (the arc parameter of the point
    ``f(e^{it})``). Each Newton step solves the linearised condition that ``f = zeta Phi``,
    ``Phi`` analytic outside the circle with ``Phi(inf) = c > 0``, takes the values
    ``gamma(S) + gamma'(S) U`` (``U`` real) on it: a Riemann-Hilbert problem
    ``Im(B Phi) = b``, ``B = conj(gamma'(S)) e^{it}`` of index 0, solved by FFT. The
    number of points doubles until the Laurent tail is below ``tol``.

    ``curve(s) -> (gamma, gamma')`` is the boundary, counter-clockwise, periodic in ``s``
    with period 1 and smooth; ``size`` its length scale.
    """
    centre = complex(np.mean(curve((np.arange(256) + 0.5) / 256)[0]))
    boundary = curve

    def curve(s, t):
        """``gamma(S)``, ``gamma'(S)`` (scaled) and the defect: the largest positive frequency
        of ``gamma(S) e^{-it}``, the part not analytic outside the circle (0 at the map)."""
        z, dz = boundary(np.mod(s, 1.0))
        eta = (z - centre) / size
        u = np.fft.fft(eta * np.exp(-1j * t)) / t.size
        return eta, dz / size, float(np.abs(u[1 : t.size // 2]).max())

    n = 256
    s = (np.arange(n) + 0.5) / n
    while True:
        t = TWO_PI * np.arange(n) / n
        eta, deta, merit = curve(s, t)
        for _ in range(40):
            B = np.conj(deta) * np.exp(1j * t)
            beta = np.unwrap(np.angle(B))
            if abs(beta[-1] - beta[0]) > math.pi:
                raise ValueError("from_shape: Wegmann's iteration lost the boundary")
            big_beta = _exterior_part(beta)
            r = (np.conj(deta) * eta).imag * np.exp(-big_beta.imag) / np.abs(B)
            psi = 1j * _exterior_part(r)
            b0, p = np.mean(beta), np.mean(psi)
            # Phi(inf) = e^{-i beta_0}(C + p) real fixes the real constant C
            constant = (np.exp(-1j * b0) * p).imag / math.sin(b0)
            f = np.exp(1j * t) * np.exp(-1j * big_beta) * (psi + constant)
            step = (np.conj(deta) * (f - eta)).real / np.abs(deta) ** 2
            # damped: S stays increasing and the defect decreases, else the grid is too coarse
            # (below tol/10 a full step that fails is the grid's floor: no damping)
            for alpha in 0.5 ** np.arange(4 if merit > 0.1 * tol else 1):
                trial = s + alpha * step
                if np.all(np.diff(trial, append=trial[0] + 1.0) > 0.0):
                    new = curve(trial, t)
                    if new[2] < merit:
                        break
            else:
                break
            s, progress = trial, merit / new[2]
            eta, deta, merit = new
            if progress < 2.0 and alpha == 1.0:  # a full step that stalls: the grid
                break
        a = _laurent_from_samples(eta)
        rest = np.abs(a[-n // 8 :]).sum()
        if rest < 0.1 * tol and merit < 0.1 * tol:
            break
        if n >= 1 << 18:
            if merit > max(tol, rest):  # the iteration itself stalled, not the series' tail
                raise ConvergenceError(
                    f"from_shape: Wegmann's iteration did not converge to tol = {tol:.1e} "
                    f"(its residual is {merit:.1e} at {n} points)"
                )
            break
        # the correspondence at twice the points: S - t/2pi is periodic and smooth
        periodic = np.fft.fft(s - t / TWO_PI)
        t_fine = TWO_PI * np.arange(2 * n) / (2 * n)
        fine = np.zeros(2 * n, dtype=complex)
        fine[: n // 2] = periodic[: n // 2]
        fine[-n // 2 :] = periodic[-n // 2 :]
        n *= 2
        s = 2.0 * np.fft.ifft(fine).real + t_fine / TWO_PI
    # the shortest series whose dropped tail sums to below tol
    tail = np.cumsum(np.abs(a[::-1]))[::-1]
    small = np.flatnonzero(tail < 0.5 * tol)
    keep = max(2, int(small[0]) if small.size else a.size)
    # turned so that c > 0 (the iteration fixes the rotation only to second order)
    a = a[:keep] * size * np.exp(-1j * np.angle(a[0]) * (1 - np.arange(keep)))
    a[1] += centre
    return a


def _mismatch(fmap: ExteriorMap, shape: Shape, points: int = 4000) -> float:
    """The largest distance from ``f(e^{it})`` (at ``points`` angles off any fitting grid,
    and graded towards the preimages of the arcs' ends) to the shape's boundary, relative to
    ``shape.size``: Newton on the arc parameter from the nearest two points of a dense table
    of the boundary, and from the 8 nearest where they lie on two parts of the boundary or
    near an arc's end (near a cusp or a corner the nearest may be on the other side)."""
    t = TWO_PI * (np.arange(points) + 0.5 / math.pi) / points
    z = fmap(np.exp(1j * t))
    # and graded towards the preimages of the arcs' ends (corners), where the error peaks:
    # each the nearest of 64 points in a window that shrinks 32-fold, from the samples'
    ends = np.concatenate([arc.evaluate(np.zeros(1))[0] for arc in shape.arcs])
    corner = t[np.argmin(np.abs(z[:, None] - ends), axis=0)]
    for width in TWO_PI / points * 32.0 ** -np.arange(4):
        trial = corner[:, None] + width * np.linspace(-1.0, 1.0, 64)
        near = np.argmin(np.abs(fmap(np.exp(1j * trial)) - ends[:, None]), axis=1)
        corner = trial[np.arange(ends.size), near]
    offsets = np.geomspace(1e-7, 1e-2, 24)
    t = (corner[:, None] + np.concatenate([-offsets, offsets])).ravel()
    z = np.concatenate([z, fmap(np.exp(1j * t))])
    table, where = [], []
    for k, arc in enumerate(shape.arcs):
        s = np.linspace(0.0, 1.0, 4097)
        table.append(arc.evaluate(s)[0])
        where.append(np.column_stack([np.full(s.size, k), s]))
    table, where = np.concatenate(table), np.concatenate(where)
    _, nearest = cKDTree(np.column_stack([table.real, table.imag])).query(
        np.column_stack([z.real, z.imag]), k=8)  # fmt: skip
    # from the nearest two: Newton stays where the distance is stationary but not least (the
    # tip of a nose, where the nearest point of the table may sit exactly)
    distance = np.minimum(*(_distance(shape, z, where[nearest[:, j]]) for j in (0, 1)))
    # where the 8 nearest lie on two parts of the boundary (a thin part) or near the end of
    # an arc (a corner, a cusp), from all 8
    rows = where[nearest]
    first = rows[:, :1, 1]
    far = np.any((rows[:, :, 0] != rows[:, :1, 0]) | (np.abs(rows[:, :, 1] - first) > 0.004)
                 | (first < 0.004) | (first > 0.996), axis=1)  # fmt: skip
    if np.any(far):
        again = _distance(shape, np.repeat(z[far], 8), rows[far].reshape(-1, 2), 30)
        distance[far] = np.minimum(distance[far], again.reshape(-1, 8).min(axis=1))
    return float(distance.max() / shape.size)


def _distance(shape: Shape, z: np.ndarray, start: np.ndarray, steps: int = 8) -> np.ndarray:
    """Distance from ``z`` to the boundary by Newton on ``|gamma(s) - z|^2`` from the rows
    ``(arc, s)`` of ``start``, ``steps`` steps, each kept only where it gets closer (at a
    corner, where ``gamma' = 0``, Newton converges only linearly)."""
    distance = np.empty(z.size)
    for k, arc in enumerate(shape.arcs):
        mine = np.flatnonzero(start[:, 0] == k)
        s, w = start[mine, 1], z[mine]
        g, dg, d2g = arc.evaluate(s)
        for _ in range(steps):
            d = g - w
            with np.errstate(divide="ignore", invalid="ignore"):
                step = (np.conj(dg) * d).real / np.abs(np.abs(dg) ** 2 + (np.conj(d2g) * d).real)
            trial = np.clip(s - np.nan_to_num(step, posinf=0.0, neginf=0.0), 0.0, 1.0)
            new = arc.evaluate(trial)
            closer = np.abs(new[0] - w) < np.abs(d)
            s = np.where(closer, trial, s)
            g, dg, d2g = (np.where(closer, x, y) for x, y in zip(new, (g, dg, d2g), strict=True))
        distance[mine] = np.abs(g - w)
    return distance


# ---- Schwarz-Christoffel ----------------------------------------------------------------------
_ORDER = 24  # Gauss nodes a panel


def _legendre() -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(_ORDER)


def _jacobi(mu: float) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Jacobi nodes and weights on ``[-1, 1]`` for the weight ``(1 + x)^mu``."""
    from scipy.special import roots_jacobi

    return roots_jacobi(_ORDER, 0.0, mu)


def _graded(h: np.ndarray, first: np.ndarray, mu: np.ndarray):
    """Quadrature of integrals ``int_0^h F(u) du`` with ``F ~ u^mu`` at ``u = 0`` and no other
    singularity closer to ``u`` than ``u`` itself (nor than ``2 first`` for ``u < first``):
    Gauss-Jacobi on ``[0, first]``, then Gauss-Legendre panels doubling in length. Returns
    ``(owner, u, w)``: ``sum w F(u)`` over the nodes of ``owner == k`` is integral ``k``."""
    owners, nodes, weights = [], [], []
    for m in np.unique(mu):
        sel = np.flatnonzero(mu == m)
        x, wj = _jacobi(float(m))
        f = first[sel, None]
        u = 0.5 * (x + 1.0) * f
        owners.append(np.repeat(sel, x.size))
        nodes.append(u.ravel())
        weights.append((wj * (0.5 * f) ** (1.0 + m) / u**m).ravel())
    count = np.maximum(np.ceil(np.log2(h / first) - 1e-9), 0).astype(int)
    owner = np.repeat(np.arange(h.size), count)
    j = np.arange(owner.size) - np.repeat(np.cumsum(count) - count, count)
    lo = first[owner] * 2.0**j
    hi = np.minimum(2.0 * lo, h[owner])
    x, wl = _legendre()
    owners.append(np.repeat(owner, x.size))
    nodes.append((0.5 * (lo + hi)[:, None] + 0.5 * (hi - lo)[:, None] * x).ravel())
    weights.append((0.5 * (hi - lo)[:, None] * wl).ravel())
    return np.concatenate(owners), np.concatenate(nodes), np.concatenate(weights)


def _sums(owner: np.ndarray, values: np.ndarray, size: int) -> np.ndarray:
    """``sum values[owner == k]`` for ``k < size`` (complex)."""
    return np.bincount(owner, values.real, size) + 1j * np.bincount(owner, values.imag, size)


# turning angles (radians) below this are a straight side's, not a corner's
_STRAIGHT = 1e-12


class SchwarzChristoffelMap(ExteriorMap):
    """The Schwarz-Christoffel map of the exterior of a polygon,

    .. math:: f'(\\zeta) = C \\prod_k (1 - \\zeta_k/\\zeta)^{\\mu_k},\\qquad
              \\mu_k = 1 - \\theta_k

    with ``theta_k pi`` the interior angle at vertex ``k`` and prevertices ``zeta_k`` on the
    unit circle (Driscoll and Trefethen, *Schwarz-Christoffel Mapping*, section 4.5). The
    parameter problem (``sum mu_k zeta_k = 0``, so that ``f`` has no logarithm, and the
    ratios of the side lengths) is solved by ``scipy.optimize.root``; the integrals along
    the circle and outwards from the nearest prevertex by compound Gauss-Jacobi quadrature.
    For ``|zeta| >= 2``, ``f`` is the Laurent series from ``log f'`` (its coefficients by
    the recurrence of the exponential of a power series).

    Parameters
    ----------
    vertices
        The polygon's vertices, counter-clockwise (as :class:`hydrosleigh.shapes.Polygon`
        holds them).
    """

    def __init__(self, vertices, tol: float = 1e-10) -> None:
        from scipy.optimize import root

        z = np.asarray(vertices, dtype=complex)
        turn = np.angle((np.roll(z, -1) - z) / (z - np.roll(z, 1)))
        # a vertex on the line of its neighbours is no corner (mu = 0 left the parameter
        # problem singular); one within _STRAIGHT of it moves the sides by less than that
        corner = np.abs(turn) > _STRAIGHT
        z, turn, n = z[corner], turn[corner], int(np.count_nonzero(corner))
        self.vertices, self.mu = z, turn / math.pi
        self.area = float(signed_area(z))
        sides = np.abs(np.roll(z, -1) - z)
        want = np.log(sides[1 : n - 2] / sides[0])

        def residual(y):
            t = self._angles(y)
            if not np.diff(t, append=TWO_PI).min() > _CROWDED:
                # a step past the gaps' floating-point range (prevertices merged): a
                # large residual makes the root finder step back
                return np.full(n - 1, 1e3)
            zeta = np.exp(1j * t)
            s = np.sum(self.mu * zeta)
            side = np.abs(self._sides(t))
            return np.concatenate([[s.real, s.imag], np.log(side[1 : n - 2] / side[0]) - want])

        # from equal gaps, else from gaps in proportion to the sides (each start fails on
        # some random stars of 27 to 48 vertices where the other converges; measured)
        for start in (np.zeros(n - 1), np.log(sides[:-1] / sides[-1])):
            y = root(residual, start, method="hybr", options={"xtol": 1e-15}).x
            self.parameter_residual = float(np.abs(residual(y)).max())
            if self.parameter_residual < max(tol, 1e-8):
                break
        self.angles = self._angles(y)
        self.prevertices = np.exp(1j * self.angles)
        if not self.parameter_residual < max(tol, 1e-8):
            raise ValueError(
                f"vertices: the Schwarz-Christoffel parameter problem did not converge "
                f"(residual {self.parameter_residual:.1e}; crowded prevertices?)"
            )
        self._c = complex((z[1] - z[0]) / self._sides(self.angles)[0])

    def __repr__(self) -> str:
        return f"SchwarzChristoffelMap({self.vertices.size} vertices, error={self.error:.1e})"

    @staticmethod
    def _angles(y: np.ndarray) -> np.ndarray:
        """Prevertex angles from ``n - 1`` free numbers: the gaps are ``2 pi softmax``."""
        g = np.exp(np.append(y, 0.0) - np.max(np.append(y, 0.0)))
        return np.concatenate([[0.0], np.cumsum(TWO_PI * g / g.sum())[:-1]])

    def _integrand(self, zeta, angles, start=None, factor=None) -> np.ndarray:
        """``f'(zeta) / C``; with the prevertex ``start`` of each point and ``factor = 1 -
        zeta_start/zeta`` given without cancellation (next to the prevertex)."""
        with np.errstate(divide="ignore"):
            logs = np.log(1.0 - np.exp(1j * angles)[None, :] / zeta[:, None])
        if start is not None:
            logs[np.arange(zeta.size), start] = np.log(factor)
        return np.exp(logs @ self.mu)

    def _arcs(self, start, length, direction, angles) -> np.ndarray:
        """``int f'/C dzeta`` along the circle from the prevertex ``start`` (indices) over
        the angles ``length > 0`` in ``direction`` (+-1): graded at the prevertex."""
        gaps = np.diff(angles, append=angles[0] + TWO_PI)
        near = np.minimum(gaps, np.roll(gaps, 1))[start]
        first = np.minimum(length, 0.5 * near)
        owner, u, w = _graded(length, first, self.mu[start])
        step = direction[owner] * u
        zeta = np.exp(1j * (angles[start][owner] + step))
        factor = 2j * np.sin(0.5 * step) * np.exp(-0.5j * step)  # 1 - e^{-i step}
        g = self._integrand(zeta, angles, start[owner], factor) * 1j * zeta * direction[owner] * w
        return _sums(owner, g, length.size)

    def _sides(self, angles: np.ndarray) -> np.ndarray:
        """``int f'/C`` over every side, from ``zeta_k`` to ``zeta_{k+1}``: half from each
        end."""
        n = angles.size
        half = 0.5 * np.diff(angles, append=angles[0] + TWO_PI)
        k = np.arange(n)
        out = self._arcs(np.concatenate([k, (k + 1) % n]), np.tile(half, 2),
                         np.repeat([1.0, -1.0], n), angles)  # fmt: skip
        return out[:n] - out[n:]

    @property
    def c(self) -> complex:
        return self._c

    def _series(self, m: int) -> np.ndarray:
        """``b_0 .. b_(m-1)`` of ``f'/C = sum_m b_m zeta^-m``: ``log f'/C = -sum_m p_m
        zeta^-m / m``, ``p_m = sum_k mu_k zeta_k^m``, and ``m b_m = -sum_j p_j b_(m-j)``."""
        p = (self.mu[None, :] * self.prevertices[None, :] ** np.arange(m)[:, None]).sum(1)
        backwards = np.zeros(m, dtype=complex)  # b_j at m - 1 - j: the sums read it forwards
        backwards[-1] = 1.0
        for j in range(1, m):
            backwards[m - 1 - j] = -np.dot(p[1 : j + 1], backwards[m - j :]) / j
        return backwards[::-1].copy()

    @cached_property
    def a0(self) -> complex:
        probe = np.array([2.0 * np.exp(0.5j * (self.angles[0] + self.angles[1]))])
        return complex(self._near(probe)[0] - self._far(probe, 0.0)[0])

    @cached_property
    def _head(self) -> np.ndarray:
        return self._series(81)

    def _far(self, zeta: np.ndarray, a0: complex) -> np.ndarray:
        """The Laurent series, for ``|zeta| >= 2`` (80 terms)."""
        b = self._head
        k = np.arange(1, 80)
        a = -self._c * b[2:] / k  # a_k zeta^-k from b_(k+1) zeta^-(k+1)
        w = 1.0 / zeta
        out = np.zeros(zeta.shape, dtype=complex)
        for coef in a[::-1]:
            out = (out + coef) * w
        return self._c * zeta + a0 + out

    def _near(self, zeta: np.ndarray) -> np.ndarray:
        """``f`` from the nearest prevertex ``zeta_k``: where ``zeta`` is closer in angle than
        in radius to it, along the straight segment; else along the circle to ``arg zeta``,
        then radially out (no singularity nearer than the path's length)."""
        angles = self.angles
        phi = np.angle(zeta)
        delta = np.angle(np.exp(1j * (phi[:, None] - angles[None, :])))
        k = np.argmin(np.abs(delta), axis=1)
        d = delta[np.arange(zeta.size), k]
        radial = np.abs(zeta) - 1.0
        out = self.vertices[k].astype(complex)
        gaps = np.diff(angles, append=angles[0] + TWO_PI)
        near = 2.0 * np.sin(0.5 * np.minimum(gaps, np.roll(gaps, 1)))[k]  # to the next one
        line = np.abs(d) < radial
        if np.any(line):
            start = self.prevertices[k[line]]
            span = zeta[line] - start
            first = np.minimum(1.0, 0.5 * near[line] / np.abs(span))
            owner, u, w = _graded(np.ones(span.size), first, self.mu[k[line]])
            zeta_u = start[owner] + u * span[owner]
            g = self._integrand(zeta_u, angles, k[line][owner], u * span[owner] / zeta_u)
            g = g * span[owner] * w
            out[line] += self._c * _sums(owner, g, span.size)
        arc = ~line & (d != 0.0)
        if np.any(arc):
            out[arc] += self._c * self._arcs(k[arc], np.abs(d[arc]), np.sign(d[arc]), angles)
        leg = ~line & (radial > 0.0)
        if np.any(leg):
            length = radial[leg]
            first = np.minimum(length, np.abs(2.0 * np.sin(0.5 * d[leg])))
            owner, u, w = _graded(length, first, np.zeros(length.size))
            direction = np.exp(1j * phi[leg])
            g = self._integrand((1.0 + u) * direction[owner], angles) * direction[owner] * w
            out[leg] += self._c * _sums(owner, g, length.size)
        return out

    def derivative(self, zeta, order: int = 1):
        zeta = np.asarray(zeta, dtype=complex)
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0, 1 or 2, got {order!r}")
        flat = zeta.ravel()
        if order == 0:
            out = np.empty(flat.shape, dtype=complex)
            far = np.abs(flat) >= 2.0
            out[far] = self._far(flat[far], self.a0)
            out[~far] = self._near(flat[~far])
        else:
            out = self._c * self._integrand(flat, self.angles)
            if order == 2:
                pre = self.prevertices[None, :]
                out = out * ((self.mu * pre) / (flat[:, None] * (flat[:, None] - pre))).sum(1)
        out = out.reshape(zeta.shape)
        return out[()] if out.ndim == 0 else out

    def laurent(self, terms: int = 4096) -> np.ndarray:
        """The first ``terms`` Laurent coefficients (they decay like ``k^-(2 + min mu)``)."""
        b = self._series(terms)
        k = np.arange(1, b.size - 1)
        return np.concatenate([[self._c, self.a0], -self._c * b[2:] / k])

    def _inertia_series(self) -> np.ndarray:
        # eight times as many: at an acute corner (mu = 0.25) the sum's tail falls like
        # N^-2.5, 4e-10 of the tensor at 4096 terms (0.28 s for 32768)
        return self.laurent(32768)


# ---- a foil's trailing edge and corners opened by Karman-Trefftz factors ---------------------
class _Opening:
    """A Karman-Trefftz factor ``P(w) = s/(u^(1/n) - 1)``, ``u = (w - point)/(w - inner)``,
    ``s = (inner - point)/n``: it opens the corner at ``point``, of the fluid angle ``n pi``,
    into a smooth point and keeps infinity, ``P(w) = w + O(1)``. Its cut is the circular arc
    from ``point``, leaving along ``direction`` (into the body), to ``inner``."""

    def __init__(self, point: complex, inner: complex, exponent: float, direction: complex):
        self.point, self.inner, self.exponent = complex(point), complex(inner), float(exponent)
        self.scale = (self.inner - self.point) / self.exponent
        # on the cut u = (w - point)/(w - inner) has the argument alpha; turned onto u < 0
        self.alpha = cmath.phase(direction / (self.point - self.inner))
        self.turn = cmath.phase(-cmath.exp(-1j * self.alpha))

    def cut(self, m: int = 512) -> np.ndarray:
        """``m - 1`` points of the cut, from ``point`` to ``inner``."""
        u = np.tan(0.5 * math.pi * np.arange(1, m) / m) * cmath.exp(1j * self.alpha)
        return (self.point - u * self.inner) / (1.0 - u)

    def open(self, w, offset, dw):
        """``P(w)`` and ``P'(w) dw`` from ``offset = w - point``."""
        u = offset / (w - self.inner)
        n, turn = self.exponent, self.turn
        v = (u * cmath.exp(1j * turn)) ** (1.0 / n) * cmath.exp(-1j * turn / n)
        du = (self.point - self.inner) / (w - self.inner) ** 2 * dw
        dv = v / (n * u) * du
        return self.scale / (v - 1.0), -self.scale * dv / (v - 1.0) ** 2

    def close(self, Z, dZ, d2Z, order: int):
        """``Q = P^-1`` at ``Z`` (on the branch of :meth:`open`) and, by the chain rule, the
        first ``order`` derivatives of ``Q(Z)`` from those ``dZ``, ``d2Z`` of ``Z``."""
        n, d, s = self.exponent, self.point - self.inner, self.scale
        v = 1.0 + s / Z
        u = (v * cmath.exp(1j * self.turn / n)) ** n * cmath.exp(-1j * self.turn)
        w = self.inner + d / (1.0 - u)
        if order == 0:
            return w, None, None
        z_u, z_uu = d / (1.0 - u) ** 2, 2.0 * d / (1.0 - u) ** 3
        with np.errstate(divide="ignore", invalid="ignore"):
            u_v, u_vv = n * u / v, n * (n - 1.0) * u / v**2
        v_Z, v_ZZ = -s / Z**2, 2.0 * s / Z**3
        z_Z = z_u * u_v * v_Z
        if order == 1:
            return w, z_Z * dZ, None
        z_ZZ = z_uu * (u_v * v_Z) ** 2 + z_u * (u_vv * v_Z**2 + u_v * v_ZZ)
        return w, z_Z * dZ, z_ZZ * dZ**2 + z_Z * d2Z

    def far(self, a0: complex) -> complex:
        """``a0`` of ``Q(F)`` from that of ``F`` (``c`` is kept): ``Q(Z) = Z + inner + d (n -
        1)/(2 n) + O(1/Z)``, ``d = point - inner``."""
        d, n = self.point - self.inner, self.exponent
        return a0 + self.inner + d * (n - 1.0) / (2.0 * n)


class TrailingEdgeMap(ExteriorMap):
    """The map of a foil with a wedge trailing edge (a NACA section): ``f = Q(F(zeta))``.

    ``P = P_m o ... o P_0`` opens the boundary's corners by Karman-Trefftz factors
    ``P_k(w) = s_k/(u^(1/n_k) - 1)``, ``u = (w - w_k)/(w - w_k')``, ``n_k pi`` the fluid's
    angle at the corner ``w_k``, ``s_k = (w_k' - w_k)/n_k``: each turns its corner into a
    smooth point and keeps infinity, ``P_k(w) = w + O(1)``. ``P_0`` opens the trailing
    edge, ``w_0'`` half the leading edge's radius
    inside it (the Joukowski foil's singular point: a thin foil opens into a near circle),
    its cut the circular arc from the edge along its bisector to ``w_0'`` (inside a thin
    cambered section too). Then, in the opened plane, every further corner (a cambered NACA
    section's maximum camber, on both surfaces: the thickness is laid off normal to a mean
    line whose curvature jumps) has its factor, the cut straight along the corner's bisector
    to ``w_k'`` half-way across the opened body. ``F`` is the Laurent map of the opened
    boundary (each arc the share of its parameter that keeps ``|dz/dsigma|`` continuous where
    arcs meet) by Wegmann's method, to ``tol`` over the largest ``|Q'|`` on the boundary
    (about 2), and ``Q = P^-1`` (``Q_k(Z) = w_k' + (w_k - w_k')/(1 - (1 + s_k/Z)^n_k)`` on
    the same branch). The opened boundary is only finitely smooth (a NACA section's leading
    edge is ``C^1,1``, and so is its maximum camber once opened: its coefficients decay like
    ``k^-3``)."""

    def __init__(self, shape: Shape, tol: float = 1e-10) -> None:
        from hydrosleigh.flow._boundary import corners

        te = shape.trailing_edge
        self.shape, self.edge = shape, complex(te.point)
        lead, radius, inward = _leading_edge(shape, self.edge)
        edge = _Opening(self.edge, lead + 0.5 * radius * inward, 2.0 - te.angle / math.pi,
                        -te.direction)  # fmt: skip
        if not np.all(shape.contains(edge.cut())):
            raise ValueError(
                f"shape: the circular arc from the trailing edge to the leading "
                f"edge leaves {shape!r}: no branch cut for the edge's factor"
            )
        self.openings = [edge]
        arcs = shape.arcs
        k = len(arcs)
        half = edge.exponent / 2.0  # z - z_te ~ s^2 on a NACA arc: s = x^(n/2), Z ~ x
        # arc j takes the share length[j] of sigma: |dz/dsigma| is continuous where arcs meet
        # (a kink in the correspondence there would ripple when it is refined)
        speed = [abs(np.ravel(arc.evaluate(np.array([0.0, 1.0]))[1])) for arc in arcs]
        speed[0][1] *= half
        speed[-1][0] *= half
        length = np.cumprod([1.0] + [speed[j + 1][0] / speed[j][1] for j in range(k - 1)])
        length /= length.sum()
        ends = np.concatenate([[0.0], np.cumsum(length)[:-1]])

        def opened(sigma, openings):
            """The boundary opened by ``openings`` (the edge's first) at ``sigma`` in ``[0,
            1)``, and its derivative."""
            sigma = np.mod(np.asarray(sigma, dtype=float), 1.0)
            piece = np.clip(np.searchsorted(ends, sigma, side="right") - 1, 0, k - 1)
            # 1e-12 off the arcs' ends: at the edge itself P' is a limit 0/0
            x = np.clip((sigma - ends[piece]) / length[piece], 1e-12, 1.0 - 1e-12)
            Z, dZ = np.empty(sigma.shape, complex), np.empty(sigma.shape, complex)
            for j, arc in enumerate(arcs):
                mine = piece == j
                xs = x[mine]
                s, ds = xs, np.ones(xs.size)
                if j == 0:
                    s, ds = xs**half, half * xs ** (half - 1.0)
                if j == k - 1:
                    s, ds = 1.0 - (1.0 - xs) ** half, half * (1.0 - xs) ** (half - 1.0)
                z, dz, _ = arc.evaluate(s)
                # z - z_te without cancellation next to the edge
                if j == 0:
                    offset = arc.relative(s, False)
                elif j == k - 1:
                    offset = arc.relative(1.0 - s, True)
                else:
                    offset = z - self.edge
                w, dw = z, dz * ds / length[j]
                for i, factor in enumerate(openings):
                    w, dw = factor.open(w, offset if i == 0 else w - factor.point, dw)
                Z[mine], dZ[mine] = w, dw
            return Z, dZ

        grid = (np.arange(1024 * k) + 0.5) / (1024 * k)
        for corner in corners(shape):
            if corner.after == te.arc or abs(corner.angle - math.pi) < 1e-9:
                continue  # the edge's own, or no corner (a NACA leading edge)
            polygon = opened(grid, self.openings)[0]
            before, after = arcs[corner.before], arcs[corner.after]
            self.openings.append(self._corner(before, after, corner.angle, polygon))
        # F's mismatch grows by |Q'| = |dz|/|dZ| on the way back
        dz = opened(grid, [])[1]
        gain = float(np.max(np.abs(dz) / np.abs(opened(grid, self.openings)[1])))
        fit = tol / max(1.0, gain)
        self.inner_map = ConformalMap(_wegmann(lambda s: opened(s, self.openings), shape.size, fit))

    def _corner(self, before, after, angle: float, polygon: np.ndarray) -> _Opening:
        """The factor of the corner where the arc ``before`` ends and ``after`` starts, of the
        interior ``angle``, in the plane opened so far (its boundary the ``polygon``)."""
        z, dz, _ = (np.ravel(v)[0] for v in after.evaluate(np.zeros(1)))
        dz_in = np.ravel(before.evaluate(np.ones(1))[1])[0]
        bisector = 1j * (dz_in / abs(dz_in) + dz / abs(dz))  # into the body
        w, dw = z, bisector
        for factor in self.openings:
            w, dw = factor.open(w, w - factor.point, dw)
        direction = dw / abs(dw)
        # along the bisector to where it leaves the opened body; the cut goes half-way
        reach = np.ptp(polygon.real) + np.ptp(polygon.imag)
        ray = w + direction * reach * np.arange(1, 257) / 256
        inside = _inside_polygon(ray, polygon)
        across = reach * (np.argmin(inside) + 1) / 256 if not inside.all() else reach
        if not inside[0]:
            raise ValueError(f"shape: no branch cut into {self.shape!r} at its corner {z}")
        return _Opening(w, w + 0.5 * across * direction, 2.0 - angle / math.pi, direction)

    def __repr__(self) -> str:
        return f"TrailingEdgeMap({self.shape!r}, error={self.error:.1e})"

    @property
    def c(self) -> complex:
        return self.inner_map.c

    @cached_property
    def a0(self) -> complex:
        a0 = self.inner_map.a0
        for factor in reversed(self.openings):
            a0 = factor.far(a0)
        return complex(a0)

    def derivative(self, zeta, order: int = 1):
        zeta = np.asarray(zeta, dtype=complex)
        if order not in (0, 1, 2):
            raise ValueError(f"order must be 0, 1 or 2, got {order!r}")
        F = self.inner_map
        w = [F.derivative(zeta, j) for j in range(order + 1)] + [None] * (2 - order)
        for factor in reversed(self.openings):
            w = factor.close(*w, order)
        out = w[order]
        return out[()] if out.ndim == 0 else out

    def laurent(self) -> np.ndarray:
        return self._laurent

    @cached_property
    def _laurent(self) -> np.ndarray:
        w = self.inner_map._on_circle(1 << 16)
        for factor in reversed(self.openings):
            w = factor.close(w, None, None, 0)[0]
        return _laurent_from_samples(w)
