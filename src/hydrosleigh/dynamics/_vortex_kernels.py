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
_fast = numba.njit(cache=True, nogil=True, error_model="numpy", fastmath={"reassoc", "contract"})
_INV_TWO_PI_I = -0.5j / math.pi  # 1 / (2 pi i)


@_jit
def _geometry(y, b, h):
    """``zeta_k``, ``F``, ``F'``, ``S`` at every vortex (:func:`_series`)."""
    n = (y.size - 6) // 2
    work = np.empty((14, n))
    for k in range(n):
        x, v = y[6 + 2 * k], y[7 + 2 * k]
        r = 1.0 / (x * x + v * v)
        work[0, k], work[1, k], work[2, k], work[3, k] = x, v, x * r, v * r
    _series(b, h, work[:4], work[4:])
    return (work[0] + 1j * work[1], work[4] + 1j * work[5], work[6] + 1j * work[7],
            work[10] + 1j * work[11])  # fmt: skip


@_fast
def _series(b, h, soa, out):
    """``F``, ``F'``, ``F''``, ``S``, ``S'`` (rows of ``out``, real and imaginary parts) at
    the vortices ``zeta = soa[0] + i soa[1]`` (``soa[2:4]``: ``1/conj(zeta)``) by Horner's
    rule in ``q = 1/zeta``, each step on all of them at once (loops that LLVM vectorises);
    ``out`` holds the sums on the way."""
    n = soa.shape[1]
    qr, qi = soa[2], soa[3]  # q = conj(image)
    out[:] = 0.0  # T(q) = sum_(j >= 2) b_j q^(j - 1), T'(q), T''(q) / 2; U(q) = S, U'(q)
    for j in range(b.size - 1, 0, -1):
        bj = b[j] if j > 1 else 0j  # the last step multiplies by q (no constant term)
        for k in range(n):
            q = complex(qr[k], -qi[k])
            t0, t1 = complex(out[0, k], out[1, k]), complex(out[2, k], out[3, k])
            t2 = complex(out[4, k], out[5, k]) * q + t1
            t1 = t1 * q + t0
            t0 = t0 * q + bj
            out[0, k], out[1, k], out[2, k], out[3, k] = t0.real, t0.imag, t1.real, t1.imag
            out[4, k], out[5, k] = t2.real, t2.imag
    for m in range(h.size, -1, -1):  # U(q) = sum_(m >= 1) h_m q^m
        hm = h[m - 1] if m > 0 else 0j
        for k in range(n):
            q = complex(qr[k], -qi[k])
            u0 = complex(out[6, k], out[7, k])
            u1 = complex(out[8, k], out[9, k]) * q + u0
            u0 = u0 * q + hm
            out[6, k], out[7, k], out[8, k], out[9, k] = u0.real, u0.imag, u1.real, u1.imag
    c, a0 = b[0], b[1]
    for k in range(n):
        q = complex(qr[k], -qi[k])
        q2 = q * q
        t1, t2 = complex(out[2, k], out[3, k]), complex(out[4, k], out[5, k])
        f0 = c * complex(soa[0, k], soa[1, k]) + a0 + complex(out[0, k], out[1, k])
        f1 = c - q2 * t1  # F' = c - q^2 T'
        f2 = 2.0 * q2 * q * (t1 + q * t2)  # F'' = q^3 (2 T' + q T'')
        s1 = -q2 * complex(out[8, k], out[9, k])  # S' = -q^2 U'
        out[0, k], out[1, k], out[2, k], out[3, k] = f0.real, f0.imag, f1.real, f1.imag
        out[4, k], out[5, k], out[8, k], out[9, k] = f2.real, f2.imag, s1.real, s1.imag


@_fast
def _pair_sums(x, y, c, sr, si):
    """Add ``sum_(j != k) c_j / ((zeta_k - zeta_j) w_kj)``, ``w_kj = zeta_k conj(zeta_j) - 1``,
    to ``sr + i si`` at every vortex ``zeta_k = x_k + i y_k``. With ``c_j = Gamma_j
    (|zeta_j|^2 - 1)`` the term is vortex ``j``'s and its image's, ``Gamma_j (1/(zeta_k -
    zeta_j) - 1/(zeta_k - 1/conj(zeta_j)))``. Each unordered pair once: the mirror ``(j, k)``
    is ``-c_k / ((zeta_k - zeta_j) conj(w_kj))``, of the same modulus, so one division for both
    (``1/M = conj(M)/|M|^2``), in a loop over ``j < k`` that LLVM vectorises."""
    for k in range(1, x.size):
        xk, yk, ck = x[k], y[k], c[k]
        ar, ai = 0.0, 0.0
        for j in range(k):
            dx, dy = xk - x[j], yk - y[j]
            wr, wi = xk * x[j] + (yk * y[j] - 1.0), yk * x[j] - xk * y[j]
            p1, p2, p3, p4 = dx * wr, dy * wi, dx * wi, dy * wr
            mr, mi = p1 - p2, p3 + p4  # M = (zeta_k - zeta_j) w
            inv = 1.0 / (mr * mr + mi * mi)
            t, u = c[j] * inv, ck * inv
            ar += t * mr
            ai -= t * mi
            sr[j] -= u * (p1 + p2)  # (zeta_k - zeta_j) conj(w) = p1 + p2 + i (p4 - p3)
            si[j] += u * (p4 - p3)
        sr[k] += ar
        si[k] += ai


