"""Foils with a sharp trailing edge: Joukowski and Karman-Trefftz foils from their conformal
maps, and the NACA four-digit sections.

Every foil is a chain of arcs that starts and ends at its trailing edge (arc 0, ``s = 0``).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from hydrosleigh import _validate as check
from hydrosleigh.shapes._geometry import Arc, Shape, TrailingEdge

__all__ = ["JoukowskiFoil", "KarmanTrefftzFoil", "Naca4"]


@dataclass(frozen=True, eq=False)
class KarmanTrefftzFoil(Shape):
    """The image of the circle through ``zeta = scale`` with centre ``centre`` under the
    Karman-Trefftz map

    .. math:: \\frac{z - n\\lambda}{z + n\\lambda}
              = \\Big(\\frac{\\zeta - \\lambda}{\\zeta + \\lambda}\\Big)^n,
              \\qquad n = 2 - \\tau/\\pi

    (Milne-Thomson, *Theoretical Aerodynamics*, section 7.1). The trailing edge
    ``z = n lambda`` is a wedge of interior angle ``tau``; ``tau = 0`` is the Joukowski foil.

    Parameters
    ----------
    centre
        Centre of the circle in the ``zeta`` plane, with ``Re(centre) < 0`` (so that the
        circle encloses ``-lambda`` and the foil has a thickness). ``Im(centre)`` gives camber.
    scale
        ``lambda > 0``.
    trailing_edge_angle
        ``tau`` in ``[0, pi)``, radians.
    """

    centre: complex
    scale: float = 1.0
    trailing_edge_angle: float = 0.0
    reoriented: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        centre = check.complex_number("centre", self.centre)
        object.__setattr__(self, "centre", centre)
        object.__setattr__(self, "scale", check.length("scale", self.scale))
        tau = check.real("trailing_edge_angle", self.trailing_edge_angle)
        if not 0.0 <= tau < math.pi:
            raise ValueError(f"trailing_edge_angle must be in [0, pi), got {tau}")
        object.__setattr__(self, "trailing_edge_angle", tau)
        if not centre.real < 0.0:
            raise ValueError(
                f"centre must have a negative real part (the circle must enclose -scale), "
                f"got {centre}"
            )
        if abs(centre) > 1e6 * self.scale or -centre.real < 1e-8 * self.scale:
            raise ValueError("centre: need 1e-8 scale < -Re(centre) and |centre| < 1e6 scale")
        self._check_boundary()

    @property
    def periodic(self) -> bool:
        """True for ``tau = 0``: the parametrisation by the circle's angle is then analytic
        and periodic, cusp included (``z - 2 lambda ~ s^2``), so the boundary is one arc
        without a corner; for ``tau > 0`` the trailing edge is a corner."""
        return self.trailing_edge_angle == 0.0

    @property
    def _exponent(self) -> float:
        return 2.0 - self.trailing_edge_angle / math.pi

    @property
    def _circle(self) -> tuple[float, float]:
        """Radius of the circle and the angle of the trailing edge's preimage on it."""
        d = self.scale - self.centre
        return abs(d), cmath.phase(d)

    def _map(self, zeta):
        """``z, dz/dzeta, d2z/dzeta2`` of the Karman-Trefftz map, and where ``zeta`` is the
        trailing edge's preimage (where ``d2z/dzeta2`` is infinite if ``tau > 0``)."""
        lam, n = self.scale, self._exponent
        r = (zeta - lam) / (zeta + lam)
        dr = 2.0 * lam / (zeta + lam) ** 2
        d2r = -2.0 * dr / (zeta + lam)
        edge = r == 0.0
        r = np.where(edge, 1.0, r)  # placeholder, overwritten below
        q = np.where(edge, 0.0, r**n)
        dq = np.where(edge, 0.0, n * r ** (n - 1) * dr)
        d2q = np.where(
            edge, 2.0 * dr * dr, n * (n - 1) * r ** (n - 2) * dr * dr + n * r ** (n - 1) * d2r
        )
        one_minus = 1.0 - q
        z = n * lam * (1.0 + q) / one_minus
        dz = 2.0 * n * lam * dq / one_minus**2
        d2z = 2.0 * n * lam * (d2q / one_minus**2 + 2.0 * dq * dq / one_minus**3)
        return z, dz, d2z, edge

    @property
    def arcs(self) -> tuple[Arc, ...]:
        radius, start = self._circle
        centre, lam, n = self.centre, self.scale, self._exponent

        def evaluate(s):
            e = radius * np.exp(1j * (start + 2.0 * math.pi * np.asarray(s)))
            z, dz, d2z, edge = self._map(centre + e)
            de = 2j * math.pi * e  # d zeta / ds
            d2 = d2z * de * de + dz * (2j * math.pi) * de
            if n < 2.0:
                d2 = np.where(edge, complex(np.inf), d2)
            return z, dz * de, d2

        def relative(x, at_end):
            # zeta - lambda = R e^{i start} (e^{i sigma} - 1), sigma = +-2 pi x, without
            # cancellation; then z - n lambda = 2 n lambda q/(1 - q)
            half = (-math.pi if at_end else math.pi) * np.asarray(x)
            offset = radius * np.exp(1j * (start + half)) * 2j * np.sin(half)
            r = offset / (offset + 2.0 * lam)
            q = r**n
            return 2.0 * n * lam * q / (1.0 - q)

        return (Arc(evaluate, relative=relative, analytic=n == 2.0),)

    @property
    def trailing_edge(self) -> TrailingEdge:
        _, start = self._circle
        n = self._exponent
        return TrailingEdge(
            point=complex(n * self.scale),
            arc=0,
            s=0.0,
            angle=self.trailing_edge_angle,
            direction=cmath.exp(1j * n * start),
        )


