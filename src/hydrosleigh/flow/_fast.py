"""The boundary solver's sums without the ``N x N`` Cauchy matrix, for meshes of many nodes.

The Cauchy matrix ``M`` of the mesh on its own nodes is the Gauss rule on every pair (zero on
the diagonal) plus a sparse correction ``S`` on the near pairs (exact weights less the Gauss
rule's, :meth:`Panels.near_weights`); the Gauss rule's sums are those of point charges
``q_j = w_j zeta'_j f_j``, which the fast multipole method gives in ``O(N)``
(:class:`_fmm.Plan`). The system of :func:`_boundary.system` leaves out each corner block's
interaction with itself, ``B`` (sparse too), and multiplies its columns by the block's ``R``;
GMRES solves it with these products (imported on first use, like numba).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import sparse

from hydrosleigh.flow._fmm import Plan
from hydrosleigh.flow._panels import Panels
from hydrosleigh.flow._rcip import Block, self_weights

__all__ = ["FastSystem", "Sums", "cauchy_at", "gmres"]

TWO_PI = 2.0 * math.pi
_RESTART = 40  # GMRES's Krylov vectors: N x _RESTART doubles
_RESTARTS = 20  # at most, a column


def _gauss(p: Panels, cols: np.ndarray, anchor, offset) -> tuple[np.ndarray, np.ndarray]:
    """The Gauss rule's entries ``w_j zeta'_j/(zeta_j - z)`` of the nodes ``cols`` for targets
    ``anchor + offset`` (apart as :func:`_kernels.far` takes them), and ``1/(zeta_j - z)``."""
    inv = 1.0 / ((p.node_anchor[cols] - anchor) + (p.offset[cols] - offset))
    return (p.dz * p.weight)[cols] * inv, inv


class Sums:
    """``M`` of a mesh on its own nodes (:func:`_panels.cauchy_matrix` with ``own``) as a
    product: ``sums @ y``."""

    dtype = np.dtype(complex)

    def __init__(self, p: Panels) -> None:
        self.panels, n, o = p, p.size, p.order
        rows, cols = p.near_pairs(p.z, own=p.panel)
        exact = p.near_weights(cols, p.offset[rows], False, p.node_anchor[rows])
        self._pairs = np.repeat(rows, o), (cols[:, None] * o + np.arange(o)).ravel()
        r, c = self._pairs
        self._values = exact.ravel() - _gauss(p, c, p.node_anchor[r], p.offset[r])[0]
        self.near = sparse.csr_matrix((self._values, (r, c)), shape=(n, n))
        self._wz = p.dz * p.weight
        self._plan = Plan(p.node_anchor, p.offset)

    def __matmul__(self, y: np.ndarray, near=None) -> np.ndarray:
        far = self._plan(self._wz[:, None] * y.reshape(y.shape[0], -1)).reshape(y.shape)
        return far + (self.near if near is None else near) @ y


class FastSystem(Sums):
    """The compressed system of a mesh and its corner blocks (:func:`_boundary.system`) as a
    product, and its solution by GMRES."""

    def __init__(self, p: Panels, blocks: list[Block]) -> None:
        super().__init__(p)
        self.blocks, n = blocks, p.size
        # each block's nodes with themselves: the Gauss rule and the near correction there
        owner = -np.ones(n, int)
        for k, blk in enumerate(blocks):
            owner[blk.nodes] = k
        self._outside = self.near
        if blocks:
            self._index = np.array([blk.nodes for blk in blocks])
            self._r = np.array([blk.R for blk in blocks])
            size = self._index.shape[1]
            br = np.repeat(self._index, size, axis=1).ravel()
            bc = np.tile(self._index, (1, size)).ravel()
            br, bc = br[br != bc], bc[br != bc]
            r, c = self._pairs
            mine = (owner[r] == owner[c]) & (owner[r] >= 0)
            gauss = _gauss(p, bc, p.node_anchor[br], p.offset[br])[0]
            intra = sparse.csr_matrix(
                (
                    np.concatenate([gauss, self._values[mine]]),
                    (np.concatenate([br, r[mine]]), np.concatenate([bc, c[mine]])),
                ),
                shape=(n, n),
            )
            self._outside = (self.near - intra).tocsr()  # less the blocks' own interactions
        self._diagonal = -2.0 * self_weights(p)
        self._diagonal[owner >= 0] = 0.0
        del self._pairs, self._values

    def compressed(self, x: np.ndarray) -> np.ndarray:
        """``x`` with its block parts multiplied by the blocks' ``R``."""
        y = x.copy()
        if self.blocks:
            y[self._index] = np.einsum("bij,bj...->bi...", self._r, x[self._index])
        return y

    def outside(self, y: np.ndarray) -> np.ndarray:
        """``M y`` less each block's interaction with itself."""
        return self.__matmul__(y, self._outside)

    def matvec(self, x: np.ndarray) -> np.ndarray:
        """The system applied to ``x`` (a vector, or vectors as columns)."""
        y = self.compressed(x)
        k = -self.outside(y).imag / math.pi
        diagonal = self._diagonal.reshape(-1, *(1,) * (y.ndim - 1))
        return x + k + diagonal * y + 2.0 * (self.panels.arclength @ y)

    def solve(self, rhs: np.ndarray, rtol: float) -> tuple[np.ndarray, bool]:
        """The system solved for every column of ``rhs`` by :func:`gmres` to the relative
        residual ``rtol``; whether every column got there."""
        x, ok = gmres(self.matvec, rhs, rtol)
        return x, bool(ok.all())


