"""A fast multipole method for the Cauchy sums ``f(z_i) = sum_j q_j/(zeta_j - z_i)`` (and
``sum_j q_j/(zeta_j - z_i)^2``) of the boundary solver (numba, imported on first use).

Sources and targets are each held in a binary tree of boxes, split at the median of their
longer side down to ``_LEAF`` points; a dual traversal of both trees pairs the boxes: a pair
whose radii sum to less than ``_THETA`` times the distance of their centres interacts by a
multipole expansion of ``_TERMS`` terms turned into a local one (Greengard and Rokhlin's
shifts in complex form, scaled by the boxes' radii), two leaves that are not so separated
directly. The error of a separated pair is about ``_THETA^_TERMS`` of its sum; the lists of
pairs are found once (:class:`Plan`) and applied to any number of charges.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["Plan"]

_OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}
_LEAF = 40
_THETA = 0.4
_TERMS = 24  # 0.4^24 = 3e-10 of a separated pair's sum at worst; 5e-14 of the sums (measured)


@numba.njit(**_OPTIONS)
def _tree(x, y, leaf):
    """Boxes of a binary tree over the points ``(x, y)``: the permutation that makes every
    box a range ``start:stop``, its two children (-1 for a leaf), centre and radius."""
    n = x.size
    perm = np.arange(n)
    cap = max(1, 4 * (n // leaf + 1))
    start = np.empty(cap, np.int64)
    stop = np.empty(cap, np.int64)
    child = -np.ones((cap, 2), np.int64)
    centre = np.empty(cap, np.complex128)
    radius = np.empty(cap)
    start[0], stop[0] = 0, n
    count = 1
    k = 0
    while k < count:
        a, b = start[k], stop[k]
        idx = perm[a:b]
        xs, ys = x[idx], y[idx]
        lo_x, hi_x, lo_y, hi_y = xs.min(), xs.max(), ys.min(), ys.max()
        c = complex(0.5 * (lo_x + hi_x), 0.5 * (lo_y + hi_y))
        centre[k] = c
        r = 0.0
        for i in range(b - a):
            r = max(r, abs(complex(xs[i], ys[i]) - c))
        radius[k] = r
        if b - a > leaf and r > 0.0:
            key = xs if hi_x - lo_x >= hi_y - lo_y else ys
            perm[a:b] = idx[np.argsort(key, kind="mergesort")]
            mid = a + (b - a) // 2
            child[k, 0], child[k, 1] = count, count + 1
            start[count], stop[count] = a, mid
            start[count + 1], stop[count + 1] = mid, b
            count += 2
        k += 1
    return perm, start[:count], stop[:count], child[:count], centre[:count], radius[:count]


@numba.njit(**_OPTIONS)
def _pairs(t_child, t_centre, t_radius, s_child, s_centre, s_radius, theta):
    """The dual traversal: the separated pairs (target box, source box) and the pairs of
    leaves that are not."""
    far = []
    near = []
    stack = [(0, 0)]
    while len(stack):
        t, s = stack.pop()
        d = abs(t_centre[t] - s_centre[s])
        if t_radius[t] + s_radius[s] < theta * d:
            far.append((t, s))
            continue
        t_leaf, s_leaf = t_child[t, 0] < 0, s_child[s, 0] < 0
        if t_leaf and s_leaf:
            near.append((t, s))
        elif s_leaf or (not t_leaf and t_radius[t] >= s_radius[s]):
            stack.append((t_child[t, 0], s))
            stack.append((t_child[t, 1], s))
        else:
            stack.append((t, s_child[s, 0]))
            stack.append((t, s_child[s, 1]))
    f = np.empty((len(far), 2), np.int64)
    for i in range(len(far)):
        f[i, 0], f[i, 1] = far[i]
    m = np.empty((len(near), 2), np.int64)
    for i in range(len(near)):
        m[i, 0], m[i, 1] = near[i]
    return f, m


@numba.njit(**_OPTIONS)
def _binomials(n):
    c = np.zeros((n, n))
    for i in range(n):
        c[i, 0] = 1.0
        for j in range(1, i + 1):
            c[i, j] = c[i - 1, j - 1] + c[i - 1, j]
    return c


@numba.njit(**_OPTIONS)
def _shift(ratio, shift, binom, out):
    """``C(m, j) ratio^j shift^(m - j)`` into ``out``: the binomial expansion that moves an
    expansion scaled by one box's radius to another centre and radius (both ways: multipole
    to the parent, local to the child, in their own scaled variables)."""
    p = out.shape[0]
    lp = np.empty(p)
    sp = np.empty(p, np.complex128)
    lp[0], sp[0] = 1.0, 1.0
    for m in range(1, p):
        lp[m] = lp[m - 1] * ratio
        sp[m] = sp[m - 1] * shift
    for m in range(p):
        for j in range(m + 1):
            out[m, j] = binom[m, j] * lp[j] * sp[m - j]


@numba.njit(**_OPTIONS)
def _add_shifted(shift, x, out, up):
    """``out += shift x`` (``up``: a child's multipole expansion to its parent) or
    ``out += shift^T x`` (a parent's local expansion to its child), column by column."""
    p, cols = shift.shape[0], x.shape[1]
    for m in range(p):
        for j in range(m + 1):
            for col in range(cols):
                if up:
                    out[m, col] += shift[m, j] * x[j, col]
                else:
                    out[j, col] += shift[m, j] * x[m, col]


@numba.njit(**_OPTIONS)
def _apply(q, s_z, s_anchor, s_offset, s_start, s_stop, s_child, s_centre, s_radius,
           t_anchor, t_offset, t_start, t_stop, t_child, t_centre, t_radius,
           far, near, same, derivative, terms):  # fmt: skip
    """The sums for the charges ``q`` (sources in tree order, columns) at the targets (in
    tree order): upward pass, separated pairs, leaves directly, downward pass. ``same``:
    the targets are the sources (the term ``i == j`` left out)."""
    p, cols = terms, q.shape[1]
    binom = _binomials(2 * p)
    shift = np.zeros((p, p), np.complex128)
    multi = np.zeros((s_start.size, p, cols), np.complex128)
    for k in range(s_start.size - 1, -1, -1):  # children come after their parent
        c, r = s_centre[k], s_radius[k]
        scale = 1.0 / r if r > 0.0 else 1.0
        if s_child[k, 0] < 0:
            for j in range(s_start[k], s_stop[k]):
                u = (s_z[j] - c) * scale
                power = 1.0 + 0.0j
                for m in range(p):
                    for col in range(cols):
                        multi[k, m, col] += q[j, col] * power
                    power *= u
            continue
        for ch in (s_child[k, 0], s_child[k, 1]):
            _shift(s_radius[ch] * scale, (s_centre[ch] - c) * scale, binom, shift)
            _add_shifted(shift, multi[ch], multi[k], True)
    local = np.zeros((t_start.size, p, cols), np.complex128)
    a = np.empty((p, cols), np.complex128)
    for i in range(far.shape[0]):
        t, s = far[i, 0], far[i, 1]
        d = t_centre[t] - s_centre[s]
        u, v = s_radius[s] / d, -t_radius[t] / d
        power = 1.0 + 0.0j
        for k in range(p):
            for col in range(cols):
                a[k, col] = multi[s, k, col] * power
            power *= u
        power = -1.0 / d
        for m in range(p):
            for col in range(cols):
                total = 0.0j
                for k in range(p):
                    total += binom[k + m, m] * a[k, col]
                local[t, m, col] += power * total
            power *= v
    for k in range(t_start.size):
        if t_child[k, 0] < 0:
            continue
        c, r = t_centre[k], t_radius[k]
        scale = 1.0 / r if r > 0.0 else 1.0
        for ch in (t_child[k, 0], t_child[k, 1]):
            _shift(t_radius[ch] * scale, (t_centre[ch] - c) * scale, binom, shift)
            _add_shifted(shift, local[k], local[ch], False)
    rows = t_anchor.size
    out = np.zeros((rows, cols), np.complex128)
    dout = np.zeros((rows if derivative else 0, cols), np.complex128)
    for k in range(t_start.size):
        if t_child[k, 0] >= 0:
            continue
        c, r = t_centre[k], t_radius[k]
        scale = 1.0 / r if r > 0.0 else 1.0
        for i in range(t_start[k], t_stop[k]):
            u = (t_anchor[i] + t_offset[i] - c) * scale
            for col in range(cols):
                value = local[k, p - 1, col]
                slope = 0.0j
                for m in range(p - 2, -1, -1):
                    slope = slope * u + value
                    value = value * u + local[k, m, col]
                out[i, col] += value
                if derivative:
                    dout[i, col] += slope * scale
    for i in range(near.shape[0]):
        t, s = near[i, 0], near[i, 1]
        for it in range(t_start[t], t_stop[t]):
            ta, to = t_anchor[it], t_offset[it]
            for js in range(s_start[s], s_stop[s]):
                if same and it == js:
                    continue
                d = (s_anchor[js] - ta) + (s_offset[js] - to)
                x, y = d.real, d.imag
                h = 1.0 / (x * x + y * y)
                inv = complex(x * h, -y * h)
                for col in range(cols):
                    g = q[js, col] * inv
                    out[it, col] += g
                    if derivative:
                        dout[it, col] += g * inv
    return out, dout


class Plan:
    """The trees and pairs of sources ``anchor + offset`` and targets (the sources
    themselves when ``targets`` is ``None``; else points, or ``(anchor, offset)``)."""

    def __init__(self, anchor: np.ndarray, offset: np.ndarray, targets=None) -> None:
        z = anchor + offset
        self.same = targets is None
        src = _tree(z.real.copy(), z.imag.copy(), _LEAF)
        self._perm = src[0]
        self._src = (z[src[0]], anchor[src[0]], offset[src[0]], *src[1:])
        if self.same:
            t_anchor, t_offset, tgt = anchor, offset, src
        else:
            t_anchor, t_offset = targets if isinstance(targets, tuple) else (
                np.asarray(targets, complex), np.zeros(len(targets), complex))  # fmt: skip
            t = t_anchor + t_offset
            tgt = _tree(t.real.copy(), t.imag.copy(), _LEAF)
        self._tperm = tgt[0]
        self._tgt = (t_anchor[tgt[0]], t_offset[tgt[0]], *tgt[1:])
        self._far, self._near = _pairs(tgt[3], tgt[4], tgt[5], src[3], src[4], src[5], _THETA)

    @staticmethod
    def memory(sources: int, targets: int) -> int:
        """Bytes of the trees and expansions (an upper estimate) for four columns."""
        boxes = 4 * (sources + targets) // _LEAF + 8
        return 16 * 4 * _TERMS * boxes + 64 * (sources + targets)

    def __call__(self, q: np.ndarray, derivative: bool = False):
        """``sum_j q_j/(zeta_j - z_i)`` (and the sum over ``(zeta_j - z_i)^2``) for charges
        ``q`` (sources, columns)."""
        q = np.asarray(q, complex)
        flat = q.ndim == 1
        q2 = q.reshape(q.shape[0], -1)[self._perm]
        out, dout = _apply(np.ascontiguousarray(q2), *self._src, *self._tgt, self._far,
                           self._near, self.same, derivative, _TERMS)  # fmt: skip
        back = np.empty_like(out)
        back[self._tperm] = out
        if flat:
            back = back[:, 0]
        if not derivative:
            return back
        dback = np.empty_like(dout)
        dback[self._tperm] = dout
        return back, (dback[:, 0] if flat else dback)

    @property
    def pairs(self) -> tuple[int, int]:
        return len(self._far), len(self._near)