@_jit
def field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, torque, force, dy):
    """Write the vector field at ``y`` into ``dy``; return the fin's multiplier ``lambda``
    (0 without the fin, ``fin = False``). ``torque`` and ``force`` (along the fin) are
    further generalised forces on the body (actuation, drag; 0 for none)."""
    n = gam.size
    omega = Iinv[0, 0] * y[0] + Iinv[0, 1] * y[1] + Iinv[0, 2] * y[2]
    v1 = Iinv[1, 0] * y[0] + Iinv[1, 1] * y[1] + Iinv[1, 2] * y[2]
    v2 = Iinv[2, 0] * y[0] + Iinv[2, 1] * y[1] + Iinv[2, 2] * y[2]
    vel = complex(v1, v2)
    work = np.empty((17, n))  # structure of arrays: zeta, image, c; F, F', F'', S, S'; sums
    soa = work[:5]
    total = kappa
    for k in range(n):
        xk, yk = y[6 + 2 * k], y[7 + 2 * k]
        r2 = xk * xk + yk * yk
        r = 1.0 / r2
        soa[0, k], soa[1, k], soa[2, k], soa[3, k] = xk, yk, xk * r, yk * r
        soa[4, k] = gam[k] * (r2 - 1.0)
        work[15, k], work[16, k] = 0.0, 0.0
        total += gam[k]
    _series(b, h, soa, work[5:15])
    _pair_sums(soa[0], soa[1], soa[4], work[15], work[16])
    return _assemble(
        y, work, omega, vel, rho, kappa, alpha, beta, total, gam, b, Iinv, fin, torque, force, dy
    )


@_fast
def _assemble(
    y, work, omega, vel, rho, kappa, alpha, beta, total, gam, b, Iinv, fin, torque, force, dy
):
    """The vortices' velocities and the body's equations from the terms in ``work``."""
    n = gam.size
    c, a0 = b[0], b[1]
    pv, dpv, dkv = 0j, 0j, 0.0
    for k in range(n):
        zk = complex(work[0, k], work[1, k])
        image = complex(work[2, k], work[3, k])
        q = np.conj(image)
        f0, f1 = complex(work[5, k], work[6, k]), complex(work[7, k], work[8, k])
        f2, s1 = complex(work[9, k], work[10, k]), complex(work[13, k], work[14, k])
        inv = np.conj(f1) * (1.0 / (f1.real * f1.real + f1.imag * f1.imag))
        r2 = zk.real * zk.real + zk.imag * zk.imag
        sums = complex(work[15, k], work[16, k]) - gam[k] * np.conj(zk) * (1.0 / (r2 - 1.0))
        w = (vel * np.conj(c) * q * q + np.conj(vel) * (f1 - c) - 1j * omega * s1
             + (total * q + sums - 0.5 * gam[k] * f2 * inv) * _INV_TWO_PI_I)  # fmt: skip
        rel = np.conj(w * inv) - vel - 1j * omega * f0  # dZ/dt in the body frame
        dz = rel * inv
        dy[6 + 2 * k], dy[7 + 2 * k] = dz.real, dz.imag
        g = rho * gam[k]
        pv += -1j * g * (a0 + c * (zk - image))
        dpv += -1j * g * c * (dz + np.conj(dz) * image * image)
        dkv += -g * ((np.conj(f0) * rel).real - (s1 * dz).real)
    p = complex(y[1], y[2]) + 1j * rho * complex(alpha, beta) + pv
    dp = -1j * omega * p + 1j * rho * total * vel - dpv
    dy[0] = (vel * np.conj(p)).imag - dkv + torque
    dy[1], dy[2] = dp.real + force, dp.imag
    lam = 0.0
    if fin:
        lam = -(Iinv[2, 0] * dy[0] + Iinv[2, 1] * dy[1] + Iinv[2, 2] * dy[2]) / Iinv[2, 2]
        dy[2] += lam
    cos, sin = math.cos(y[3]), math.sin(y[3])
    dy[3], dy[4], dy[5] = omega, vel.real * cos - vel.imag * sin, vel.real * sin + vel.imag * cos
    return lam


@_jit
def rhs(t, y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin):
    """The vector field ``dy/dt`` (scipy's signature)."""
    dy = np.empty(y.size)  # scipy keeps the array it is given: a new one each call
    field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, 0.0, 0.0, dy)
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
        zeta, f0, f1, s0 = _geometry(y, b, h)
        xi = Iinv @ y[:3]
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
        out[4, i] = field(y, Iinv, rho, kappa, alpha, beta, gam, b, h, fin, 0.0, 0.0, dy)
    return out


@_jit
def clearance(y, b, h):
    """``(gap, separation)``: the least ``(|zeta| - 1) |F'(zeta)|`` over the vortices (about
    their distance to the boundary) and the least distance between two vortices."""
    zeta, f0, f1, _ = _geometry(y, b, h)
    gap, separation = math.inf, math.inf
    for k in range(zeta.size):
        gap = min(gap, (abs(zeta[k]) - 1.0) * abs(f1[k]))
        for j in range(k + 1, zeta.size):
            separation = min(separation, abs(f0[k] - f0[j]))
    return gap, separation
