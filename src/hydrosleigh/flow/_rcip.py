"""Recursively compressed inverse preconditioning (RCIP) at the corners.

At a corner the density is singular and needs panels halving towards it, dozens of levels
deep; RCIP (J. Helsing, *Solving integral equations on piecewise smooth boundaries using the
RCIP method: a tutorial*, 2018) solves on the coarse mesh instead. For the second-kind
equation ``(I + K) rho = g``, split ``K = K* + K°`` with ``K*`` the interaction of the four
coarse panels next to a corner (two on each side) with themselves. With
``rho~ = (I + K*) rho`` the equation becomes ``(I + K° R) rho~ = g`` on the coarse mesh, with
the compressed inverse ``R = P_W^T (I + K*_fine)^-1 P`` (``P`` interpolates from the coarse
panels to the graded ones, ``P_W`` is its weighted counterpart), computed level by level:

    R_i = P_W^T (F{R_(i-1)^-1} + I° + K°_i)^-1 P,   F{R_0^-1} = I* + K*_1,

on six panels per level (three on each side, halving towards the corner). The fine density
follows by running the levels backwards: ``rho_fine = (I + K*_fine)^-1 P rho~``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.polynomial import legendre

from hydrosleigh.flow._panels import NEAR, Panels, cauchy_matrix, gauss

__all__ = ["Block", "compress", "double_layer", "fine_cauchy"]

TWO_PI = 2.0 * math.pi


def self_weights(p: Panels) -> np.ndarray:
    """The diagonal of ``K``: the limit ``w Im(z''/(2 z')) / 2 pi`` of its kernel at a node."""
    return p.weight * (p.d2z / (2.0 * p.dz)).imag / TWO_PI


def double_layer(p: Panels) -> np.ndarray:
    """``-2 K`` on the mesh's nodes (the operator of ``(1 - 2K) mu = 2 psi``), with the exact
    diagonal (:func:`self_weights`) and exact near-panel weights."""
    k = cauchy_matrix(p, p.z, own=p.panel).imag / TWO_PI
    k[np.diag_indices_from(k)] = self_weights(p)
    return -2.0 * k


def _halves(order: int) -> tuple[np.ndarray, np.ndarray]:
    """``Q`` (2 order x order): values at the Gauss nodes of the two halves of a panel from
    those of the panel, and its weighted transpose ``Q_W = W^-1 Q^T W_halves``."""
    x, w = gauss(order)
    coef = np.linalg.solve(legendre.legvander(x, order - 1), np.eye(order))
    q = np.vstack([legendre.legvander(0.5 * (x - 1.0), order - 1) @ coef,
                   legendre.legvander(0.5 * (x + 1.0), order - 1) @ coef])  # fmt: skip
    qw = (q * np.concatenate([w, w])[:, None] / 2.0).T / w[:, None]
    return q, qw


@dataclass(frozen=True, eq=False)
class Block:
    """The compressed corner: ``nodes`` (64 coarse node indices in boundary order), ``R``,
    and the levels kept for the reconstruction."""

    nodes: np.ndarray
    R: np.ndarray
    steps: list  # per level: its solution on the outer panels, the map to the next inner rho~
    fine: tuple[np.ndarray, np.ndarray, np.ndarray]  # arc, a, b of the graded panels
    key: tuple | None = None  # the same for corners of one straight-sided geometry

    def reconstruct(self, tilde: np.ndarray) -> np.ndarray:
        """The density on the graded panels (boundary order) from ``rho~`` on ``nodes``."""
        o = tilde.shape[0] // 4
        outer_a, outer_b = [], []
        x = tilde
        for solve, chain in self.steps[::-1]:
            y = solve @ x
            if chain is None:
                inner = y
                break
            outer_a.append(y[:o])
            outer_b.append(y[o:])
            x = chain @ x
        return np.concatenate([*outer_a, inner, *outer_b[::-1]])


def _level_kernels(local: Panels, levels: int) -> np.ndarray:
    """``-2 K`` on each level's six panels (``(levels, 6 order, 6 order)``), all levels in one
    pass: Gauss weights, exact diagonals, exact weights for near panels of the same level."""
    order = local.order
    size = 6 * order
    anchor = local.node_anchor.reshape(levels, size)
    offset = local.offset.reshape(levels, size)
    wz = (local.dz * local.weight).reshape(levels, size)
    from hydrosleigh.flow._kernels import far

    m = np.empty((levels, size, size), complex)
    for i in range(levels):  # the Gauss rule, the compiled loop (a third of numpy's time)
        m[i] = far(anchor[i], offset[i], anchor[i], offset[i], wz[i], True, False)[0]
    idx = np.arange(size)
    # near pairs within each level (Panels.near_pairs' test, on the level's six panels only)
    mid, half, _ = local.local
    close = np.abs((anchor[:, :, None] - local.anchor.reshape(levels, 1, 6))
                   + (offset[:, :, None] - mid.reshape(levels, 1, 6)))  # fmt: skip
    close = close < NEAR * np.abs(half).reshape(levels, 1, 6)
    close[:, idx, idx // order] = False  # a node's own panel
    lev, node, col = np.nonzero(close)
    if lev.size:
        rows = lev * size + node
        w = local.near_weights(lev * 6 + col, local.offset[rows], False, local.node_anchor[rows])
        m.reshape(levels * size, 6, order)[rows, col] = w  # a view: basic indexing's speed
    k = m.imag / TWO_PI
    k[:, idx, idx] = (local.weight * (local.d2z / (2.0 * local.dz)).imag).reshape(
        levels, size
    ) / TWO_PI
    return -2.0 * k


@cache
def _operators(order: int) -> tuple[np.ndarray, np.ndarray]:
    """``P`` (type c to type b: the two inner coarse panels halved) and ``P_W^T``."""
    q, qw = _halves(order)
    o = order
    prolong = np.zeros((6 * o, 4 * o))
    restrict = np.zeros((4 * o, 6 * o))
    prolong[:o, :o] = prolong[5 * o :, 3 * o :] = np.eye(o)
    restrict[:o, :o] = restrict[3 * o :, 5 * o :] = np.eye(o)
    prolong[o : 3 * o, o : 2 * o] = prolong[3 * o : 5 * o, 2 * o : 3 * o] = q
    restrict[o : 2 * o, o : 3 * o] = restrict[2 * o : 3 * o, 3 * o : 5 * o] = qw
    return prolong, restrict


_CACHE: dict = {}
_CACHE_SIZE = 1024
_SPARE = 4  # levels beyond the corner's own on the first mesh (refinements take one each)


_LEVELS: dict = {}  # the recursion after each level, per curved corner (see compress)
_LEVELS_SIZE = 1024


def _level_key(p: Panels, arcs: tuple, h_a: float, h_b: float, levels: int) -> tuple:
    # the sides to 12 digits: a refined mesh halves them up to a rounding of 1 - a
    return (id(p.shape), p.centre, p.scale, p.order, arcs, float(f"{h_a:.12e}"),
            float(f"{h_b:.12e}"), levels)  # fmt: skip


def compress(p: Panels, nodes: np.ndarray, levels: int) -> Block:
    """The compressed inverse of the corner whose four coarse panels hold ``nodes`` (in
    boundary order: two on the arc ending at the corner, two on the arc leaving it), with
    ``_SPARE`` levels more than ``levels`` on the first mesh and one less on each refinement:
    the innermost panel stays that of the first mesh, and the block of a refined mesh (sides
    halved, one level less) is the recursion of the first one stopped a level early, kept
    (``_LEVELS``, and ``_CACHE`` for straight sides) and not computed again."""
    order = p.order
    panels = nodes[::order] // order
    arc_a, arc_b = int(p.arc[panels[0]]), int(p.arc[panels[3]])
    h_a, h_b = 1.0 - float(p.a[panels[1]]), float(p.b[panels[2]])
    levels = max(2, levels + _SPARE - p.depth)
    edges = np.append(2.0 ** np.arange(1.0, -levels - 1.0, -1.0), 0.0)  # 2, 1, ..., 0
    fine_a, fine_b = 1.0 - h_a * edges, h_b * edges[::-1]
    arc = np.array([arc_a] * (levels + 2) + [arc_b] * (levels + 2))
    fine = (arc, np.concatenate([fine_a[:-1], fine_b[:-1]]),
            np.concatenate([fine_a[1:], fine_b[1:]]))  # fmt: skip
    d = 2.0 ** (np.arange(1, levels + 1) - levels)[:, None]
    a = np.hstack([1.0 - h_a * 2 * d, 1.0 - h_a * d, 1.0 - h_a * 0.5 * d, 0 * d, h_b * 0.5 * d,
                   h_b * d])  # fmt: skip
    b = np.hstack([1.0 - h_a * d, 1.0 - h_a * 0.5 * d, 1.0 + 0 * d, h_b * 0.5 * d, h_b * d,
                   h_b * 2 * d])  # fmt: skip
    here = _level_key(p, (arc_a, arc_b), h_a, h_b, levels)
    if here in _LEVELS and _LEVELS[here][0] is p.shape:
        _, r, steps = _LEVELS[here]
        return Block(nodes, r, steps, fine)
    local = Panels(p.shape, np.tile([arc_a] * 3 + [arc_b] * 3, levels), a.ravel(), b.ravel(),
                   order, p.centre, p.scale)  # fmt: skip
    key = None
    if not np.any(local.d2z):  # straight sides: the same wedge at every scale
        dz = local.dz.reshape(levels, 6 * order)
        ratio = abs(dz[-1, 0]) / abs(dz[-1, -1])
        turn = np.angle(dz[-1, -1] / dz[-1, 0])
        key = (round(float(turn), 13), round(float(ratio), 13), levels, order)
        if key in _CACHE:
            r, steps = _CACHE[key]
            return Block(nodes, r, steps, fine, key)
    kernels = _level_kernels(local, levels)
    prolong, restrict = _operators(order)
    # rows and columns in the order outer (32), inner (64), so that the blocks are slices
    o, n = order, 2 * order
    turn = np.r_[0:o, 5 * o : 6 * o, o : 5 * o]
    kernels = kernels[:, turn][:, :, turn]
    kernels[:, np.arange(6 * o), np.arange(6 * o)] += 1.0
    prolong, restrict = prolong[turn], restrict[:, turn]
    steps = []
    r = None
    for i in range(levels):
        m = kernels[i]
        if r is None:
            solve = np.linalg.solve(m, prolong)
            steps.append((solve[np.argsort(turn)], None))
        else:
            # the inner block of the level's matrix is R_(i-1)^-1: eliminated by its Schur
            # complement, no inverse (the inner solution is R_(i-1) times ``chain``)
            b, c = m[:n, n:], m[n:, :n]
            br = b @ r
            x_o = np.linalg.solve(m[:n, :n] - br @ c, prolong[:n] - br @ prolong[n:])
            chain = prolong[n:] - c @ x_o
            solve = np.vstack([x_o, r @ chain])
            steps.append((x_o, chain))
        r = restrict @ solve
        # the block of sides d[i] h and i + 1 levels
        if key is None:
            scale = float(d[i, 0])
            at = _level_key(p, (arc_a, arc_b), h_a * scale, h_b * scale, i + 1)
            _LEVELS[at] = (p.shape, r, steps[:])
        else:
            _CACHE[(*key[:2], i + 1, order)] = (r, steps[:])
    for kept, size in ((_LEVELS, _LEVELS_SIZE), (_CACHE, _CACHE_SIZE)):
        while len(kept) > size:
            kept.pop(next(iter(kept)))
    return Block(nodes, r, steps, fine, key)


_FINE: dict = {}
_FINE_SIZE = 16


def fine_cauchy(blk: Block, own: Panels) -> np.ndarray:
    """The real part of the Cauchy matrix of a corner's graded panels on themselves (what
    ``phi`` sums there, :func:`_boundary._phi`): scale- and rotation-free on straight sides,
    so shared by the corners of one straight-sided geometry; on curved ones that of the
    first mesh holds those of the refined meshes (the same panels without the outermost
    level on each side, see :func:`compress`), which slice it."""
    if blk.key is not None and blk.key in _FINE:
        return _FINE[blk.key]
    n, o = own.count // 2, own.order
    ladder = None
    if blk.key is None:  # the corner by its innermost panels, the same on every mesh
        ladder = (id(own.shape), own.centre, own.scale, o, int(own.arc[0]), int(own.arc[-1]),
                  float(f"{1.0 - own.a[n - 1]:.12e}"), float(f"{own.b[n]:.12e}"))  # fmt: skip
        if ladder in _FINE and _FINE[ladder][0] is own.shape:
            _, a, b, m = _FINE[ladder]
            k = (a.size - own.count) // 2
            if (k >= 0 and 2 * k + own.count == a.size
                    and np.allclose(a[k : a.size - k], own.a, rtol=0.0, atol=1e-13)
                    and np.allclose(b[k : b.size - k], own.b, rtol=0.0, atol=1e-13)):  # fmt: skip
                return m[k * o : (a.size - k) * o, k * o : (a.size - k) * o]
    m = np.ascontiguousarray(cauchy_matrix(own, own.z, own=own.panel).real)
    if ladder is not None:
        _FINE[ladder] = (own.shape, own.a, own.b, m)
    elif blk.key is not None:
        _FINE[blk.key] = m
    while len(_FINE) > _FINE_SIZE:
        _FINE.pop(next(iter(_FINE)))
    return m