def gmres(apply, rhs: np.ndarray, rtol: float, restart: int = _RESTART,
          cycles: int = _RESTARTS) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """GMRES on the columns of ``rhs`` together: a Krylov space, Hessenberg matrix and Givens
    rotations of its own for each column, and one product ``apply`` (columns in, columns out)
    a step for all of them (the multipole sums take four columns in 1.8 times the time of
    one; one block-diagonal system instead took three times the iterations, measured).
    Restarted every ``restart`` steps, at most ``cycles`` times; a column stops when its true
    residual, relative to its right-hand side, is below ``rtol`` or when a cycle no longer
    halves it: the products' rounding is its floor (a 400-point star: 2e-12 in 40 steps,
    then restarts without end towards 1e-14). Returns the solution and, per column, whether
    it got to ``rtol``."""
    x = np.zeros(rhs.shape)
    scale = np.linalg.norm(rhs, axis=0)
    scale[scale == 0.0] = 1.0
    residual, last = rhs.copy(), np.full(rhs.shape[1], math.inf)
    active = np.ones(rhs.shape[1], bool)
    for cycle in range(cycles + 1):
        if cycle:
            residual = rhs - apply(x)
        error = np.linalg.norm(residual, axis=0) / scale
        active &= (error > rtol) & (error <= 0.5 * last)
        if cycle == cycles or not active.any():
            break
        last = error
        cols = np.nonzero(active)[0]
        x[:, cols] += _cycle(apply, residual[:, cols], rtol * scale[cols], restart)
    return x, error <= rtol


