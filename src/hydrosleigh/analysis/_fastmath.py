"""Branch-free ``sin``/``cos``, ``atan`` and ``log`` for numba loops that LLVM vectorises.

The C library's scalar calls stop LLVM from vectorising a loop; these are polynomials and
selects only, inlined into the caller. They are the fdlibm kernels (Sun Microsystems, freely
distributable; also in FreeBSD and musl) with the branches turned into selects:

* :func:`sincos`: ``x = k pi/2 + r`` with ``k = rint(2x/pi)`` and ``r`` as a double-double
  (Cody-Waite with three parts of ``pi/2`` and fused multiply-adds, so ``x - k P1`` is exact),
  then the ``__kernel_sin``/``__kernel_cos`` polynomials on ``|r| <= pi/4`` with the tail of
  ``r`` as their correction. Valid for ``|x| <= SINCOS_LIMIT``; beyond, the reduction loses
  its precision and the callers use the C library instead (:func:`out_of_range`).
* :func:`atan`: fdlibm's five intervals chosen by selects, one division, one polynomial.
* :func:`log_sum`: ``log(hi + lo)`` for a positive normal ``hi`` and a small ``lo``: the
  exponent and mantissa from the bits (``x = 2^k (1 + f)``, ``1 + f`` in
  ``[sqrt2/2, sqrt2)``), ``lo`` folded into ``f``, and fdlibm's ``e_log`` polynomial in
  ``s = f / (2 + f)``. With :func:`log1p`'s two-sum it gives ``log1p`` to full relative
  precision.

Measured (``tests/test_fastmath.py``; worst over 10^6-10^7 random points per range against
long double and mpmath, in ulps of the correctly rounded result): :func:`sincos` 0.78 for
``|x| <= SINCOS_LIMIT`` (correctly rounded at the floats nearest ``k pi/2``, where the result
is down to ``6e-19``); :func:`atan` 0.82 for any float; :func:`atan_ratio` 1.45 for ``x = 0``
or ``2^-1000 <= x <= 2^1021``; :func:`log` 0.84 and :func:`log_sum` 1.32 for positive normal
arguments; :func:`log1p` 1.18 for ``x > -1``; :func:`expm1` 1.80 for any ``x`` (``-1`` below
``-37``, ``inf`` above ``log(DBL_MAX)``); :func:`tanh` 2.58 for any ``x``. So every result is
within ``1e-15`` *relative* of numpy's (worst ``4.9e-16``, tanh), with numpy's signed zeros,
infinities and nan where the domain allows them. :func:`two_sum` and :func:`two_prod` are exact
(``|a b| >= 2^-969``); :func:`dd_add` errs by at most ``3 u^2 (|a| + |b|)`` (``u = 2^-53``;
relative for operands of one sign, not under cancellation), :func:`dd_mul` by ``5 u^2 |a b|``
(measured ``3.8 u^2``).

This module imports numba: load it only from compiled code paths. Its functions are inlined
into the kernels of other modules, whose numba cache is keyed on their own files only: after
editing this module alone, delete the caches (``find src -name "*.nb[ic]" -delete``).
"""

from __future__ import annotations

import math

import numba
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = [
    "SINCOS_LIMIT", "atan", "atan_ratio", "dd_add", "dd_mul", "expm1", "log", "log1p", "log_sum",
    "out_of_range", "sincos", "tanh", "two_prod", "two_sum", "wide_vectors",
]  # fmt: skip

OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy", "fastmath": {"contract"}}
"""Options of every kernel: cached machine code, IEEE division (no checks, as numpy)."""

inline = numba.njit(**OPTIONS, inline="always")
jit = numba.njit(**OPTIONS)

SINCOS_LIMIT = 2.0**30
"""``|x|`` up to which :func:`sincos` reduces its argument to full precision."""

# pi/2 = P1 + P2 + P3 to 160 bits; 2/pi rounded
_P1, _P2, _P3 = 1.5707963267948966, 6.123233995736766e-17, -1.4973849048591698e-33
_TWO_OVER_PI = 0.6366197723675814
# fdlibm k_sin.c and k_cos.c
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
# fdlibm s_atan.c: atan(0.5), atan(1), atan(1.5), atan(inf) as hi + lo, and the polynomial
_ATAN_HI = (0.4636476090008061, 0.7853981633974483, 0.982793723247329, 1.5707963267948966)
_ATAN_LO = (2.2698777452961687e-17, 3.061616997868383e-17, 1.3903311031230998e-17,
            6.123233995736766e-17)  # fmt: skip
_AT = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
       -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
       6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
       -3.65315727442169155270e-02, 1.62858201153657823623e-02)  # fmt: skip
