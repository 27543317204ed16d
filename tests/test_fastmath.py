"""The branch-free kernels of ``analysis._fastmath`` against mpmath, numpy and exact rationals.

Each kernel is called as its callers call it: inlined into a compiled loop with the module's
``OPTIONS`` (FMA contraction on), here without the on-disk cache, so that an edit of
``_fastmath`` is always recompiled. References: mpmath at 50 digits (its value rounded to the
nearest double is the correctly rounded result), numpy (the claim of the issue: within
``1e-15`` relative) and :class:`fractions.Fraction` for the error-free transformations.
"""

from __future__ import annotations

import math
from fractions import Fraction

import mpmath
import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydrosleigh.analysis import _fastmath as fm

mpmath.mp.dps = 50
jit = numba.njit(**(fm.OPTIONS | {"cache": False}))
U2 = 2.0**-106  # u^2, u = 2^-53
NUMPY_RTOL = 1e-15
# worst errors in ulps of the correctly rounded result, as measured (module docstring)
ULPS = {"sin": 1.0, "cos": 1.0, "atan": 1.0, "atan_ratio": 1.5, "log": 1.0, "log_sum": 1.5,
        "log1p": 1.5, "expm1": 2.0, "tanh": 3.0}  # fmt: skip
TINY = np.finfo(float).tiny
HUGE = np.finfo(float).max


def _unary(kernel):
    @jit
    def loop(x):
        out = np.empty_like(x)
        for i in range(x.size):
            out[i] = kernel(x[i])
        return out

    return loop


def _binary(kernel):
    @jit
    def loop(x, y):
        out = np.empty_like(x)
        for i in range(x.size):
            out[i] = kernel(x[i], y[i])
        return out

    return loop


def _pair(kernel):
    @jit
    def loop(x, y):
        hi, lo = np.empty_like(x), np.empty_like(x)
        for i in range(x.size):
            hi[i], lo[i] = kernel(x[i], y[i])
        return hi, lo

    return loop


def _double_pair(kernel):
    @jit
    def loop(ah, al, bh, bl):
        hi, lo = np.empty_like(ah), np.empty_like(ah)
        for i in range(ah.size):
            hi[i], lo[i] = kernel(ah[i], al[i], bh[i], bl[i])
        return hi, lo

    return loop


@jit
def sincos(x):
    s, c, out = np.empty_like(x), np.empty_like(x), np.empty(x.size, np.bool_)
    for i in range(x.size):
        s[i], c[i] = fm.sincos(x[i])
        out[i] = fm.out_of_range(x[i])
    return s, c, out


@jit
def fma(a, b, c):
    out = np.empty_like(a)
    for i in range(a.size):
        out[i] = fm.fma(a[i], b[i], c[i])
    return out


atan, log, log1p, expm1, tanh, rint = map(_unary, (fm.atan, fm.log, fm.log1p, fm.expm1,
                                                   fm.tanh, fm.rint))  # fmt: skip
atan_ratio, log_sum = _binary(fm.atan_ratio), _binary(fm.log_sum)
two_sum, two_prod = _pair(fm.two_sum), _pair(fm.two_prod)
dd_add, dd_mul = _double_pair(fm.dd_add), _double_pair(fm.dd_mul)


def ulp(exact) -> mpmath.mpf:
    """The ulp of the float64 binade of ``exact`` (``2^-1074`` among the subnormals)."""
    return mpmath.ldexp(1, max(mpmath.frexp(exact)[1] - 53, -1074))


def ulp_errors(got, exact) -> np.ndarray:
    """``|got - exact|`` in ulps of ``exact`` (mpmath numbers)."""
    return np.array([float(abs(mpmath.mpf(g) - e) / ulp(e))
                     for g, e in zip(got, exact, strict=True)])  # fmt: skip


def assert_accurate(got, exact, name, reference):
    """Within ``ULPS[name]`` of mpmath, and within ``1e-15`` relative of numpy's ``reference``."""
    worst = ulp_errors(got, exact).max()
    assert worst <= ULPS[name], f"{name}: {worst:.3f} ulp"
    assert_numpy_close(got, reference)


