"""The boundary integral equation of the exterior flow on panels, and its evaluation.

A complex potential ``w = phi + i psi``, analytic outside the body and zero at infinity, with
``psi`` prescribed on the body up to a constant ``C``, is ``w = -i F`` with ``F`` the Cauchy
integral of a real density ``mu``. The limit from outside gives ``psi = (1/2 - K) mu`` with
the double-layer kernel ``K = Im(dzeta/(zeta - z0))/(2 pi)``, smooth on a smooth arc; its null
space (the constants) is removed by adding ``E mu = oint mu ds``: ``(1/2 - K + E) mu = psi``
has one solution, and ``C = -E mu``. The right-hand side needs no quadrature. On the boundary
``phi = -(1/2 pi) Re oint (mu(zeta) - mu(z0)) dzeta/(zeta - z0)`` (a smooth integrand), and
off it ``w(z) = -(1/2 pi) oint mu dzeta/(zeta - z)``: Gauss-Legendre on far panels, exact
integrals of the panel polynomial on near ones (:func:`_panels.cauchy_matrix`).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numpy.polynomial import legendre
from scipy.linalg import lu_factor, lu_solve

from hydrosleigh.flow._panels import Panels, _projection, cauchy_matrix
from hydrosleigh.flow._rcip import _SPARE, Block, compress, fine_cauchy, self_weights
from hydrosleigh.shapes import Shape
from hydrosleigh.shapes._geometry import _largest_remainder

__all__ = [
    "BoundarySolver",
    "capacity",
    "corners",
    "gradable",
    "graded_size",
    "memory",
    "mesh",
    "minimum_nodes",
    "system",
]

TWO_PI = 2.0 * math.pi
ORDER = 16
_LOW = 4  # nodes a panel on a piecewise-cubic arc (between two knots) get first
_MANY = 32  # with more corners (arcs) than this, panels of ORDER // 2 nodes (see mesh)...
# ... if none turns by more than this: sharper ones left 8-node panels unconverged (a 12-point
# star of 91 and 209 degrees: 1e-10 at 960 nodes; of 64 and 236 degrees: refused at 20 000;
# 16-node panels: 4e-16 at 1152 from 3 to 297 degrees)
_MILD = math.pi / 4
_CHUNK = 2048
# GMRES's relative residual on the fast path, at least (a solve asks for 1e-3 of its
# tolerance: PotentialFlow)
_GMRES = 1e-14
# beyond this many unknowns no N x N matrix: the fast multipole method's sums and sparse
# near corrections (flow/_fast.py), GMRES on their products
_FAST = 3072
# bytes a coarse and a graded node hold on that path, 1.25 times a fit of the peaks (resident
# memory less the interpreter's) of default solves, both meshes of the estimate alive:
# 1000-gon 505 MB (48 000 coarse nodes, 304 000 graded; the 32 000 before), 10 000-gon
# 4.76 GB (480 000, 1 280 000; the 320 000 before)
_COARSE_BYTES = 12_000
_GRADED_BYTES = 200
# targets within this many half chords of a block's inner panels see its graded panels: the
# weighted density there integrates a kernel only as well as degree 15 interpolates it
# (a pole at 4 half chords: 2e-15)
_BLOCK_NEAR = 4.0
_TURN = 0.6  # largest turning of the tangent over a panel, radians
_POINT = 3.0  # longest panel, in its distances from the interior point
_THIN = 0.5  # wedges below this interior angle get blocks of one length on both sides
_BASE = 12  # panels on the perimeter at least
# ... and where a corner keeps its levels in the mesh (not compressed): they are most of the
# first mesh's unknowns, and its plain part of 12 panels is what fails there (Karman-Trefftz
# 17 deg: 1.8e-10 from the plain panels, so three meshes to 1760 nodes; with 16, two to 1344)
_BASE_GRADED = 16
_GRADE = 1e-10  # (length of the panel at a corner)^(1 + exponent) of the singularity
_CONTINUOUS = 1e-3  # |angle - pi|/pi below this: a junction of continuous tangent
_CURVED = 1e-6  # curvature times the size above this: a curved arc (a side: 0 to rounding)


@dataclass(frozen=True)
class Corner:
    """Where arc ``before`` ends and arc ``after`` starts; ``angle`` is the interior angle.
    ``levels`` of dyadic panels resolve it: compressed by RCIP where the arcs are smooth
    functions of their parameter up to the corner (``z - z_corner ~ s^q`` with ``q`` an
    integer: polygons, NACA edges, the Joukowski cusp), else in the mesh itself (a
    Karman-Trefftz edge, ``q = 2 - tau/pi``: no polynomial in ``s`` holds the arc there, and
    the compression's interpolation between levels fails)."""

    before: int
    after: int
    angle: float
    levels: int
    vanishing: float = 1.0  # z - z_corner ~ s^vanishing on the arcs
    compressed: bool = True

    @property
    def warped(self) -> bool:
        """Where ``z - z_corner ~ s^q`` with ``q > 1`` at a graded corner (``z'`` vanishes: a
        Karman-Trefftz trailing edge) the arc continued through the corner
        folds back onto the sides, a pole next to the panels that their Gauss rule cannot
        integrate: there the panels are uniform in ``x^q`` (``x`` the parameter's distance
        from the corner), in which the arc is straight to first order."""
        return not self.compressed and self.vanishing > 1.5


def _direction(arc, at_end: bool) -> complex:
    """The tangent (direction of travel) at an end of arc ``k``; a chord where ``z'`` is zero
    or infinite there."""
    d = complex(arc.evaluate(np.array([1.0 if at_end else 0.0]))[1][0])
    if d != 0.0 and np.isfinite(d):
        return d
    eps = 1e-4
    if arc.relative is not None:
        d = complex(arc.relative(np.array([eps]), at_end)[0])
        return -d if at_end else d
    p = arc.evaluate(np.array([1.0 - eps, 1.0] if at_end else [0.0, eps]))[0]
    return complex(p[1] - p[0])


def _vanishing(arc, at_end: bool) -> tuple[float, bool]:
    """The order ``q`` of ``|z(s) - z(end)| ~ |s - end|^q`` at an end of an arc (1 unless
    ``z'`` vanishes there, 2 at a NACA or Joukowski trailing edge), and whether it is an
    integer: from ``|z|`` at ``x`` and ``2 x`` off the end, which for an arc analytic at the
    end gives ``q`` to ``O(x)`` (``x = 1e-7`` with the arc's offsets, ``1e-4`` without)."""
    if arc.relative is not None:
        x, slack = np.array([1e-7, 2e-7]), 1e-5
        d = np.abs(arc.relative(x, at_end))
    else:
        x, slack = np.array([1e-4, 2e-4]), 1e-3
        s = np.concatenate([[1.0], 1.0 - x]) if at_end else np.concatenate([[0.0], x])
        p = arc.evaluate(s)[0]
        d = np.abs(p[1:] - p[0])
    q = float(np.log2(d[1] / d[0]))
    return float(np.clip(q, 1.0, 4.0)), abs(q - round(q)) < slack


def _levels(angle: float) -> int:
    """Dyadic levels at a corner of interior angle ``angle``. The density there behaves like
    ``r^beta`` with ``beta`` the least non-integer of ``k pi/(2 pi - angle)`` and
    ``k pi/angle``, with a coefficient of the order of ``|pi - angle|/pi``; the innermost
    panel's share of the error is about that times its length to the power ``1 + beta``.
    Where the tangent is continuous only the smoothness of the junction is left (a jump of
    curvature, like ``r^2 log r``): the fewest levels (a NACA section's leading edge and
    maximum camber, measured: 2412, 0012 and 6409 have the same error on their first two
    meshes with them as with the 9 that ``beta = 2`` and a coefficient of 0.01 would give)."""
    strength = abs(angle - math.pi) / math.pi
    if strength < _CONTINUOUS:
        return 2
    exps = [k * math.pi / (2 * math.pi - angle) for k in (1, 2, 3)]
    if angle > 0.0:
        exps += [k * math.pi / angle for k in (1, 2, 3)]
    exps = [e for e in exps if abs(e - round(e)) > 1e-6]
    beta = min(exps) if exps else 2.0
    return max(2, math.ceil(math.log2(min(strength, 1.0) / _GRADE) / (1.0 + beta)))


_CORNERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def corners(shape: Shape, graded: bool = False) -> list[Corner]:
    """The corners of the boundary (a cusp of a periodic arc counts as one); found once a
    shape (every mesh and solver of it asks). ``graded``: with the corners of
    :func:`_gradable` resolved by levels in the mesh instead of compressed (where RCIP can
    fail: NACA 9112, 7115, 9937 and 6137, maximum camber at a tenth of the chord from an edge
    or 37% thick, stalled at estimates of 1e-10 to 2e-7 at 12 000 nodes, falling by 1.0 to
    2.4 times a refinement; graded they converge at 2000 to 3000 nodes; docs/fluid.md)."""
    kept = _CORNERS.setdefault(shape, {})
    if False not in kept:
        kept[False] = _corners(shape)
    if graded and True not in kept:
        arcs = shape.arcs  # built once: a property that makes them
        kept[True] = [replace(c, compressed=False) if _gradable(arcs, c, shape.size) else c
                      for c in kept[False]]  # fmt: skip
    return kept[graded]


def _gradable(arcs, c: Corner, size: float) -> bool:
    """A compressed corner of a turning tangent between two curved arcs, neither of whose
    ``z'`` vanishes there: a NACA section's maximum camber, where the thickness times the
    jump of the mean line's curvature turns the tangent (37 degrees on 9112's lower
    surface)."""
    if not c.compressed or c.vanishing > 1.5:
        return False
    if abs(c.angle - math.pi) / math.pi < _CONTINUOUS:
        return False
    for arc, end in ((arcs[c.before], 1.0), (arcs[c.after], 0.0)):
        _, d1, d2 = arc.evaluate(np.array([end]))
        d1, d2 = complex(d1[0]) / size, complex(d2[0]) / size  # the curvature times the size
        if not abs((d1.conjugate() * d2).imag) > _CURVED * abs(d1) ** 3:
            return False
    return True


def gradable(shape: Shape) -> bool:
    """Whether ``corners(shape, graded=True)`` differ from the corners."""
    return corners(shape, graded=True) != corners(shape)


def _corners(shape: Shape) -> list[Corner]:
    arcs = shape.arcs  # built once: a property that makes them
    out = []
    if shape.periodic:
        te = shape.trailing_edge
        if te is None:
            return []
        return [_corner(0, 0, te.angle, _vanishing(arcs[0], False), _vanishing(arcs[0], True))]
    for k in range(len(arcs)):
        before = (k - 1) % len(arcs)
        t_in = _direction(arcs[before], True)
        t_out = _direction(arcs[k], False)
        turn = float(np.angle(t_out / t_in))
        angle = math.pi - turn
        out.append(_corner(before, k, angle, _vanishing(arcs[before], True),
                           _vanishing(arcs[k], False)))  # fmt: skip
    return out


def _corner(before: int, after: int, angle: float, a: tuple, b: tuple) -> Corner:
    q, compressed = min(a[0], b[0]), a[1] and b[1]
    # levels in s where z' vanishes (q > 1.5) as many as in z: fewer (dyadic in s is 2^q in z)
    # left the NACA and Joukowski foils unconverged (measured)
    levels = _levels(angle) if q > 1.5 else math.ceil(_levels(angle) / q)
    return Corner(before, after, angle, max(2, levels), q, compressed)


def _split(arc, ends: np.ndarray, point: complex) -> np.ndarray:
    """Split panels of one arc until none turns by more than ``_TURN`` or is longer than
    ``_POINT`` times its distance from ``point`` (the circulatory flow's logarithm: inside a
    thin body it is near the boundary, and its data vary on that scale)."""
    x = np.cos(math.pi * (np.arange(9) + 0.5) / 9)  # inside: z' may vanish at an end
    for _ in range(40):
        a, b = ends[:-1], ends[1:]
        s = (0.5 * (a + b))[:, None] + (0.5 * (b - a))[:, None] * x[None, :]
        z, dz, _ = arc.evaluate(s)
        turn = np.abs(np.angle(dz / dz[:, :1])).max(axis=1)
        length = np.abs(dz).mean(axis=1) * (b - a)
        bad = (turn > _TURN) | (length > _POINT * np.abs(z - point).min(axis=1))
        if not bad.any():
            return ends
        ends = np.union1d(ends, 0.5 * (a[bad] + b[bad]))
    return ends


def panel_order(shape: Shape) -> int:
    """Nodes a panel of the meshes without ``nodes``: ``ORDER // 2`` beyond ``_MANY`` corners
    that turn the tangent by ``_MILD`` at most (which halves the unknowns of a polygon of many
    sides), else ``ORDER``."""
    cs = corners(shape)
    if len(cs) > _MANY and all(abs(c.angle - math.pi) <= _MILD for c in cs):
        return ORDER // 2
    return ORDER


def minimum_nodes(shape: Shape, order: int = ORDER, graded: bool = False) -> int:
    """The fewest nodes of a mesh of panels of ``order`` nodes: two panels an arc and the
    corners' own (``graded``: see :func:`corners`)."""
    base = [np.linspace(0.0, 1.0, 3)] * len(shape.arcs)
    return _mesh(shape, 0j, 1.0, base, 0, order, graded).size


def mesh(
    shape: Shape,
    centre: complex,
    scale: float,
    nodes: int | None = None,
    refine: int = 0,
    knots: bool = True,
    graded: bool = False,
) -> Panels:
    """The coarse mesh: panels following arc length and the turning of the tangent (with
    ``nodes``, the longest of them split until there are that many nodes; if they are more,
    the panels spread by arc length); then every such panel split ``refine`` times. On arcs
    with ``breaks`` (the knots of a spline) the panels end on the knots, so that each is a
    polynomial arc that the Gauss rule integrates exactly; without ``nodes`` such a mesh has
    ``_LOW`` nodes a panel and ``refine`` first raises that order, up to ``ORDER``
    (``knots=False``: panels across the knots, for splines of more knots than the budget
    holds). With
    more than ``_MANY`` corners, all mild (each holds four panels), the panels have
    ``ORDER // 2`` nodes (:func:`panel_order`). At a
    compressed corner the two panels next to it on either side have the same length; at a
    thin one the panels halve towards it (uniformly in ``x^q`` where ``z - z_corner ~ s^q``,
    :attr:`Corner.warped`). ``graded``: the corners of ``corners(shape, graded=True)``."""
    base = _base(shape, knots, graded)
    order = ORDER
    if nodes is None and knots and any(arc.breaks for arc in shape.arcs):
        raised = min(refine, ORDER - _LOW)
        order, refine = _LOW + raised, refine - raised
    elif nodes is None:
        order = panel_order(shape)
    if nodes is None:
        return _mesh(shape, centre, scale, base, refine, order, graded)
    # the corners' own panels follow their neighbours (two at a time at a thin corner):
    # correct the count of plain panels, and keep the closest mesh if none is exact
    shares = shape._arc_lengths / shape._arc_lengths.sum()
    total = nodes // ORDER - (minimum_nodes(shape, graded=graded) // ORDER - 2 * len(base))
    tried: dict[int, Panels] = {}
    for _ in range(6):
        if sum(e.size - 1 for e in base) <= total:
            ends = _grow(shape, base, total)
        else:
            ends = [np.linspace(0.0, 1.0, n + 1) for n in _largest_remainder(total, shares, 2)]
        tried[total] = _mesh(shape, centre, scale, ends, refine, order, graded)
        miss = (nodes - tried[total].size) // ORDER
        if miss == 0:
            break
        step = miss if total + miss not in tried else (1 if miss > 0 else -1)
        if total + step in tried or total + step < 2 * len(base):
            break
        total += step
    return min(tried.values(), key=lambda m: abs(m.size - nodes))


_BASES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _base(shape: Shape, knots: bool = True, graded: bool = False) -> list[np.ndarray]:
    """Panel ends on each arc: the arc-length share of ``_BASE`` panels (``_BASE_GRADED``
    with a corner not compressed), or the knots of an arc with ``breaks`` (``knots``), split
    by turning; found once a shape (every mesh of it starts from them; not to be changed in
    place)."""
    kept = _BASES.setdefault(shape, {})
    if (knots, graded) not in kept:
        kept[knots, graded] = _split_arcs(shape, knots, graded)
    return kept[knots, graded]


def _split_arcs(shape: Shape, knots: bool, graded: bool) -> list[np.ndarray]:
    shares = shape._arc_lengths / shape._arc_lengths.sum()
    point = shape.interior_point
    base = _BASE if all(c.compressed for c in corners(shape, graded)) else _BASE_GRADED
    out = []
    for arc, share in zip(shape.arcs, shares, strict=True):
        ends = np.linspace(0.0, 1.0, max(2, math.ceil(base * share)) + 1)
        if arc.breaks and knots:
            ends = np.concatenate([[0.0], arc.breaks, [1.0]])
        out.append(_split(arc, ends, point))
    return out


def _grow(shape: Shape, base: list[np.ndarray], total: int) -> list[np.ndarray]:
    """Split the longest panels (by chord) until there are ``total``."""
    base = [e.copy() for e in base]
    arcs = shape.arcs
    chords = [np.abs(np.diff(arc.evaluate(e)[0])) for arc, e in zip(arcs, base, strict=True)]
    while sum(e.size - 1 for e in base) < total:
        k = int(np.argmax([c.max() for c in chords]))
        j = int(np.argmax(chords[k]))
        mid = 0.5 * (base[k][j] + base[k][j + 1])
        base[k] = np.insert(base[k], j + 1, mid)
        z = arcs[k].evaluate(base[k][j : j + 3])[0]
        chords[k] = np.concatenate([chords[k][:j], np.abs(np.diff(z)), chords[k][j + 1 :]])
    return base


def _reach(arc, x: float, at_end: bool) -> float:
    """``|z - z_end|`` at the parameter's distance ``x`` from an end of an arc."""
    if arc.relative is not None:
        return float(abs(arc.relative(np.array([x]), at_end)[0]))
    p = arc.evaluate(np.array([1.0, 1.0 - x] if at_end else [0.0, x]))[0]
    return float(abs(p[1] - p[0]))


def _balance(arcs, c: Corner, x_a: float, x_b: float) -> tuple[float, float]:
    """The sides of a thin corner's block (parameter lengths ``x_a`` before it, ``x_b``
    after it) shortened to the same distance from the corner: where one side's block faces
    the other's plain panel across the gap, the block's weighted density meets the exact
    near-panel weights, which take it for a polynomial (NACA 0002: 5e-9 with sides of 1.7 to
    1, 1e-12 with 1.2 to 1)."""
    d_a, d_b = _reach(arcs[c.before], x_a, True), _reach(arcs[c.after], x_b, False)
    for _ in range(4):
        if d_a > 1.05 * d_b:
            x_a *= (d_b / d_a) ** (1.0 / c.vanishing)
            d_a = _reach(arcs[c.before], x_a, True)
        elif d_b > 1.05 * d_a:
            x_b *= (d_a / d_b) ** (1.0 / c.vanishing)
            d_b = _reach(arcs[c.after], x_b, False)
    return x_a, x_b


def _mesh(shape, centre, scale, base, refine, order=ORDER, graded=False) -> Panels:
    cs = corners(shape, graded)
    refined = []
    for ends in base:
        for _ in range(refine):
            ends = np.union1d(ends, 0.5 * (ends[1:] + ends[:-1]))
        refined.append(ends)
    block = {}  # (corner, at_end): the parameter length of the block's side (two panels)
    for i, c in enumerate(cs):
        x_a, x_b = 1.0 - refined[c.before][-2], refined[c.after][1]
        if c.compressed and 0.0 < c.angle < _THIN:  # a wedge (at a cusp it made things worse)
            x_a, x_b = _balance(shape.arcs, c, x_a, x_b)
        block[i, True], block[i, False] = x_a, x_b
    touching: dict[int, list] = {}  # per arc: its corners, (index, at the arc's end)
    for i, c in enumerate(cs):
        touching.setdefault(c.after, []).append((i, False))
        touching.setdefault(c.before, []).append((i, True))
    # the parameter length of each compressed corner's block (two panels) at an arc's end
    reserved = {(c.before if at_end else c.after, at_end): 2.0 * block[i, at_end]
                for i, c in enumerate(cs) if c.compressed for at_end in (True, False)}  # fmt: skip
    arcs, a, b, power = [], [], [], []
    for k in range(len(refined)):
        ends = refined[k]
        warp = np.ones(ends.size - 1)
        for i, at_end in sorted(touching.get(k, ())):
            c = cs[i]
            first = 1.0 - ends[-2] if at_end else ends[1]
            end = block[i, at_end]
            q = c.vanishing if c.warped else 1.0
            # compressed: the block's two panels of the same length; else the levels
            shorter = int(end < first * (1.0 - 1e-9))  # then its end is a new one
            steps = end * 2.0 ** (-np.arange(1 - shorter, 2 if c.compressed else
                                             c.levels + 2) / q)  # fmt: skip
            if c.compressed and c.vanishing > 1.5:
                # z - z_c ~ s^q: beyond the block, panels doubling in z up to the next
                # end, so that none is far longer than its distance from the corner
                # (there the density's polynomial in z, for the near-panel weights,
                # would fail: 2e-8 on a NACA edge); a shortened block's old end goes,
                # or it would leave a sliver of a panel
                if shorter:
                    gone = ends.size - 2 if at_end else 1
                    ends, warp = np.delete(ends, gone), np.delete(warp, gone - at_end)
                after = 1.0 - ends[-3 + shorter] if at_end else ends[2 - shorter]
                # nor into the block of a compressed corner at the arc's other end (an
                # aft maximum camber: 1806's first mesh had a block of unequal panels)
                after = min(after, 1.0 - reserved.get((k, not at_end), 0.0))
                grow = end * 2.0 ** (np.arange(1, 12) / c.vanishing)
                steps = np.concatenate([steps, grow[grow < after * (1.0 - 1e-9)]])
            grown = np.union1d(ends, 1.0 - steps if at_end else steps)
            mid = 0.5 * (grown[1:] + grown[:-1])
            warp = warp[np.searchsorted(ends, mid) - 1]  # split panels keep their power
            warp[(mid > 1.0 - end) if at_end else (mid < end)] = q
            ends = grown
        arcs.append(np.full(ends.size - 1, k))
        a.append(ends[:-1])
        b.append(ends[1:])
        power.append(warp)
    return Panels(shape, np.concatenate(arcs), np.concatenate(a), np.concatenate(b), order,
                  centre, scale, refine, np.concatenate(power), graded)  # fmt: skip


def memory(nodes: int, graded: int | None = None) -> int:
    """Bytes a solve holds at its peak for ``nodes`` coarse boundary nodes (this mesh's solver
    and the coarser one's before it): up to ``_FAST`` the complex Cauchy matrix, the system
    and its factors, ``40 N^2``; beyond it ``O(N)``, per coarse node (sparse corrections,
    GMRES's vectors, the blocks' ``R``) and per node of the graded mesh (``graded`` of them,
    :func:`graded_size`; as many as the coarse ones if not given: its data, the blocks'
    levels and interpolations), measured."""
    if nodes <= _FAST:
        return 40 * nodes * nodes
    return _COARSE_BYTES * nodes + _GRADED_BYTES * (nodes if graded is None else graded)


def capacity(limit: float) -> int:
    """The most coarse nodes whose :func:`memory` (no graded nodes beyond them) is within
    ``limit`` bytes."""
    dense = min(_FAST, math.isqrt(int(limit) // 40))
    return max(dense, int(limit // (_COARSE_BYTES + _GRADED_BYTES)))


def graded_size(p: Panels) -> int:
    """Nodes of the graded mesh of ``p`` (:attr:`BoundarySolver.fine`) from its corners'
    levels, before any block is computed: each compressed corner's four coarse panels
    become two times its levels and two (:func:`_rcip.compress`)."""
    blocks = [max(2, c.levels + _SPARE - p.depth) for c in corners(p.shape, p.graded)
              if c.compressed]  # fmt: skip
    return p.size + p.order * sum(2 * (levels + 2) - 4 for levels in blocks)


def system(nodes, cauchy: np.ndarray, blocks: list[Block] = ()) -> np.ndarray:
    """``1 - 2K + 2E`` on ``nodes`` (:class:`Panels`, or any nodes with ``weight``, ``dz``,
    ``d2z`` and ``arclength``) from their Cauchy matrix (``Im``: ``2 pi K`` off the
    diagonal), compressed by the RCIP ``blocks``."""
    a = np.multiply(cauchy.imag, -2.0 / TWO_PI)  # -2 K
    diagonal = np.einsum("ii->i", a)  # a view
    diagonal[:] = -2.0 * self_weights(nodes)
    for blk in blocks:
        a[np.ix_(blk.nodes, blk.nodes)] = 0.0
    a += 2.0 * nodes.arclength[None, :]
    for blk in blocks:
        a[:, blk.nodes] = a[:, blk.nodes] @ blk.R
    diagonal += 1.0
    return a


def _phi(m, mu_src: np.ndarray, mu_own: np.ndarray) -> np.ndarray:
    """``sum_j Re M_ij (mu_j - mu_i)`` for the rows' own densities ``mu_own``: one pass over
    ``M`` (the row sums a column more; complex products for a complex ``M``, BLAS on the
    contiguous matrix, no copy of its real part; or ``M``'s products, :class:`_fast.FastSystem`)."""
    out = (m @ np.column_stack([mu_src, np.ones(len(mu_src))]).astype(m.dtype)).real
    return out[:, :-1] - out[:, -1:] * mu_own


@dataclass(frozen=True, eq=False)
class BoundarySolver:
    """The discretised exterior problem on one coarse mesh, compressed at the corners and
    factored once."""

    panels: Panels
    rtol: float = _GMRES  # GMRES's relative residual beyond ``_FAST`` unknowns

    @cached_property
    def cauchy(self) -> np.ndarray:
        p = self.panels
        return cauchy_matrix(p, p.z, own=p.panel)

    @cached_property
    def blocks(self) -> list[Block]:
        p = self.panels
        out = []
        # the panels are in boundary order, arc by arc
        arcs = np.arange(int(p.arc.max()) + 1)
        first = np.searchsorted(p.arc, arcs, side="left")
        last = np.searchsorted(p.arc, arcs, side="right") - 1
        for c in corners(p.shape, p.graded):
            if not c.compressed:
                continue
            panels = [last[c.before] - 1, last[c.before], first[c.after], first[c.after] + 1]
            nodes = (np.array(panels)[:, None] * p.order + np.arange(p.order)).ravel()
            out.append(compress(p, nodes, c.levels))
        return out

    @cached_property
    def _fast(self):
        """Beyond ``_FAST`` unknowns, the system and ``M`` as products (else ``None``)."""
        if self.panels.size <= _FAST:
            return None
        from hydrosleigh.flow._fast import FastSystem

        return FastSystem(self.panels, self.blocks)

    def _outside(self, y: np.ndarray) -> list[np.ndarray]:
        """Per block, ``M y`` on its nodes summed over the nodes outside it (``M`` the Cauchy
        matrix of the coarse nodes)."""
        if not self.blocks:
            return []
        if self._fast is not None:
            out = self._fast.outside(y)
            return [out[blk.nodes] for blk in self.blocks]
        parts = []
        for blk in self.blocks:
            rest = np.ones(self.panels.size, bool)
            rest[blk.nodes] = False
            parts.append(self.cauchy[blk.nodes][:, rest] @ y[rest])
        return parts

    @cached_property
    def _factors(self):
        """LU factors of the system's transpose (Fortran order as LAPACK wants it: no copy)."""
        a = system(self.panels, self.cauchy, self.blocks)
        return lu_factor(a.T, overwrite_a=True, check_finite=False)

    def solve(self, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(rho~, rho^)`` for the data ``psi`` at the coarse nodes: the transformed density
        and the weighted density (the density itself away from the corners)."""
        if self._fast is not None:
            # not converged in its iterations: the estimate of the next mesh judges it
            tilde = self._fast.solve(2.0 * psi, self.rtol)[0]
            return tilde, self._fast.compressed(tilde)
        tilde = lu_solve(self._factors, 2.0 * psi, trans=1, check_finite=False)
        hat = tilde.copy()
        for blk in self.blocks:
            hat[blk.nodes] = blk.R @ tilde[blk.nodes]
        return tilde, hat

    @cached_property
    def fine(self) -> Panels:
        """The graded mesh: the coarse panels away from the corners, the levels at them."""
        p = self.panels
        power = np.ones(p.count) if p.power is None else p.power
        arc, a, b = [p.arc[self._plain]], [p.a[self._plain]], [p.b[self._plain]]
        q = [power[self._plain]]
        for blk in self.blocks:
            arc.append(blk.fine[0])
            a.append(blk.fine[1])
            b.append(blk.fine[2])
            q.append(np.ones(blk.fine[0].size))
        arc, a, b, q = np.concatenate(arc), np.concatenate(a), np.concatenate(b), np.concatenate(q)
        order = np.lexsort((a, arc))
        self.__dict__["_fine_order"] = order
        out = Panels(p.shape, arc[order], a[order], b[order], p.order, p.centre, p.scale,
                     p.depth, q[order])  # fmt: skip
        # the nodes of the plain panels are the coarse mesh's: only the graded ones evaluated
        plain, n = p.take(self._plain), int(self._plain.sum())
        graded = Panels(p.shape, arc[n:], a[n:], b[n:], p.order, p.centre, p.scale, p.depth,
                        q[n:])  # fmt: skip
        nodes = (order[:, None] * p.order + np.arange(p.order)).ravel()
        both = [np.concatenate(v) for v in zip(plain._nodes, graded._nodes, strict=True)]
        out.__dict__["_nodes"] = tuple(v[order if len(v) == out.count else nodes] for v in both)
        out.__dict__["s"] = np.concatenate([plain.s, graded.s])[nodes]
        return out

    @cached_property
    def _plain(self) -> np.ndarray:
        """Coarse panels in no corner block."""
        p = self.panels
        keep = np.ones(p.count, bool)
        for blk in self.blocks:
            keep[blk.nodes[:: p.order] // p.order] = False
        return keep

    def density(self, tilde: np.ndarray, hat: np.ndarray) -> np.ndarray:
        """The density on the graded mesh (:attr:`fine`)."""
        p = self.panels
        plain = np.repeat(self._plain, p.order)
        parts = [hat[plain].reshape(-1, p.order, hat.shape[1])]
        for blk in self.blocks:
            parts.append(blk.reconstruct(tilde[blk.nodes]).reshape(-1, p.order, hat.shape[1]))
        self.fine  # noqa: B018  (sets the order)
        return np.concatenate(parts)[self._fine_order].reshape(-1, hat.shape[1])

    @cached_property
    def _sections(self) -> list[np.ndarray]:
        """Indices in the graded mesh of its panels from the plain coarse panels, then of
        each block's (in the block's order)."""
        self.fine  # noqa: B018  (sets the order)
        where = np.argsort(self._fine_order)
        out, start = [where[: int(self._plain.sum())]], int(self._plain.sum())
        for blk in self.blocks:
            n = blk.fine[0].size
            out.append(where[start : start + n])
            start += n
        return out

    @cached_property
    def _corner_parts(self):
        """Per block: its graded panels, their Cauchy matrix on themselves and the
        interpolation from the block's coarse nodes to its graded ones (``P`` of the
        compression)."""
        p = self.panels
        out = []
        for blk, sec in zip(self.blocks, self._sections[1:], strict=True):
            own = self.fine.take(sec)
            coarse = blk.nodes[:: p.order] // p.order
            # each graded panel lies in one of the four coarse panels: Legendre interpolation
            # in that panel's parameter
            mid = 0.5 * (own.a + own.b)
            host = np.argmax((own.arc[:, None] == p.arc[coarse]) & (p.a[coarse] <= mid[:, None])
                             & (mid[:, None] <= p.b[coarse]), axis=1)  # fmt: skip
            a, b = p.a[coarse][host], p.b[coarse][host]
            u = (2.0 * own.s.reshape(own.count, p.order) - (a + b)[:, None]) / (b - a)[:, None]
            values = legendre.legvander(u, p.order - 1) @ _projection(p.order)
            interp = np.zeros((own.size, blk.nodes.size))
            for k in range(4):
                mine = np.repeat(host == k, p.order)
                interp[mine, k * p.order : (k + 1) * p.order] = values[host == k].reshape(
                    -1, p.order
                )
            out.append((own, fine_cauchy(blk, own), interp))
        return out

    def boundary(self, tilde: np.ndarray, hat: np.ndarray, psi_fine: np.ndarray):
        """The density and ``w = phi + i psi`` at the nodes of the graded mesh, for the data
        ``psi_fine`` there."""
        p, f = self.panels, self.fine
        mu = self.density(tilde, hat)
        phi = np.empty(mu.shape)
        plain_nodes = np.nonzero(np.repeat(self._plain, p.order))[0]
        sections = self._sections
        rows = (sections[0][:, None] * p.order + np.arange(p.order)).ravel()
        phi[rows] = _phi(self.cauchy if self._fast is None else self._fast, hat, hat)[plain_nodes]
        both = np.column_stack([hat, np.ones(p.size)])
        # the coarse panels outside each block: their sums and row sums at the block's
        # coarse nodes, interpolated to its graded ones as the compression does
        outside = self._outside(both)
        shared: dict[int, tuple[np.ndarray, list]] = {}
        for sec, (_, m_own, interp), out in zip(
            sections[1:], self._corner_parts, outside, strict=True
        ):
            rows = (sec[:, None] * p.order + np.arange(p.order)).ravel()
            out = (interp @ out).real
            phi[rows] = out[:, :-1] - out[:, -1:] * mu[rows]
            shared.setdefault(id(m_own), (m_own, []))[1].append(rows)
        # the graded panels on themselves: the corners of one straight-sided geometry share
        # their matrix (fine_cauchy), so one product (one pass over it) serves them all
        for m_own, group in shared.values():
            both = np.hstack([mu[rows] for rows in group])
            parts = np.split(_phi(m_own, both, both), len(group), axis=1)
            for rows, part in zip(group, parts, strict=True):
                phi[rows] += part
        phi += f.weight[:, None] * f.derivative(mu)
        phi *= -1.0 / TWO_PI
        constant = -(p.arclength @ hat)
        return mu, phi + 1j * (psi_fine + constant[None, :])

    def evaluate(self, targets: np.ndarray, hat: np.ndarray, mu_fine: np.ndarray | None):
        """``w``, ``dw/dzeta`` and the winding number of the boundary at points (scaled frame)
        off the boundary; a point on the boundary counts as outside (the limits from the
        fluid). Points near a corner block see its graded panels in place of its four coarse
        ones, whose exact weights are not summed there at all: at a corner they are large, and
        their difference would lose digits (a cusp's Kutta circulation: 2e-9 dense, 1e-5 on
        the fast path)."""
        p = self.panels
        m, cols = targets.size, hat.shape[1]
        both = np.column_stack([hat, np.ones(p.size)])
        near = []  # per block with targets near it: its coarse panels, the targets, its graded
        if self.blocks and mu_fine is not None:
            mid, half, _ = p.local
            for blk, sec, (own, _, _) in zip(
                self.blocks, self._sections[1:], self._corner_parts, strict=True
            ):
                inner = blk.nodes[p.order : 3 * p.order : p.order] // p.order
                centre = p.anchor[inner] + mid[inner]
                reach = _BLOCK_NEAR * np.abs(half[inner])
                close = np.nonzero((np.abs(targets[:, None] - centre) < reach).any(axis=1))[0]
                if close.size:
                    near.append((blk.nodes[:: p.order] // p.order, close, sec, own))
        if self._fast is not None:
            from hydrosleigh.flow._fast import cauchy_at

            leave = (np.concatenate([np.repeat(close, 4) for _, close, _, _ in near] or [[]]),
                     np.concatenate([np.tile(four, close.size) for four, close, _, _ in near]
                                    or [[]]))  # fmt: skip
            sums = cauchy_at(p, targets, both, leave)
        else:
            sums = np.empty((2, m, cols + 1), complex)
            for start in range(0, m, _CHUNK):
                sl = slice(start, start + _CHUNK)
                c, dc = cauchy_matrix(p, targets[sl], derivative=True)
                sums[0, sl], sums[1, sl] = c @ both, dc @ both
        w, dw = -sums[0][:, :-1] / TWO_PI, -sums[1][:, :-1] / TWO_PI
        winding = (sums[0][:, -1] / (TWO_PI * 1j)).real
        for four, close, sec, own in near:
            fine_rows = (sec[:, None] * p.order + np.arange(p.order)).ravel()
            a, da = cauchy_matrix(own, targets[close], derivative=True)
            if self._fast is not None:  # the four left out of the sums
                w[close] -= (a @ mu_fine[fine_rows]) / TWO_PI
                dw[close] -= (da @ mu_fine[fine_rows]) / TWO_PI
                winding[close] += (a.sum(axis=1) / (TWO_PI * 1j)).real
                continue
            rest = np.ones(p.count, bool)
            rest[four] = False
            b, db = cauchy_matrix(p.take(rest), targets[close], derivative=True)
            nodes = np.repeat(rest, p.order)
            w[close] = -(a @ mu_fine[fine_rows] + b @ hat[nodes]) / TWO_PI
            dw[close] = -(da @ mu_fine[fine_rows] + db @ hat[nodes]) / TWO_PI
        return w, dw, winding