# fdlibm e_log.c
_LG1, _LG2, _LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
_LG4, _LG5 = 2.222219843214978396e-01, 1.818357216161805012e-01
_LG6, _LG7 = 1.531383769920937332e-01, 1.479819860511658591e-01
_LN2_HI, _LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10  # hi: 32 bits
_LN2, _LN2_TAIL = 0.6931471805599453, 2.3190468138462996e-17  # ln 2 to 106 bits
_INV_LN2 = 1.4426950408889634
_EXP = tuple(1.0 / math.factorial(j) for j in range(14))  # exp(r) - 1 - r = r^2 sum r^j/j!
_SQRT_HALF_BITS = 0x3FE6A09E00000000  # high word of sqrt(2)/2: the mantissa's split point
_ONE_BITS = 0x3FF0000000000000
_MANTISSA = 0x000FFFFFFFFFFFFF


def _llvm_call(name: str, arity: int):
    """An intrinsic calling the LLVM float64 intrinsic ``llvm.<name>`` (vectorisable)."""

    def typer(typingctx, *args):
        if len(args) != arity or not all(isinstance(a, types.Float) for a in args):
            return None

        def codegen(context, builder, sig, llargs):
            double = ir.DoubleType()
            fnty = ir.FunctionType(double, [double] * arity)
            fn = builder.module.declare_intrinsic(f"llvm.{name}", [double], fnty)
            return builder.call(fn, [context.cast(builder, v, t, types.float64)
                                     for v, t in zip(llargs, sig.args, strict=True)])  # fmt: skip

        return types.float64(*args), codegen

    return typer


@intrinsic
def fma(typingctx, a, b, c):
    """``a b + c`` with one rounding."""
    return _llvm_call("fma", 3)(typingctx, a, b, c)


@intrinsic
def rint(typingctx, x):
    """``x`` rounded to the nearest integer (ties to even)."""
    return _llvm_call("rint", 1)(typingctx, x)