def assert_numpy_close(got, ref):
    """``|got - ref| <= 1e-15 |ref|`` (so exact where ``ref`` is 0, sign included)."""
    np.testing.assert_allclose(got, ref, rtol=NUMPY_RTOL, atol=0.0)
    zero = ref == 0.0
    np.testing.assert_array_equal(np.signbit(got[zero]), np.signbit(ref[zero]))


def mp(f, *arrays):
    """``f`` at 50 digits over the (exactly converted) elements of ``arrays``."""
    return [f(*map(mpmath.mpf, args)) for args in zip(*arrays, strict=True)]


def neighbours(x) -> np.ndarray:
    """``x`` and the floats either side of each."""
    x = np.asarray(x, float)
    with np.errstate(over="ignore"):
        x = np.concatenate([x, np.nextafter(x, -np.inf), np.nextafter(x, np.inf)])
    return x[np.isfinite(x)]


def arrays(lo, hi, **kwargs):
    """Short float64 arrays in ``[lo, hi]`` (hypothesis: boundaries, 0, -0, subnormals)."""
    return st.lists(st.floats(lo, hi, **kwargs), min_size=1, max_size=30).map(np.array)


def log_uniform(rng, lo, hi, size, signed=True) -> np.ndarray:
    """``2^u``, ``u`` uniform in ``[lo, hi]``, with a random sign when ``signed``."""
    x = 2.0 ** rng.uniform(lo, hi, size)
    return x * rng.choice([-1.0, 1.0], size) if signed else x


# ---- sincos ---------------------------------------------------------------------------------


@settings(max_examples=60)
@given(arrays(-fm.SINCOS_LIMIT, fm.SINCOS_LIMIT))
def test_sincos_within_an_ulp(x):
    s, c, out = sincos(x)
    assert not out.any()
    assert_accurate(s, mp(mpmath.sin, x), "sin", np.sin(x))
    assert_accurate(c, mp(mpmath.cos, x), "cos", np.cos(x))


def test_sincos_near_multiples_of_half_pi_is_relatively_accurate():
    """``x`` the floats nearest ``k pi/2`` and their neighbours, ``k`` up to ``1e9``: where
    ``sin`` or ``cos`` is near 0 (down to ``6e-19``) the error is relative, not absolute."""
    k = np.unique(np.concatenate([np.arange(1, 65), np.geomspace(65, 1e9, 120).round()]))
    x = neighbours([float(int(j) * mpmath.pi / 2) for j in k])
    x = np.concatenate([x, -x])
    inside = np.abs(x) <= fm.SINCOS_LIMIT
    s, c, out = sincos(x)
    np.testing.assert_array_equal(out, ~inside)
    x, s, c = x[inside], s[inside], c[inside]
    assert_accurate(s, mp(mpmath.sin, x), "sin", np.sin(x))
    assert_accurate(c, mp(mpmath.cos, x), "cos", np.cos(x))


def test_sincos_at_zero_tiny_and_subnormal():
    x = np.array([0.0, -0.0, 5e-324, -5e-324, 2.0**-1060, TINY, -1e-300, 1e-20, 2.0**-27])
    s, c, out = sincos(x)
    assert not out.any()
    np.testing.assert_array_equal(s, x)  # sin x = x to rounding, -0 included
    np.testing.assert_array_equal(np.signbit(s), np.signbit(x))
    np.testing.assert_array_equal(c[:-1], 1.0)
    assert c[-1] == np.cos(2.0**-27)


def test_sincos_reports_out_of_range_beyond_the_limit_and_for_nan_inf():
    limit = fm.SINCOS_LIMIT
    x = np.array([limit, -limit, np.nextafter(limit, np.inf), -np.nextafter(limit, np.inf),
                  1e10, 1e300, HUGE, np.inf, -np.inf, np.nan])  # fmt: skip
    _, _, out = sincos(x)
    np.testing.assert_array_equal(out, [False, False] + [True] * 8)


# ---- atan, atan_ratio -----------------------------------------------------------------------


@settings(max_examples=60)
@given(arrays(-np.inf, np.inf, allow_nan=False))
def test_atan_within_an_ulp(x):
    assert_accurate(atan(x), mp(mpmath.atan, x), "atan", np.arctan(x))


