"""Compiled terms of the body-vortex vector field (numba; imported on first use).

Plain arrays in and out. The state is ``y = (k, p1, p2, theta, x, y, Re zeta_1, Im zeta_1,
..., Re zeta_N, Im zeta_N)``: the body's impulses ``mu = I xi``, its pose and the vortices'
positions in the circle plane of the fin-frame map ``Z = F(zeta) = sum_n b_n zeta^(1 - n)``.
``h_m = sum_n conj(b_n) b_(n+m)`` (``m >= 1``) are the coefficients of
``S(zeta) = sum_m h_m zeta^-m``, the part of ``|F|^2`` on ``|zeta| = 1`` analytic outside it.
The equations and their derivation are in ``docs/vortices.md``.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True, nogil=True, error_model="numpy")
_INV_TWO_PI_I = -0.5j / math.pi  # 1 / (2 pi i)


@_jit
def _reciprocal(z):
    """``1 / z`` as ``conj(z) / |z|^2``: no branches (numba's complex division has them)."""
    return np.conj(z) * (1.0 / (z.real * z.real + z.imag * z.imag))


@_jit
def _velocity(Iinv, y):
    """``xi = Iinv mu`` (a 3 x 3 product written out: no BLAS call)."""
    xi = np.empty(3)
    for i in range(3):
        xi[i] = Iinv[i, 0] * y[0] + Iinv[i, 1] * y[1] + Iinv[i, 2] * y[2]
    return xi


@_jit
def _geometry(y, b, h):
    """``zeta_k``, ``F``, ``F'``, ``F''``, ``S``, ``S'`` at every vortex."""
    n = (y.size - 6) // 2
    zeta = np.empty(n, np.complex128)
    f0 = np.empty(n, np.complex128)
    f1 = np.empty(n, np.complex128)
    f2 = np.empty(n, np.complex128)
    s0 = np.empty(n, np.complex128)
    s1 = np.empty(n, np.complex128)
    for k in range(n):
        z = complex(y[6 + 2 * k], y[7 + 2 * k])
        q = _reciprocal(z)
        zeta[k] = z
        a, d1, d2 = b[0] * z + b[1], b[0] + 0j, 0j
        power = 1.0 + 0j  # q^(j - 1)
        for j in range(2, b.size):
            power *= q
            a += b[j] * power
            d1 -= (j - 1) * b[j] * power * q
            d2 += (j - 1) * j * b[j] * power * q * q
        f0[k], f1[k], f2[k] = a, d1, d2
        a, d1, power = 0j, 0j, 1.0 + 0j
        for m in range(1, h.size + 1):
            power *= q
            a += h[m - 1] * power
            d1 -= m * h[m - 1] * power * q
        s0[k], s1[k] = a, d1
    return zeta, f0, f1, f2, s0, s1


@numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"reassoc", "contract"})
def _pair_sums(x, y, ix, iy, gam):
    """The O(N^2) sums ``sum_j gam_j (1/(zeta_k - zeta_j) [j != k] - 1/(zeta_k - image_j))``
    in real arithmetic (``1/d = conj(d) / |d|^2``), one branch-free loop that LLVM
    vectorises: ``|d|^2 + 1e-300`` makes the term ``j = k`` an exact ``0 * 1e300 = 0``."""
    n = x.size
    out = np.empty(n, np.complex128)
    for k in range(n):
        xk, yk = x[k], y[k]
        sr, si = 0.0, 0.0
        for j in range(n):
            dx, dy = xk - x[j], yk - y[j]
            q = 1.0 / (dx * dx + dy * dy + 1e-300)
            ex, ey = xk - ix[j], yk - iy[j]
            r = 1.0 / (ex * ex + ey * ey)
            sr += gam[j] * (dx * q - ex * r)
            si += gam[j] * (ey * r - dy * q)
        out[k] = complex(sr, si)
    return out


