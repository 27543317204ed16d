"""Section 4 of the paper, formula by formula, exactly AS PRINTED (test helpers only).

Every function transcribes one printed display of section 4 ("Explicit solution of the
reduced system") of Fedorov, Garcia-Naranjo, Vankerschaver, *Hydrodynamic Chaplygin sleigh
with circulation*, including its mistakes. Nothing here is corrected: the errata tests
(``tests/test_errata_section4.py``) compare these against numerical integration.

All functions take plain floats ``J, M, L1, Z, rho, alpha`` (section 4 assumes ``L2 = 0``,
so ``D = J M``) and an energy value ``h``. ``sgn`` is ``numpy.sign``.
"""

from __future__ import annotations

import math

import numpy as np


def _consts(J, M, L1, Z, rho, alpha):
    """``D, E, h0, h1`` of section 3 with ``L2 = 0``."""
    D = J * M
    E = J * Z**2 + M * L1**2
    ra = rho * alpha
    return D, E, 0.5 * ra**2 * D / E, 0.5 * ra**2 * M / Z**2


def coefficients(J, M, L1, Z, rho, alpha, h):
    """(E:def-coeff): ``gamma, K1, K2, K3`` as printed.

    gamma = sqrt(E)/(sqrt2 D) sqrt|h-h0|,  K1 = sqrt(E)/(Z sqrt J) sqrt|h-h0|/(sqrt h + sqrt h1),
    K2 = -sign(alpha Z) L1 sqrt(M)/(Z sqrt J) sqrt h/(sqrt h1 + sqrt h),
    K3 = -sqrt2 M sqrt(J)/Z / (sqrt h0 + sqrt h1).
    """
    D, E, h0, h1 = _consts(J, M, L1, Z, rho, alpha)
    sg = np.sign(alpha * Z)
    gamma = math.sqrt(E) / (math.sqrt(2.0) * D) * math.sqrt(abs(h - h0))
    K1 = (
        math.sqrt(E)
        / (Z * math.sqrt(J))
        * (math.sqrt(abs(h - h0)) / (math.sqrt(h) + math.sqrt(h1)))
    )
    K2 = (
        -sg
        * L1
        * math.sqrt(M)
        / (Z * math.sqrt(J))
        * (math.sqrt(h) / (math.sqrt(h1) + math.sqrt(h)))
    )
    K3 = -math.sqrt(2.0) * M * math.sqrt(J) / Z * (1.0 / (math.sqrt(h0) + math.sqrt(h1)))
    return gamma, K1, K2, K3


def subcritical_solution(t, J, M, L1, Z, rho, alpha, h):
    """Unlabelled display "The solution for 0 < h < h0" after (E:def-coeff): ``omega, v1``."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    c, s = np.cos(gamma * t), np.sin(gamma * t)
    den = (1 + K2**2) * c**2 + 2 * K1 * K2 * s * c + K1**2 * s**2
    omega = 2 * math.sqrt(2 * h / J) * (K2 * c**2 + K1 * s * c) / den
    v1 = (
        np.sign(alpha * Z)
        * math.sqrt(2 * h / M)
        * ((K2**2 - 1) * c**2 + 2 * K1 * K2 * s * c + K1**2 * s**2)
        / den
    )
    return omega, v1


def period(J, M, L1, Z, rho, alpha, h):
    """(E:Period): ``T = pi/gamma = sqrt2 pi D / (sqrt(E) sqrt(h0 - h))``."""
    D, E, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    return math.sqrt(2.0) * math.pi * D / (math.sqrt(E) * math.sqrt(h0 - h))


def subcritical_theta(t, J, M, L1, Z, rho, alpha, h):
    """Unlabelled primitive before (E:Deltaphi), with the principal branch of arctan as printed:
    theta(t) = (2/gamma) sqrt(2h/J) (th1 + th2 + th3)/(4K1^2K2^2 + (1+K2^2-K1^2)^2)."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    c, s = np.cos(gamma * t), np.sin(gamma * t)
    th1 = K2 * (1 + K1**2 + K2**2) * gamma * t
    th2 = (
        K1
        / 2
        * (K1**2 + K2**2 - 1)
        * np.log((1 + K2**2) * c**2 + 2 * K1 * K2 * s * c + K1**2 * s**2)
    )
    th3 = -2 * K1 * K2 * np.arctan(K1 * np.tan(gamma * t) + K2)
    den = 4 * K1**2 * K2**2 + (1 + K2**2 - K1**2) ** 2
    return 2 / gamma * math.sqrt(2 * h / J) * (th1 + th2 + th3) / den