def _cycle(apply, r: np.ndarray, goal: np.ndarray, steps: int) -> np.ndarray:
    """The correction from one cycle of GMRES from the residuals ``r`` (columns), each column
    ending at the step where its residual estimate is below ``goal`` (absolute) or its
    Krylov space is exhausted, the product taking only the columns still going (on a sharp
    star they end at very different steps), up to ``steps``."""
    n, c = r.shape
    beta = np.linalg.norm(r, axis=0)
    v = np.zeros((steps + 1, c, n))  # each column's Krylov vectors contiguous
    v[0] = (r / np.where(beta > 0.0, beta, 1.0)).T
    h = np.zeros((steps + 1, steps, c))
    cs, sn = np.zeros((steps, c)), np.zeros((steps, c))
    g = np.zeros((steps + 1, c))
    g[0] = beta
    end = np.where(beta > 0.0, steps, 0)  # per column: the steps it takes
    for j in range(steps):
        live = np.nonzero(end == steps)[0]
        w = np.ascontiguousarray(apply(v[j, live].T).T)
        for k, col in enumerate(live):  # modified Gram-Schmidt
            for i in range(j + 1):
                h[i, j, col] = v[i, col] @ w[k]
                w[k] -= h[i, j, col] * v[i, col]
        h[j + 1, j, live] = np.linalg.norm(w, axis=1)
        v[j + 1, live] = w / np.where(h[j + 1, j, live] > 0.0, h[j + 1, j, live], 1.0)[:, None]
        for i in range(j):  # the earlier rotations on the new column
            a, b = h[i, j].copy(), h[i + 1, j].copy()
            h[i, j], h[i + 1, j] = cs[i] * a + sn[i] * b, cs[i] * b - sn[i] * a
        a, b = h[j, j], h[j + 1, j]
        d = np.hypot(a, b)
        safe = np.where(d > 0.0, d, 1.0)
        cs[j], sn[j] = np.where(d > 0.0, a / safe, 1.0), b / safe
        h[j, j], h[j + 1, j] = d, 0.0
        g[j + 1], g[j] = -sn[j] * g[j], cs[j] * g[j]
        done = (end == steps) & ((np.abs(g[j + 1]) <= goal) | (d == 0.0))
        end[done] = j + 1
        if not (end == steps).any() or j + 1 == steps:
            break
    k = int(end.max())
    y = np.zeros((k, c))
    for i in range(k - 1, -1, -1):  # back substitution, each column within its own steps
        mine = i < end
        rest = np.einsum("jc,jc->c", h[i, i + 1 : k], y[i + 1 : k])
        y[i] = np.where(mine, (g[i] - rest) / np.where(mine & (h[i, i] != 0.0), h[i, i], 1.0), 0.0)
    return np.einsum("kcn,kc->nc", v[:k], y)


def cauchy_at(
    p: Panels, targets: np.ndarray, y: np.ndarray, leave=None
) -> tuple[np.ndarray, np.ndarray]:
    """``C y`` and ``C' y`` for the matrices ``(C, C')`` of :func:`_panels.cauchy_matrix` of
    the mesh at points off it (``derivative=True``), without them: the multipole sums and
    the near panels' corrections; the pairs ``leave`` (targets, panels) left out (their
    Gauss terms taken off the sums, their exact weights never computed)."""
    wz = p.dz * p.weight
    q = wz[:, None] * y
    sums, slopes = Plan(p.node_anchor, p.offset, targets)(q, derivative=True)
    rows, cols = p.near_pairs(targets)
    shape, o = (targets.size, p.size), p.order
    if leave is not None and len(leave[0]):
        left = np.asarray(leave[0], int), np.asarray(leave[1], int)
        keep = ~np.isin(rows * p.count + cols, left[0] * p.count + left[1])
        rows, cols = rows[keep], cols[keep]
        r = np.repeat(left[0], o)
        c = (left[1][:, None] * o + np.arange(o)).ravel()
        g, inv = _gauss(p, c, targets[r], 0.0)
        sums -= sparse.csr_matrix((g, (r, c)), shape=shape) @ y
        slopes -= sparse.csr_matrix((g * inv, (r, c)), shape=shape) @ y
    if rows.size:
        w, dw = p.near_weights(cols, targets[rows], True)
        r = np.repeat(rows, o)
        c = (cols[:, None] * o + np.arange(o)).ravel()
        g, inv = _gauss(p, c, targets[r], 0.0)
        sums += sparse.csr_matrix((w.ravel() - g, (r, c)), shape=shape) @ y
        slopes += sparse.csr_matrix((dw.ravel() - g * inv, (r, c)), shape=shape) @ y
    return sums, slopes