def test_atan_at_its_interval_boundaries_zero_and_infinity():
    cuts = np.array([7 / 16, 11 / 16, 19 / 16, 39 / 16])
    x = neighbours(np.concatenate([cuts, -cuts, [5e-324, 1e-300, 1e300, HUGE, -HUGE]]))
    assert_accurate(atan(x), mp(mpmath.atan, x), "atan", np.arctan(x))
    special = np.array([0.0, -0.0, np.inf, -np.inf])
    got = atan(special)
    np.testing.assert_array_equal(got, np.arctan(special))
    np.testing.assert_array_equal(np.signbit(got), np.signbit(special))
    assert np.isnan(atan(np.array([np.nan]))[0])


ratio_x = st.one_of(st.just(0.0), st.floats(2.0**-1000, 2.0**1021))


@settings(max_examples=60)
@given(st.lists(st.tuples(st.floats(-1e300, 1e300), ratio_x), min_size=1, max_size=30))
def test_atan_ratio_within_two_ulps(pairs):
    y, x = np.array(pairs).T
    y[(x == 0.0) & (y == 0.0)] = 1.0  # atan(0 / 0) is not defined
    assert_accurate(atan_ratio(y, x), mp(mpmath.atan2, y, x), "atan_ratio", np.arctan2(y, x))


@pytest.mark.parametrize("scale", [2.0**-1000, 1e-200, 1.0, 3.0, 1e200, 2.0**1021])
def test_atan_ratio_at_the_interval_boundaries(scale):
    cuts = np.array([7 / 16, 11 / 16, 19 / 16, 39 / 16, 1e-20, 1.0, 1e20])
    with np.errstate(over="ignore"):
        y = neighbours(np.concatenate([cuts, -cuts]) * scale)
    x = np.full(y.size, scale)
    assert_accurate(atan_ratio(y, x), mp(mpmath.atan2, y, x), "atan_ratio", np.arctan2(y, x))


def test_atan_ratio_on_the_axes():
    y = np.array([1.0, -1.0, 1e-300, 0.0, -0.0, np.inf, -np.inf])
    x = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0])
    got = atan_ratio(y, x)
    np.testing.assert_array_equal(got, np.arctan2(y, x))
    np.testing.assert_array_equal(np.signbit(got), np.signbit(y))


# ---- log, log_sum, log1p --------------------------------------------------------------------


@settings(max_examples=60)
@given(arrays(TINY, HUGE))
def test_log_within_an_ulp_over_the_normal_floats(x):
    assert_accurate(log(x), mp(mpmath.log, x), "log", np.log(x))


def test_log_at_one_powers_of_two_and_the_mantissa_split():
    assert log(np.array([1.0]))[0] == 0.0
    near_one = 1.0 + np.arange(-40, 41) * 2.0**-53
    powers = 2.0 ** np.arange(-1022, 1024)
    split = neighbours([math.sqrt(0.5), math.sqrt(2.0), HUGE / 2, TINY, 1.5 * TINY])
    x = np.concatenate([near_one, neighbours(powers)[2:-1], split, [HUGE]])
    x = x[(x >= TINY) & (x <= HUGE)]
    assert_accurate(log(x), mp(mpmath.log, x), "log", np.log(x))


@settings(max_examples=60)
@given(arrays(TINY, HUGE), st.lists(st.floats(-1.0, 1.0), min_size=30, max_size=30))
def test_log_sum_is_the_log_of_the_exact_sum(hi, fraction):
    lo = np.array(fraction[: hi.size]) * (hi - np.nextafter(hi, 0.0))  # |lo| <= ulp(hi)
    exact = [mpmath.log(mpmath.mpf(h) + mpmath.mpf(v)) for h, v in zip(hi, lo, strict=True)]
    assert ulp_errors(log_sum(hi, lo), exact).max() <= ULPS["log_sum"]


@settings(max_examples=60)
@given(arrays(np.nextafter(-1.0, 0.0), HUGE))
def test_log1p_within_an_ulp_and_a_half(x):
    assert_accurate(log1p(x), mp(mpmath.log1p, x), "log1p", np.log1p(x))


def test_log1p_for_tiny_x_near_minus_one_and_huge_x():
    tiny = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e-17, -1e-17])
    got = log1p(tiny)
    np.testing.assert_array_equal(got, tiny)  # log1p x = x to rounding
    np.testing.assert_array_equal(np.signbit(got), np.signbit(tiny))
    near = -1.0 + np.array([1, 2, 3, 1000, 2**40]) * 2.0**-53
    x = np.concatenate([near, neighbours([-0.5, 1e-8, 1.0, 1e300, HUGE / 2])[:-1], [HUGE]])
    assert_accurate(log1p(x), mp(mpmath.log1p, x), "log1p", np.log1p(x))