def delta_theta(J, M, L1, Z, rho, alpha, h):
    """(E:Deltaphi): ``Delta theta = (2pi/gamma) sqrt(2h/J) (K2(1+K1^2+K2^2)+2K1K2)/(4K1^2K2^2
    + (1+K2^2-K1^2)^2)``."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    num = K2 * (1 + K1**2 + K2**2) + 2 * K1 * K2
    den = 4 * K1**2 * K2**2 + (1 + K2**2 - K1**2) ** 2
    return 2 * math.pi / gamma * math.sqrt(2 * h / J) * num / den


def critical_solution(t, J, M, L1, Z, rho, alpha):
    """Unlabelled display "The solution for h = h0" (unshifted, with K3): ``omega, v1``."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, K3 = coefficients(J, M, L1, Z, rho, alpha, h0)
    den = (1 + K2**2) * t**2 + 2 * K3 * K2 * t + K3**2
    omega = 2 * math.sqrt(2 * h0 / J) * (K3 * t + K2 * t**2) / den
    v1 = (
        np.sign(alpha * Z)
        * math.sqrt(2 * h0 / M)
        * ((K2**2 - 1) * t**2 + 2 * K3 * K2 * t + K3**2)
        / den
    )
    return omega, v1


def critical_t0(J, M, L1, Z, rho, alpha):
    """The printed shift ``t0 = -K2 K3 / (1 + K2^2)`` (h = h0)."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, K3 = coefficients(J, M, L1, Z, rho, alpha, h0)
    return -K2 * K3 / (1 + K2**2)


def critical_solution_shifted(t, J, M, L1, Z, rho, alpha):
    """Unlabelled display with ``C1 = 1+K2^2, C2 = K2^2-1``: the "shifted" critical solution."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, K3 = coefficients(J, M, L1, Z, rho, alpha, h0)
    C1, C2 = 1 + K2**2, K2**2 - 1
    den = C1 * (C1**2 * t**2 + K3**2)
    omega = 2 * math.sqrt(2 * h0 / J) * (C1**2 * K2 * t**2 - K3 * C1 * C2 * t - K2 * K3**2) / den
    v1 = (
        np.sign(alpha * Z)
        * math.sqrt(2 * h0 / M)
        * (C1**2 * C2 * t**2 + 4 * K3 * K2 * C1 * t - K3**2 * C2)
        / den
    )
    return omega, v1


def critical_radius(J, M, L1, Z, rho, alpha):
    """The printed limit radius ``R = (1/2) sign(alpha Z) sqrt(J/M) C2/K2`` (h = h0)."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h0)
    return 0.5 * np.sign(alpha * Z) * math.sqrt(J / M) * (K2**2 - 1) / K2


def critical_VC(t, J, M, L1, Z, rho, alpha):
    """The printed V_C(t) = v1 - R omega (h = h0):
    ``sign(aZ) sqrt(2h0/M) K3 (4K2^2 + C2^2) t / (K2 (C1^2 t^2 + K3^2))``."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, K3 = coefficients(J, M, L1, Z, rho, alpha, h0)
    C1, C2 = 1 + K2**2, K2**2 - 1
    return (
        np.sign(alpha * Z)
        * math.sqrt(2 * h0 / M)
        * K3
        * (4 * K2**2 + C2**2)
        * t
        / (K2 * (C1**2 * t**2 + K3**2))
    )


def critical_theta(t, J, M, L1, Z, rho, alpha, theta0=0.0):
    """The printed ``theta_1 + theta_2 + theta_3`` for h = h0 (shifted solution)."""
    _, _, h0, _ = _consts(J, M, L1, Z, rho, alpha)
    _, _, K2, K3 = coefficients(J, M, L1, Z, rho, alpha, h0)
    C1, C2 = 1 + K2**2, K2**2 - 1
    q = math.sqrt(2 * h0 / J)
    th1 = 2 * q * K2 * t / C1
    th2 = -q * K3 * C2 / C1**2 * np.log(C1**2 * t**2 + K3**2) + theta0
    th3 = -4 * q * K3 * K2 / C1**2 * np.arctan(C1 * t / K3)
    return th1 + th2 + th3