class JoukowskiFoil(KarmanTrefftzFoil):
    """The Joukowski foil: the image of the circle through ``zeta = scale`` with centre
    ``centre`` under ``z = zeta + lambda^2 / zeta``; its trailing edge ``z = 2 lambda`` is a
    cusp (a Karman-Trefftz foil with ``tau = 0``). The map is analytic at the cusp's
    preimage, so the boundary is one periodic analytic arc (no corner, no grading).

    Parameters
    ----------
    centre
        Centre of the circle, ``Re(centre) < 0``.
    scale
        ``lambda > 0``.
    """

    def __init__(self, centre: complex, scale: float = 1.0) -> None:
        super().__init__(centre, scale, 0.0)


# ---- NACA four-digit sections ----------------------------------------------------------------
_THICKNESS = (0.2969, -0.1260, -0.3516, 0.2843, -0.1036)  # sharp trailing edge
_THICKNESS_ARRAY = np.array(_THICKNESS)  # the compiled surface's


@dataclass(frozen=True, eq=False)
class Naca4(Shape):
    """A NACA four-digit section with the sharp trailing edge (thickness coefficient -0.1036).

    The leading edge is at the origin and the trailing edge at ``(chord, 0)``. The thickness
    ``5 t (0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1036 x^4)`` is laid off
    normal to the mean line (Abbott and von Doenhoff, *Theory of Wing Sections*, section 6.4),
    parametrised by ``x = (1 - cos beta)/2``. Corners: the trailing edge, the leading edge
    (across which the formula is only finitely differentiable: the polynomial part of the
    thickness changes sign between the surfaces) and, for a cambered section, the points of
    maximum camber (the mean line's curvature jumps).

    Parameters
    ----------
    digits
        Four digits ``"mptt"``: maximum camber ``m/100`` at ``p/10`` of the chord, thickness
        ``tt/100``.
    chord
        Chord length.
    """

    digits: str = "2412"
    chord: float = 1.0
    reoriented: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        d = self.digits
        if not isinstance(d, str):
            raise TypeError(f"digits must be a string of four digits, got {d!r}")
        if len(d) != 4 or not all(ch in "0123456789" for ch in d):
            raise ValueError(f"digits must be four digits like '2412', got {d!r}")
        if int(d[2:]) == 0:
            raise ValueError(f"digits: the thickness (last two digits) must be > 0, got {d!r}")
        if d[0] != "0" and d[1] == "0":
            raise ValueError(f"digits: a cambered section needs the camber position > 0: {d!r}")
        object.__setattr__(self, "chord", check.length("chord", self.chord))
        self._check_boundary()

    @cached_property
    def _parameters(self) -> tuple[float, float, float]:
        m, p, t = int(self.digits[0]) / 100, int(self.digits[1]) / 10, int(self.digits[2:]) / 100
        return (m, p, t) if m > 0.0 else (0.0, 0.0, t)

    def _surface(self, beta, upper: bool, front: bool, eps=None):
        """Point of a surface and its first two derivatives in ``beta``; ``eps = pi - beta``
        when given (near the trailing edge), for the sines without cancellation. The
        thickness is written so that ``yt(1) = 0`` exactly (its coefficients sum to 0: the
        sharp edge); the unit normal of the mean line is ``(-sin theta, cos theta)``
        (compiled: :func:`_kernels.naca_surface`)."""
        from hydrosleigh.shapes._kernels import naca_surface

        beta = np.asarray(beta, dtype=float)
        edge = eps is not None
        flat = np.ravel(np.asarray(eps, dtype=float)) if edge else beta.ravel()
        z, z1, z2 = naca_surface(beta.ravel(), flat, edge, upper, front, *self._parameters,
                                 _THICKNESS_ARRAY)  # fmt: skip
        return tuple(self.chord * v.reshape(beta.shape) for v in (z, z1, z2))

    def _edge_offset(self, eps, upper: bool) -> np.ndarray:
        """``z - z_te`` at ``beta = pi - eps`` on the back of a surface, without cancellation:
        ``x - 1 = -sin^2(eps/2)`` and the thickness and the mean line as polynomials in it
        (both vanish at the edge)."""
        m, p, t = self._parameters
        a0, a1, a2, a3, a4 = _THICKNESS
        e = np.sin(0.5 * np.asarray(eps, dtype=float)) ** 2
        x = 1.0 - e
        # (1 - e)^k - 1 for k = 1..4, then sqrt(1 - e) - 1
        powers = [-e, e * (e - 2.0), -e * (3.0 - e * (3.0 - e)),
                  e * (e * (6.0 - e * (4.0 - e)) - 4.0)]  # fmt: skip
        yt = 5 * t * (-a0 * e / (1.0 + np.sqrt(x)) + a1 * powers[0] + a2 * powers[1]
                      + a3 * powers[2] + a4 * powers[3])  # fmt: skip
        yc = g = np.zeros_like(e)
        if m > 0.0:  # the back of the mean line, k (1 - x)(x + 1 - 2 p), in e = 1 - x
            k = m / (1.0 - p) ** 2
            yc, g = k * e * (2.0 * (1.0 - p) - e), 2.0 * k * (p - x)
        normal = (-g + 1j) / np.sqrt(1 + g * g)
        sign = 1.0 if upper else -1.0
        return self.chord * (-e + 1j * yc + sign * yt * normal)

    def _arc(self, b0: float, b1: float, upper: bool, front: bool) -> Arc:
        def evaluate(s):
            s = np.asarray(s, dtype=float)
            eps = None  # pi - beta from the distance to the trailing edge, near it
            if b0 == math.pi:
                eps = (math.pi - b1) * s
            elif b1 == math.pi:
                eps = (math.pi - b0) * (1.0 - s)
            z, z1, z2 = self._surface(b0 + (b1 - b0) * s, upper, front, eps)
            return z, z1 * (b1 - b0), z2 * (b1 - b0) ** 2

        def relative(x, at_end):
            x = np.asarray(x, dtype=float)
            if (b1 if at_end else b0) == math.pi:  # the trailing edge
                return self._edge_offset(abs(b1 - b0) * x, upper)
            end = 1.0 if at_end else 0.0
            z = evaluate(np.append(end - x if at_end else x, end))[0]  # one call: costly
            return (z[:-1] - z[-1]).reshape(x.shape)

        return Arc(evaluate, relative=relative)

    @property
    def arcs(self) -> tuple[Arc, ...]:
        m, p, _ = self._parameters
        pi = math.pi
        if m == 0.0:
            return (self._arc(pi, 0.0, True, False), self._arc(0.0, pi, False, False))
        bp = math.acos(1.0 - 2.0 * p)
        return (
            self._arc(pi, bp, True, False),
            self._arc(bp, 0.0, True, True),
            self._arc(0.0, bp, False, True),
            self._arc(bp, pi, False, False),
        )

    @property
    def trailing_edge(self) -> TrailingEdge:
        m, p, t = self._parameters
        slope = 2.0 * m / (1.0 - p) ** 2 * (p - 1.0) if m > 0.0 else 0.0
        theta = math.atan(slope)
        a0, a1, a2, a3, a4 = _THICKNESS
        thinning = 5.0 * t * (0.5 * a0 + a1 + 2 * a2 + 3 * a3 + 4 * a4)  # d yt/dx at x = 1
        return TrailingEdge(
            point=complex(self.chord),
            arc=0,
            s=0.0,
            angle=2.0 * math.atan(abs(thinning) * math.cos(theta)),
            direction=cmath.exp(1j * theta),
        )