# ---- expm1, tanh ----------------------------------------------------------------------------


@settings(max_examples=60)
@given(arrays(-800.0, 709.78))
def test_expm1_within_two_ulps(x):
    assert_accurate(expm1(x), mp(mpmath.expm1, x), "expm1", np.expm1(x))


def test_expm1_at_the_reduction_boundaries_the_clamp_and_overflow():
    half_ln2 = math.log(2.0) / 2
    x = neighbours([half_ln2, -half_ln2, 3 * half_ln2, -3 * half_ln2, 1e-300, -1e-300,
                    -37.0, -60.0, 709.0, 709.78])  # fmt: skip
    assert_accurate(expm1(x), mp(mpmath.expm1, x), "expm1", np.expm1(x))
    special = np.array([0.0, -0.0, 5e-324, -5e-324, -61.0, -1e300, -np.inf, math.log(HUGE),
                        np.nextafter(math.log(HUGE), np.inf), 710.0, 1e300, np.inf])  # fmt: skip
    got = expm1(special)
    with np.errstate(over="ignore"):
        np.testing.assert_array_equal(got, np.expm1(special))
    np.testing.assert_array_equal(np.signbit(got[:4]), np.signbit(special[:4]))
    assert np.isnan(expm1(np.array([np.nan]))[0])


@settings(max_examples=60)
@given(arrays(-np.inf, np.inf, allow_nan=False))
def test_tanh_within_three_ulps(x):
    assert_accurate(tanh(x), mp(mpmath.tanh, x), "tanh", np.tanh(x))


def test_tanh_tiny_large_and_signed_zero():
    x = np.array([0.0, -0.0, 5e-324, -5e-324, 1e-300, -1e-300, 1e-9])
    got = tanh(x)
    np.testing.assert_array_equal(got, x)
    np.testing.assert_array_equal(np.signbit(got), np.signbit(x))
    large = np.array([19.1, 25.0, 30.0, 31.0, 100.0, 1e300, np.inf])
    np.testing.assert_array_equal(tanh(large), 1.0)
    np.testing.assert_array_equal(tanh(-large), -1.0)
    assert np.isnan(tanh(np.array([np.nan]))[0])


# ---- dense comparison with numpy ------------------------------------------------------------

RNG_CASES = {
    "sin": (lambda x: sincos(x)[0], np.sin, lambda r: r.uniform(-(2.0**30), 2.0**30, 10**5)),
    "cos": (lambda x: sincos(x)[1], np.cos, lambda r: log_uniform(r, -1074, 30, 10**5)),
    "atan": (atan, np.arctan, lambda r: log_uniform(r, -1074, 1023, 10**5)),
    "log": (log, np.log, lambda r: log_uniform(r, -1022, 1024, 10**5, signed=False)),
    "log1p": (log1p, np.log1p, lambda r: np.maximum(log_uniform(r, -1074, 1023, 10**5), -0.99)),
    "expm1": (expm1, np.expm1, lambda r: r.uniform(-60.0, 709.78, 10**5)),
    "tanh": (tanh, np.tanh, lambda r: r.uniform(-25.0, 25.0, 10**5)),
}


@pytest.mark.parametrize("name", RNG_CASES)
def test_agrees_with_numpy_to_1e_15_relative(name):
    kernel, reference, sample = RNG_CASES[name]
    x = sample(np.random.default_rng(7))
    assert_numpy_close(kernel(x), reference(x))


def test_atan_ratio_agrees_with_numpy_arctan2():
    rng = np.random.default_rng(8)
    x = log_uniform(rng, -1000, 960, 10**5, signed=False)
    y = x * log_uniform(rng, -60, 60, 10**5)
    assert_numpy_close(atan_ratio(y, x), np.arctan2(y, x))


# ---- error-free transformations and double-double arithmetic --------------------------------

magnitudes = st.floats(2.0**-480, 2.0**480)
signed_magnitudes = st.tuples(st.sampled_from([-1.0, 1.0]), magnitudes).map(math.prod)
summands = st.floats(-(2.0**1020), 2.0**1020)