def _hyper(t, J, M, L1, Z, rho, alpha, h, swap):
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    ch, sh = np.cosh(gamma * t), np.sinh(gamma * t)
    a, b = (sh, ch) if swap else (ch, sh)  # (a, b) = (cosh, sinh) for f1, (sinh, cosh) for f2
    den = (1 + K2**2) * a**2 - 2 * K1 * K2 * sh * ch + K1**2 * b**2
    omega = 2 * math.sqrt(2 * h / J) * (K2 * a**2 - K1 * sh * ch) / den
    v1 = (
        np.sign(alpha * Z)
        * math.sqrt(2 * h / M)
        * ((K2**2 - 1) * a**2 - 2 * K1 * K2 * sh * ch + K1**2 * b**2)
        / den
    )
    return omega, v1


def branch1(t, J, M, L1, Z, rho, alpha, h):
    """(E:branch1): the f1 (tanh) solution for h > h0, ``omega, v1``."""
    return _hyper(t, J, M, L1, Z, rho, alpha, h, swap=False)


def branch2(t, J, M, L1, Z, rho, alpha, h):
    """Unlabelled display after (E:branch1): the f2 (coth) solution for h > h0."""
    return _hyper(t, J, M, L1, Z, rho, alpha, h, swap=True)


def supercritical_theta(t, J, M, L1, Z, rho, alpha, h):
    """The printed primitive ``theta_1 + theta_2 + theta_3`` of (E:branch1),
    with kappa = 2 sqrt(2h/J)."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    kap = 2 * math.sqrt(2 * h / J)
    p, m = (K1 + K2) ** 2 + 1, (K1 - K2) ** 2 + 1
    e2 = np.exp(2 * gamma * t)
    th1 = kap * (K1 + K2) / p * t
    th2 = (
        kap
        * K1
        / (2 * gamma)
        * (K2**2 - K1**2 - 1)
        / (p * m)
        * np.log(m * e2**2 + 2 * (K2**2 - K1**2 + 1) * e2 + p)
    )
    th3 = (
        kap
        * 2
        * K1
        * K2
        / (gamma * p * m)
        * np.arctan(m * e2 / (2 * K1) + (K2**2 - K1**2 + 1) / (2 * K1))
    )
    return th1 + th2 + th3


def r_pm(J, M, L1, Z, rho, alpha, h):
    """Printed ``r_pm = lim_{t->pm inf} v1/omega = (1/2) sqrt(J/M) ((K2 -+ K1)^2 - 1)/(K2 -+ K1)``
    (the paper assumes sign(alpha Z) = 1 here). Returns ``(r_plus, r_minus)``."""
    _, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    q = 0.5 * math.sqrt(J / M)
    return q * ((K2 - K1) ** 2 - 1) / (K2 - K1), q * ((K2 + K1) ** 2 - 1) / (K2 + K1)


def floating_radius(t, J, M, L1, Z, rho, alpha, h):
    """Printed ``rho(t) = (r+ e^{gamma t} + r- e^{-gamma t}) / (e^{gamma t} + e^{-gamma t})``."""
    gamma = coefficients(J, M, L1, Z, rho, alpha, h)[0]
    rp, rm = r_pm(J, M, L1, Z, rho, alpha, h)
    return (rp * np.exp(gamma * t) + rm * np.exp(-gamma * t)) / (
        np.exp(gamma * t) + np.exp(-gamma * t)
    )


def V_rho(t, J, M, L1, Z, rho, alpha, h):
    """Printed ``V_rho = sqrt(2h/M) 4K1^2/(K2^2-K1^2) / ([(K1-K2)^2+1] e^{2gt}
    + 2[K2^2-K1^2-1] + [(K1+K2)^2+1] e^{-2gt})``."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    p, m = (K1 + K2) ** 2 + 1, (K1 - K2) ** 2 + 1
    den = m * np.exp(2 * gamma * t) + 2 * (K2**2 - K1**2 - 1) + p * np.exp(-2 * gamma * t)
    return math.sqrt(2 * h / M) * 4 * K1**2 / (K2**2 - K1**2) / den


def k_constant(J, M, L1, Z, rho, alpha, h):
    """(k_3): the left- and right-hand sides as printed,
    ``K2^2 - K1^2 + 1`` and ``(E h0 + J Z^2 (2 sqrt(h h1) + h1))/(sqrt h1 + sqrt h)^2``."""
    _, E, h0, h1 = _consts(J, M, L1, Z, rho, alpha)
    _, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    lhs = K2**2 - K1**2 + 1
    rhs = (E * h0 + J * Z**2 * (2 * math.sqrt(h * h1) + h1)) / (math.sqrt(h1) + math.sqrt(h)) ** 2
    return lhs, rhs