@_jit
def field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, dy):
    """Write the vector field at ``y`` into ``dy``; return the fin's multiplier ``lambda``
    (0 without the fin, ``fin = False``)."""
    n = gam.size
    xi = _velocity(Iinv, y)
    omega, v1, v2 = xi[0], xi[1], xi[2]
    vel = complex(v1, v2)
    c, a0 = b[0], b[1]
    zeta, f0, f1, f2, _, s1 = _geometry(y, b, h)
    x, y_, ix, iy = np.empty(n), np.empty(n), np.empty(n), np.empty(n)  # structure of arrays
    for k in range(n):
        x[k], y_[k] = zeta[k].real, zeta[k].imag
        image = _reciprocal(np.conj(zeta[k]))
        ix[k], iy[k] = image.real, image.imag
    sums = _pair_sums(x, y_, ix, iy, gam)
    total = kappa + np.sum(gam)
    pv, dpv, dkv = 0j, 0j, 0.0
    for k in range(n):
        zk, inv = zeta[k], _reciprocal(f1[k])
        q = _reciprocal(zk)
        image = np.conj(q)
        w = (vel * np.conj(c) * q * q + np.conj(vel) * (f1[k] - c) - 1j * omega * s1[k]
             + (total * q + sums[k] - 0.5 * gam[k] * f2[k] * inv) * _INV_TWO_PI_I)  # fmt: skip
        rel = np.conj(w * inv) - vel - 1j * omega * f0[k]  # dZ/dt in the body frame
        dz = rel * inv
        dy[6 + 2 * k], dy[7 + 2 * k] = dz.real, dz.imag
        g = rho * gam[k]
        pv += -1j * g * (a0 + c * (zk - image))
        dpv += -1j * g * c * (dz + np.conj(dz) * image * image)
        dkv += -g * ((np.conj(f0[k]) * rel).real - (s1[k] * dz).real)
    p = complex(y[1], y[2]) + 1j * rho * complex(alpha, beta) + pv
    dp = -1j * omega * p + 1j * rho * total * vel - dpv
    dy[0] = (vel * np.conj(p)).imag - dkv
    dy[1], dy[2] = dp.real, dp.imag
    lam = 0.0
    if fin:
        lam = -(Iinv[2, 0] * dy[0] + Iinv[2, 1] * dy[1] + Iinv[2, 2] * dy[2]) / Iinv[2, 2]
        dy[2] += lam
    cos, sin = math.cos(y[3]), math.sin(y[3])
    dy[3], dy[4], dy[5] = omega, v1 * cos - v2 * sin, v1 * sin + v2 * cos
    return lam


@_jit
def rhs(t, y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin):
    """The vector field ``dy/dt`` (scipy's signature)."""
    dy = np.empty(y.size)
    field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, dy)
    return dy


@_jit
def invariants(ys, Iinv, rho, kappa, alpha, beta, gam, b, h, fin):
    """Rows ``(energy, Px, Py, A, lambda)`` at the states ``ys`` (columns): the energy, the
    linear and angular impulse in the space frame (about its origin) and the fin force."""
    out = np.empty((5, ys.shape[1]))
    dy = np.empty(ys.shape[0])
    n = gam.size
    for i in range(ys.shape[1]):
        y = ys[:, i].copy()
        zeta, f0, f1, _, s0, _ = _geometry(y, b, h)
        xi = _velocity(Iinv, y)
        kinetic = 0.5 * (xi[0] * y[0] + xi[1] * y[1] + xi[2] * y[2])
        pair, total = 0.0, kappa
        pv, kv = 0j, 0.0
        for k in range(n):
            zk = zeta[k]
            g = gam[k]
            pair += g * g * (math.log(abs(f1[k])) + math.log(abs(zk * np.conj(zk) - 1.0)))
            pair -= 2.0 * g * (g + kappa) * math.log(abs(zk))
            for j in range(k + 1, n):
                zj = zeta[j]
                gg = 2.0 * g * gam[j]
                pair += gg * (math.log(abs(zk * np.conj(zj) - 1.0)) - math.log(abs(zk - zj)))
                pair -= gg * (math.log(abs(zk)) + math.log(abs(zj)))
            pv += -1j * rho * g * (b[1] + b[0] * (zk - 1.0 / np.conj(zk)))
            kv += -0.5 * rho * g * (abs(f0[k]) ** 2 - 2.0 * s0[k].real)
            total += g
        p = complex(y[1], y[2]) + 1j * rho * complex(alpha, beta) + pv
        turn = complex(math.cos(y[3]), math.sin(y[3]))
        zb = complex(y[4], y[5])
        impulse = turn * p - 1j * rho * total * zb
        out[0, i] = kinetic + rho * pair / (4.0 * math.pi)
        out[1, i], out[2, i] = impulse.real, impulse.imag
        kv -= 0.5 * rho * kappa * np.sum(np.abs(b) ** 2)  # the bound vorticity of kappa
        out[3, i] = y[0] + kv + (np.conj(zb) * turn * p).imag - 0.5 * rho * total * abs(zb) ** 2
        out[4, i] = field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, dy)
    return out


@_jit
def clearance(y, b, h):
    """``(gap, separation)``: the least ``(|zeta| - 1) |F'(zeta)|`` over the vortices (about
    their distance to the boundary) and the least distance between two vortices."""
    zeta, f0, f1, _, _, _ = _geometry(y, b, h)
    gap, separation = math.inf, math.inf
    for k in range(zeta.size):
        gap = min(gap, (abs(zeta[k]) - 1.0) * abs(f1[k]))
        for j in range(k + 1, zeta.size):
            separation = min(separation, abs(f0[k] - f0[j]))
    return gap, separation
