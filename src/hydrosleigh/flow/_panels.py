"""Panels of Gauss-Legendre nodes on the boundary of a shape, and exact Cauchy integrals of
polynomial densities over them (Helsing and Ojala 2008).

The boundary is cut into panels, intervals ``[a, b]`` of the parameter ``s`` of one arc, each
carrying ``order`` Gauss-Legendre nodes. Every quantity is in the *scaled frame*
``zeta = (z - centre)/scale`` (``scale = shape.size``), so that no result depends on the
magnitude of the coordinates. Near a corner the panels halve in length towards it (dyadic
grading); elsewhere their length follows the arc length and the turning of the tangent.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np
from numpy.polynomial import legendre

from hydrosleigh.shapes import Shape

__all__ = ["Panels", "cauchy_matrix", "gauss"]

TWO_PI = 2.0 * math.pi
NEAR = 1.6  # a target within NEAR half-chords of a panel's midpoint is integrated exactly
_ROUND = 1e-14  # rounding of absolute coordinates (scaled frame: of order 1), and more


_ARCS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def arcs_of(shape: Shape) -> tuple:
    """``shape.arcs``, built once a shape (a polygon's property makes one arc an edge, and
    every corner's panels ask)."""
    if shape not in _ARCS:
        _ARCS[shape] = shape.arcs
    return _ARCS[shape]


@cache
def gauss(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on ``[-1, 1]``."""
    return legendre.leggauss(order)


@cache
def _projection(order: int) -> np.ndarray:
    """Legendre coefficients from values at the Gauss nodes."""
    x, w = gauss(order)
    basis = legendre.legvander(x, order - 1)
    return (basis * w[:, None]).T * ((2 * np.arange(order) + 1) / 2.0)[:, None]


@cache
def _differentiation(order: int) -> np.ndarray:
    x, _ = gauss(order)
    slope = np.column_stack([
        legendre.legval(x, legendre.legder(np.eye(order)[k])) for k in range(order)
    ])  # fmt: skip
    return slope @ _projection(order)


@dataclass(frozen=True, eq=False)
class Panels:
    """Panels ``(arc[k], a[k], b[k])`` with ``order`` Gauss-Legendre nodes each.

    ``z`` are the nodes (scaled frame), ``dz = dz/du`` and ``d2z`` the derivatives in the
    panel's own parameter ``u`` in ``[-1, 1]``, ``weight`` the Gauss weights in ``u``:
    ``dz * weight`` integrates ``dzeta``, ``|dz| * weight`` arc length.
    """

    shape: Shape
    arc: np.ndarray
    a: np.ndarray
    b: np.ndarray
    order: int
    centre: complex
    scale: float
    depth: int = 0  # levels the corners get beyond their own (a refined mesh)
    power: np.ndarray | None = None  # per panel: nodes uniform in x^power (x from its arc end)
    graded: bool = False  # the mesh of ``corners(shape, graded=True)`` (flow/_boundary.py)

    def take(self, keep: np.ndarray) -> Panels:
        """The panels ``keep`` (a mask or indices), their nodes and the near-panel data
        already computed sliced from these, not evaluated again."""
        keep = np.asarray(keep)
        idx = np.nonzero(keep)[0] if keep.dtype == bool else keep  # not O(count) per call
        out = Panels(self.shape, self.arc[idx], self.a[idx], self.b[idx], self.order,
                     self.centre, self.scale, self.depth,
                     None if self.power is None else self.power[idx], self.graded)  # fmt: skip
        nodes = (idx[:, None] * self.order + np.arange(self.order)).ravel()
        shift, offset, dz, d2z, weight, ends = self._nodes
        out.__dict__["_nodes"] = (shift[idx], offset[idx], dz[nodes], d2z[nodes],
                                  weight[nodes], ends[idx])  # fmt: skip
        out.__dict__["s"] = self.s[nodes]
        if "local" in self.__dict__:
            out.__dict__["local"] = tuple(v[idx] for v in self.local)
        for name in ("_vandermonde_inverse", "_shape_coefficients"):
            if name in self.__dict__:
                out.__dict__[name] = self.__dict__[name][idx]
        return out

    @property
    def count(self) -> int:
        return int(self.arc.size)

    @property
    def size(self) -> int:
        return self.count * self.order

    @cached_property
    def _nodes(self):
        """Nodes as ``anchor + offset``: the anchor of a panel is the nearer end of its arc
        where the arc gives offsets from its ends (``Arc.relative``), else 0. Next to a corner
        or a cusp absolute coordinates lose the digits that the distances need; the offsets
        keep them."""
        u, w = gauss(self.order)
        first = (0.5 * (self.a + self.b) < 0.5)[:, None]
        lo = np.where(first, self.a[:, None], 1.0 - self.b[:, None])  # distances from the end
        hi = np.where(first, self.b[:, None], 1.0 - self.a[:, None])
        q = np.ones((self.count, 1)) if self.power is None else self.power[:, None]
        sig_mid, sig_half = 0.5 * (hi**q + lo**q), 0.5 * (hi**q - lo**q)
        sigma = sig_mid + np.where(first, 1.0, -1.0) * sig_half * u[None, :]
        x = sigma ** (1.0 / q)  # distance of the node from the panel's end of the arc
        s = np.where(first, x, 1.0 - x)
        ds = x / (q * sigma) * sig_half
        d2s = np.where(first, 1.0, -1.0) * (1.0 / q - 1.0) * x / (q * sigma**2) * sig_half**2
        ends = np.column_stack([self.a, self.b])
        ends_x = np.where(first, ends, 1.0 - ends)
        anchor = np.zeros(self.count, complex)
        offset = np.empty(s.shape, complex)
        end_offset = np.empty((self.count, 2), complex)
        dz = np.empty(s.shape, complex)
        d2z = np.empty(s.shape, complex)
        arcs = arcs_of(self.shape)
        order = np.argsort(self.arc, kind="stable")
        present, starts = np.unique(self.arc[order], return_index=True)
        groups = np.split(order, starts[1:]) if self.count else []
        for k, here in zip(present, groups, strict=True):
            arc = arcs[k]
            # the nodes, and the panels' ends or the arc's, in one call (the arcs are costly)
            extra = ends[here].ravel() if arc.relative is None else np.array([0.0, 1.0])
            n, rows = here.size * s.shape[1], (here.size, s.shape[1])
            zk, d1, d2 = arc.evaluate(np.append(s[here], extra))
            zk, tail = zk[:n].reshape(rows), zk[n:]
            d1, d2 = d1[:n].reshape(rows), d2[:n].reshape(rows)
            dz[here] = d1 * ds[here]
            d2z[here] = d2 * ds[here] ** 2 + d1 * d2s[here]
            if arc.relative is None:
                offset[here] = zk
                end_offset[here] = tail.reshape(-1, 2)
                continue
            start, stop = tail
            if self.shape.periodic:
                stop = start  # one point: one anchor, or rounding would part the sides
            near_start = first[here, 0]
            anchor[here] = np.where(near_start, start, stop)
            for rows, at_end in ((here[near_start], False), (here[~near_start], True)):
                if rows.size:  # the nodes and the ends in one call
                    both = arc.relative(np.concatenate([x[rows].ravel(), ends_x[rows].ravel()]),
                                        at_end)  # fmt: skip
                    offset[rows] = both[: x[rows].size].reshape(-1, x.shape[1])
                    end_offset[rows] = both[x[rows].size :].reshape(-1, 2)
        shift = (anchor - self.centre) / self.scale
        self.__dict__["s"] = s.ravel()
        return (
            shift,
            (offset / self.scale),
            (dz / self.scale).ravel(),
            (d2z / self.scale).ravel(),
            np.tile(w, self.count),
            end_offset / self.scale,
        )

    @property
    def anchor(self) -> np.ndarray:
        """Anchor of each panel (scaled frame)."""
        return self._nodes[0]

    @cached_property
    def node_anchor(self) -> np.ndarray:
        return np.repeat(self.anchor, self.order)

    @cached_property
    def offset(self) -> np.ndarray:
        """Offset of each node from its panel's anchor."""
        return self._nodes[1].ravel()

    @cached_property
    def z(self) -> np.ndarray:
        return self.node_anchor + self.offset

    @property
    def dz(self) -> np.ndarray:
        return self._nodes[2]

    @property
    def d2z(self) -> np.ndarray:
        return self._nodes[3]

    @property
    def weight(self) -> np.ndarray:
        return self._nodes[4]

    @cached_property
    def panel(self) -> np.ndarray:
        """Panel index of each node."""
        return np.repeat(np.arange(self.count), self.order)

    @cached_property
    def arclength(self) -> np.ndarray:
        """Arc-length weights of the nodes."""
        return np.abs(self.dz) * self.weight

    @property
    def s(self) -> np.ndarray:
        """Arc parameter of each node."""
        self._nodes  # noqa: B018  (sets it)
        return self.__dict__["s"]

    @cached_property
    def local(self):
        """Per panel: midpoint ``m`` (its offset from the anchor), half chord ``h`` and the
        nodes ``tau = (z - m)/h``."""
        ends = self._nodes[5]
        m = 0.5 * (ends[:, 0] + ends[:, 1])
        h = 0.5 * (ends[:, 1] - ends[:, 0])
        tau = (self._nodes[1] - m[:, None]) / h[:, None]
        return m, h, tau

    @cached_property
    def _vandermonde_inverse(self) -> np.ndarray:
        """``V^-1`` with ``V[j, k] = P_k(tau_j)`` of each panel: coefficients in Legendre
        polynomials of the complex ``tau`` from values (well conditioned, the ``tau_j`` being
        close to the Gauss nodes)."""
        tau = self.local[2]
        v = np.empty((*tau.shape, self.order), complex)
        v[..., 0] = 1.0
        v[..., 1] = tau
        for k in range(1, self.order - 1):
            v[..., k + 1] = ((2 * k + 1) * tau * v[..., k] - k * v[..., k - 1]) / (k + 1)
        return np.linalg.inv(v)

    @cached_property
    def _shape_coefficients(self) -> np.ndarray:
        """Legendre coefficients in ``u`` of ``tau(u)`` of each panel (rows)."""
        return self.local[2] @ _projection(self.order).T

    @property
    def differentiation(self) -> np.ndarray:
        """``D`` with ``(D f)_j = df/du`` at the nodes of a panel from its nodal values."""
        return _differentiation(self.order)

    def derivative(self, values: np.ndarray) -> np.ndarray:
        """``d/du`` of nodal values (first axis) panel by panel."""
        shaped = values.reshape(self.count, self.order, -1)
        return (self.differentiation @ shaped).reshape(values.shape)  # matmul: 10x einsum

    def _lens(self, panel: np.ndarray, tau0: np.ndarray) -> np.ndarray:
        """``+1``/``-1`` where ``tau0`` lies between the panel's curve and its chord (the curve
        bulging down/up), else 0. A point on the curve counts as on the fluid's side (the
        right of the counter-clockwise boundary): the integrals are then the exterior limits.

        The curve's point above or below ``tau0`` comes from Newton's method on the panel's
        polynomial ``tau(u)``, which is the arc to the accuracy of the nodes."""
        out = np.zeros(tau0.size)
        maybe = np.nonzero(np.abs(tau0.real) < 1.0)[0]
        if maybe.size == 0:
            return out
        from hydrosleigh.flow._kernels import bulge as curve

        bulge = curve(self._shape_coefficients[panel[maybe]], tau0.real[maybe])
        y = tau0.imag[maybe]
        on = np.abs(y - bulge) <= 1e-11 * (1.0 + np.abs(bulge))
        up = bulge > 0.0
        inside = np.where(up, (y > 0.0) & ((y < bulge) | on), (y < 0.0) & (y > bulge) & ~on)
        out[maybe] = np.where(inside, np.where(up, -1.0, 1.0), 0.0)
        return out

    def near_weights(
        self,
        panel: np.ndarray,
        target: np.ndarray,
        derivative: bool = False,
        anchor: np.ndarray | None = None,
    ):
        """Weights ``W`` (pairs, order) with ``int_panel f dzeta/(zeta - z) = W @ f`` exactly for
        ``f`` a polynomial of degree ``< order`` in ``zeta`` (and, with ``derivative``, also
        ``int f dzeta/(zeta - z)^2``): Helsing and Ojala's method with Legendre polynomials
        of ``tau`` for the basis; the moments ``r_k = int P_k(tau) dtau/(tau - tau0)`` follow
        from Bonnet's recursion, ``r_0`` a logarithm on the branch of the curve
        (:meth:`_lens`). A target may be given as ``anchor + target`` (an offset)."""
        m, h, _ = self.local
        base = -self.anchor[panel] if anchor is None else anchor - self.anchor[panel]
        tau0 = (base + (target - m[panel])) / h[panel]
        from hydrosleigh.flow._kernels import near

        w, dw = near(tau0, self._lens(panel, tau0), self._vandermonde_inverse, panel, h,
                     derivative)  # fmt: skip
        return (w, dw) if derivative else w

    def near_pairs(self, targets: np.ndarray, own: np.ndarray | None = None):
        """``(target, panel)`` pairs with the target within ``NEAR`` half chords of the panel's
        midpoint (a target's own panel, ``own``, left out; with ``own`` the targets are the
        nodes)."""
        offset, h, _ = self.local
        m = offset + self.anchor
        radius = NEAR * np.abs(h)
        # a coarse screen by boxes in absolute coordinates (widened by their rounding: panels
        # next to a corner can be shorter than it), then the exact test on the offsets
        lo_x, hi_x = m.real - radius - _ROUND, m.real + radius + _ROUND
        order = np.argsort(lo_x)
        lo_sorted = lo_x[order]
        reach = np.maximum.accumulate(hi_x[order])
        rows, cols = [], []
        tx = targets.real
        first = np.searchsorted(reach, tx, side="left")
        last = np.searchsorted(lo_sorted, tx, side="right")
        count = np.maximum(last - first, 0)
        if count.sum():
            rows = np.repeat(np.arange(targets.size), count)
            start = np.repeat(first - np.cumsum(count) + count, count)
            cols = order[np.arange(count.sum()) + start]
            if own is None:
                d = (targets[rows] - self.anchor[cols]) - offset[cols]
            else:
                d = self.node_anchor[rows] - self.anchor[cols]
                d += self.offset[rows] - offset[cols]
            keep = np.abs(d) < radius[cols]
            rows, cols = rows[keep], cols[keep]
        else:
            rows = cols = np.zeros(0, int)
        if own is not None:
            keep = cols != own[rows]
            rows, cols = rows[keep], cols[keep]
        return rows, cols


def _target(panels: Panels, targets, rows, own):
    """Offsets and anchors of the targets ``rows`` for :meth:`Panels.near_weights`."""
    if own is None:
        return targets[rows], None
    return panels.offset[rows], panels.node_anchor[rows]


def cauchy_matrix(
    panels: Panels, targets: np.ndarray, own: np.ndarray | None = None, derivative: bool = False
):
    """``M`` with ``sum_j M[i, j] f_j = oint f dzeta/(zeta - z_i)`` for densities ``f``
    polynomial on each panel: the Gauss rule, exact weights on near panels. ``own`` gives the
    panel of a target that is a node (its own panel keeps the Gauss weights and a zero on the
    diagonal). With ``derivative``, also the matrix of ``oint f dzeta/(zeta - z_i)^2``."""
    from hydrosleigh.flow._kernels import far

    wz = panels.dz * panels.weight
    anchor = panels.node_anchor
    if own is not None:
        t_anchor, t_offset = anchor, panels.offset
    else:
        t_anchor, t_offset = np.asarray(targets, complex), np.zeros(len(targets), complex)
    m, dm = far(t_anchor, t_offset, anchor, panels.offset, wz, own is not None, derivative)
    rows, cols = panels.near_pairs(targets, own)
    if rows.size:
        order = panels.order
        idx = cols[:, None] * order + np.arange(order)[None, :]
        if derivative:
            t, anchor = _target(panels, targets, rows, own)
            w, dw = panels.near_weights(cols, t, True, anchor)
            dm[rows[:, None], idx] = dw
        else:
            t, anchor = _target(panels, targets, rows, own)
            w = panels.near_weights(cols, t, False, anchor)
        m[rows[:, None], idx] = w
    return (m, dm) if derivative else m