def z_variable(t, J, M, L1, Z, rho, alpha, h):
    """Printed substitution ``z = [(K1-K2)^2+1] e^{2 gamma t} / (2 K1)``."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    return ((K1 - K2) ** 2 + 1) * np.exp(2 * gamma * t) / (2 * K1)


def complex_delta_coefficients(J, M, L1, Z, rho, alpha, h):
    """(complex_deltas): ``a0, a1, a2, a3`` and ``k`` as printed."""
    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    kap = 2 * math.sqrt(2 * h / J)
    p, m = (K1 + K2) ** 2 + 1, (K1 - K2) ** 2 + 1
    a0 = 2 * K1 / m
    a1 = kap * (K1 + K2) / (2 * gamma * p)
    a2 = kap * K1 * (K2**2 - K1**2 - 1) / (2 * p * m)
    a3 = 2 * kap * K1 * K2 / (gamma * p * m)
    k = K2**2 - K1**2 + 1
    return a0, a1, a2, a3, k


def complex_deltas(J, M, L1, Z, rho, alpha, h, sign=+1):
    """(complex_deltas): ``Delta x_C + sign i Delta y_C`` as printed, by quadrature over u.

    prefactor * a0^{+-i a1} int_0^{pi/2} sin^{+-i a1} u cos^{-+i(a1+2a2)} u
    exp(+-i a3 arctan(tan u + k/(2K1))) / (1 + k/(2K1) sin 2u + k^2/(4K1^2) cos^2 u)^{1-+i a2} du
    """
    from scipy.integrate import quad

    gamma, K1, K2, _ = coefficients(J, M, L1, Z, rho, alpha, h)
    a0, a1, a2, a3, k = complex_delta_coefficients(J, M, L1, Z, rho, alpha, h)
    pre = math.sqrt(2 * h / M) * K1 / (gamma * (K2**2 - K1**2))
    sg = sign
    kk = k / (2 * K1)

    def f(u):
        val = (
            np.sin(u) ** (sg * 1j * a1)
            * np.cos(u) ** (-sg * 1j * (a1 + 2 * a2))
            * np.exp(sg * 1j * a3 * np.arctan(np.tan(u) + kk))
            / (1 + kk * np.sin(2 * u) + kk**2 * np.cos(u) ** 2) ** (1 - sg * 1j * a2)
        )
        return val

    re = quad(lambda u: f(u).real, 0, math.pi / 2, limit=2000)[0]
    im = quad(lambda u: f(u).imag, 0, math.pi / 2, limit=2000)[0]
    return pre * complex(a0) ** (sg * 1j * a1) * (re + 1j * im)


def high_energy_constants(J, M, L1, Z):
    """Remark after (complex_deltas): ``zeta = D Z/E, c1 = sqrt(D) M L1/E,
    c0 = Z sqrt(D)/(sqrt(E M) + L1 M)``."""
    D, E = J * M, J * Z**2 + M * L1**2
    return D * Z / E, math.sqrt(D) * M * L1 / E, Z * math.sqrt(D) / (math.sqrt(E * M) + L1 * M)


def high_energy_deltas(J, M, L1, Z, sign=+1):
    """Remark after (complex_deltas): the h -> infinity limit of ``Delta x_C + sign i Delta y_C``
    = -(2 sqrt(D)/Z) c0^{-+i zeta} int_0^{pi/2} (sin u cos u)^{-+i zeta} e^{-+2 i c1 u} du."""
    from scipy.integrate import quad

    D = J * M
    zeta, c1, c0 = high_energy_constants(J, M, L1, Z)
    sg = sign

    def f(u):
        return (np.sin(u) * np.cos(u)) ** (-sg * 1j * zeta) * np.exp(-sg * 2j * c1 * u)

    re = quad(lambda u: f(u).real, 0, math.pi / 2, limit=2000)[0]
    im = quad(lambda u: f(u).imag, 0, math.pi / 2, limit=2000)[0]
    return -2 * math.sqrt(D) / Z * complex(c0) ** (-sg * 1j * zeta) * (re + 1j * im)


def distance_sqd(J, M, L1, Z):
    """(E:distance_sqd): ``(Dx)^2 + (Dy)^2 = (2 pi D/Z^2) (zeta/(c1^2+zeta^2))
    ((cosh(zeta pi) - cos(c1 pi))/sinh(zeta pi))`` (alpha = 0, L2 = 0)."""
    D = J * M
    zeta, c1, _ = high_energy_constants(J, M, L1, Z)
    return (
        2
        * math.pi
        * D
        / Z**2
        * (zeta / (c1**2 + zeta**2))
        * ((math.cosh(zeta * math.pi) - math.cos(c1 * math.pi)) / math.sinh(zeta * math.pi))
    )