@intrinsic
def as_bits(typingctx, x):
    """The IEEE bits of a float64 as an int64."""
    if not isinstance(x, types.Float):
        return None

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def from_bits(typingctx, i):
    """The float64 whose IEEE bits are the int64 ``i``."""
    if not isinstance(i, types.Integer):
        return None

    def codegen(context, builder, sig, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@intrinsic
def wide_vectors(typingctx):
    """Let LLVM vectorise the calling function's loops with the widest registers (AVX-512).

    LLVM prefers 256-bit vectors on most AVX-512 processors; the function attribute
    ``prefer-vector-width`` lifts that for the function that calls this (nothing to do where
    the processor has no wider registers).
    """

    def codegen(context, builder, sig, args):
        attributes = builder.function.attributes
        set.add(attributes, '"prefer-vector-width"="512"')  # llvmlite checks only known names
        return context.get_dummy_value()

    return types.none(), codegen


@inline
def two_sum(a, b):
    """``(s, e)`` with ``s = fl(a + b)`` and ``a + b = s + e`` exactly."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


@inline
def sincos(x):
    """``(sin x, cos x)`` for ``|x| <= SINCOS_LIMIT`` (fdlibm kernels, branch-free)."""
    k = rint(x * _TWO_OVER_PI)
    r1 = fma(-k, _P1, x)  # exact: both are multiples of ulp(P1) and |r1| < 1
    t = k * _P2
    t_err = fma(k, _P2, -t)  # k P2 = t + t_err exactly
    hi, lo = two_sum(r1, -t)
    lo = lo - t_err - k * _P3
    r = hi + lo
    lo = lo - (r - hi)  # r + lo: the reduced argument as a double-double
    z = r * r
    w = z * z
    # __kernel_sin(r, lo, 1)
    poly = _S2 + z * (_S3 + z * _S4) + z * w * (_S5 + z * _S6)
    v = z * r
    sin_r = r - ((z * (0.5 * lo - v * poly) - lo) - v * _S1)
    # __kernel_cos(r, lo) (FreeBSD's branch-free form)
    poly = z * (_C1 + z * (_C2 + z * _C3)) + w * w * (_C4 + z * (_C5 + z * _C6))
    hz = 0.5 * z
    w = 1.0 - hz
    cos_r = w + (((1.0 - w) - hz) + (z * poly - r * lo))
    q = k - 4.0 * math.floor(0.25 * k)  # the quadrant, 0 .. 3
    odd = (q == 1.0) | (q == 3.0)
    s = cos_r if odd else sin_r
    c = sin_r if odd else cos_r
    s = -s if q >= 2.0 else s
    return (x if x == 0.0 else s), (-c if (q == 1.0) | (q == 2.0) else c)  # sin(-0) = -0


@inline
def out_of_range(x):
    """Whether :func:`sincos` cannot take ``x`` (too large, or not finite)."""
    return not abs(x) <= SINCOS_LIMIT


@inline
def atan(x):
    """``atan(x)`` for any float."""
    return atan_ratio(x, 1.0)


@inline
def log_sum(hi, lo):
    """``log(hi + lo)`` for a positive normal ``hi`` and ``|lo| <= ulp(hi)`` (fdlibm e_log)."""
    bits = as_bits(hi) + (_ONE_BITS - _SQRT_HALF_BITS)
    k = (bits >> 52) - 1023
    m = from_bits((bits & _MANTISSA) + _SQRT_HALF_BITS)  # in [sqrt2/2, sqrt2)
    scale = from_bits((1023 - min(k, 1022)) << 52)  # 2^-k; 2^-1022 for the top binades,
    # where hi + lo > 2^1022, the result is about 709 and lo scale < 2^-51 is below its ulp
    f = (m - 1.0) + lo * scale  # m - 1 is exact
    dk = float(k)
    s = f / (2.0 + f)
    z = s * s
    w = z * z
    r = z * (_LG1 + w * (_LG3 + w * (_LG5 + w * _LG7))) + w * (_LG2 + w * (_LG4 + w * _LG6))
    hfsq = 0.5 * f * f
    return dk * _LN2_HI - ((hfsq - (s * (hfsq + r) + dk * _LN2_LO)) - f)


@inline
def log(x):
    """``log(x)`` for a positive normal ``x``."""
    return log_sum(x, 0.0)


@inline
def log1p(x):
    """``log(1 + x)`` for ``x > -1`` with ``1 + x`` normal, to full relative precision."""
    hi, lo = two_sum(1.0, x)
    return x if x == 0.0 else log_sum(hi, lo)  # log1p(-0) = -0


@inline
def two_prod(a, b):
    """``(p, e)`` with ``p = fl(a b)`` and ``a b = p + e`` exactly."""
    p = a * b
    return p, fma(a, b, -p)


@inline
def dd_add(ah, al, bh, bl):
    """Double-double sum ``(ah + al) + (bh + bl)``, normalised."""
    s, e = two_sum(ah, bh)
    e += al + bl
    hi = s + e
    return hi, e - (hi - s)


@inline
def dd_mul(ah, al, bh, bl):
    """Double-double product ``(ah + al) (bh + bl)``, normalised."""
    p, e = two_prod(ah, bh)
    e += ah * bl + al * bh
    hi = p + e
    return hi, e - (hi - p)


@inline
def expm1(x):
    """``exp(x) - 1`` to full relative precision (Taylor polynomial on ``|r| <= ln2/2``).

    ``x`` is clamped to ``[-60, 710]``: below, ``exp(x) - 1`` is ``-1`` to rounding; above
    ``log(DBL_MAX) = 709.78...`` the result overflows to ``inf``.
    """
    y = min(max(x, -60.0), 710.0)
    k = rint(y * _INV_LN2)
    r = fma(-k, _LN2, y)  # exact, as in sincos
    r = fma(-k, _LN2_TAIL, r)
    p = _EXP[13]
    for j in range(12, 1, -1):
        p = fma(p, r, _EXP[j])
    em1 = fma(r * r, p, r)  # exp(r) - 1
    top = k > 1023.0  # 2^1024 overflows: scale by 2^1023, then double
    scale = from_bits((int(k) + (1022 if top else 1023)) << 52)  # 2^k
    em1 = fma(scale, em1, scale - 1.0)
    return x if x == 0.0 else (2.0 * em1 if top else em1)  # expm1(-0) = -0


@inline
def tanh(x):
    """``tanh(x)`` from :func:`expm1`, to full relative precision."""
    e = expm1(-2.0 * abs(x))
    return math.copysign(e / (2.0 + e), x)  # |tanh x| = -e / (2 + e) with e <= 0


@inline
def _pick(cut, v0, v1, v2, v3, v4):
    """``v0`` if ``cut[0]``, else ``v1`` if ``cut[1]``, ... else ``v4`` (selects)."""
    return v0 if cut[0] else (v1 if cut[1] else (v2 if cut[2] else (v3 if cut[3] else v4)))


@inline
def atan_ratio(y, x):
    """``atan(y / x)`` for ``x = 0 < |y|`` or ``2^-1000 <= x <= 2^1021``, with one division
    (fdlibm s_atan.c); beyond, ``2 x + |y|`` may overflow or the cuts lose bits."""
    a = abs(y)
    # the intervals of a / x: [0, 7/16), [7/16, 11/16), [11/16, 19/16), [19/16, 39/16), beyond
    cut = a < 0.4375 * x, a < 0.6875 * x, a < 1.1875 * x, a < 2.4375 * x
    num = _pick(cut, a, 2.0 * a - x, a - x, fma(-1.5, x, a), -x)
    den = _pick(cut, x, 2.0 * x + a, a + x, fma(1.5, a, x), a)
    hi = _pick(cut, 0.0, _ATAN_HI[0], _ATAN_HI[1], _ATAN_HI[2], _ATAN_HI[3])
    lo = _pick(cut, 0.0, _ATAN_LO[0], _ATAN_LO[1], _ATAN_LO[2], _ATAN_LO[3])
    t = num / den
    z = t * t
    w = z * z
    s1 = z * (_AT[0] + w * (_AT[2] + w * (_AT[4] + w * (_AT[6] + w * (_AT[8] + w * _AT[10])))))
    s2 = w * (_AT[1] + w * (_AT[3] + w * (_AT[5] + w * (_AT[7] + w * _AT[9]))))
    return math.copysign(hi - ((t * (s1 + s2) - lo) - t), y)