@settings(max_examples=100)
@given(st.lists(st.tuples(summands, summands), min_size=1, max_size=30))
def test_two_sum_is_exact(pairs):
    a, b = np.array(pairs).T
    s, e = two_sum(a, b)
    np.testing.assert_array_equal(s, a + b)
    for si, ei, ai, bi in zip(s, e, a, b, strict=True):
        assert Fraction(si) + Fraction(ei) == Fraction(ai) + Fraction(bi)


@settings(max_examples=100)
@given(st.lists(st.tuples(signed_magnitudes, signed_magnitudes), min_size=1, max_size=30))
def test_two_prod_is_exact(pairs):
    a, b = np.array([*pairs, (0.0, 3.0), (-0.0, 1e300)]).T
    p, e = two_prod(a, b)
    np.testing.assert_array_equal(p, a * b)
    for pi, ei, ai, bi in zip(p, e, a, b, strict=True):
        assert Fraction(pi) + Fraction(ei) == Fraction(ai) * Fraction(bi)


@st.composite
def double_doubles(draw, size):
    """``size`` normalised double-doubles ``(hi, lo)``, ``|lo| <= ulp(hi) / 2``."""
    hi = np.array(draw(st.lists(signed_magnitudes, min_size=size, max_size=size)))
    tail = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=size, max_size=size)))
    return two_sum(hi, tail * np.spacing(hi) / 2)


def exact_dd(hi, lo):
    return [Fraction(h) + Fraction(v) for h, v in zip(hi, lo, strict=True)]


@settings(max_examples=100)
@given(double_doubles(20), double_doubles(20), st.lists(st.booleans(), min_size=20, max_size=20))
def test_dd_add_error_is_below_3u2_of_the_operands(a, b, cancel):
    (ah, al), (bh, bl) = a, b
    cancel = np.array(cancel)
    bh = np.where(cancel, -ah * (1.0 + 2.0**-52), bh)  # near cancellation: no relative bound
    bl = np.where(cancel, -0.5 * al, bl)
    hi, lo = dd_add(ah, al, bh, bl)
    np.testing.assert_array_equal(hi + lo, hi)  # normalised
    for h, v, x, y in zip(hi, lo, exact_dd(ah, al), exact_dd(bh, bl), strict=True):
        assert abs(Fraction(h) + Fraction(v) - (x + y)) <= 3 * Fraction(U2) * (abs(x) + abs(y))
        if x * y >= 0:  # same signs: relative
            assert abs(Fraction(h) + Fraction(v) - (x + y)) <= 3 * Fraction(U2) * abs(x + y)


@settings(max_examples=100)
@given(double_doubles(20), double_doubles(20))
def test_dd_mul_relative_error_is_below_5u2(a, b):
    (ah, al), (bh, bl) = a, b
    hi, lo = dd_mul(ah, al, bh, bl)
    np.testing.assert_array_equal(hi + lo, hi)
    for h, v, x, y in zip(hi, lo, exact_dd(ah, al), exact_dd(bh, bl), strict=True):
        assert abs(Fraction(h) + Fraction(v) - x * y) <= 5 * Fraction(U2) * abs(x * y)


@settings(max_examples=100)
@given(st.lists(st.tuples(signed_magnitudes, signed_magnitudes, st.floats(-1e290, 1e290)),
                min_size=1, max_size=30))  # fmt: skip
def test_fma_rounds_once(triples):
    a, b, c = np.array(triples).T
    c[::2] = -a[::2] * b[::2]  # the product's own rounding error is all that is left
    got = fma(a, b, c)
    for g, x, y, z in zip(got, a, b, c, strict=True):
        assert g == float(Fraction(x) * Fraction(y) + Fraction(z))  # int / int rounds once


@settings(max_examples=60)
@given(arrays(-np.inf, np.inf))
def test_rint_is_numpy_rint(x):
    x = np.concatenate([x, np.arange(-5.5, 6.0), [-0.5, -0.0, 2.0**51 + 0.5, 2.0**52 - 0.5]])
    got = rint(x)
    np.testing.assert_array_equal(got, np.rint(x))
    np.testing.assert_array_equal(np.signbit(got), np.signbit(np.rint(x)))
