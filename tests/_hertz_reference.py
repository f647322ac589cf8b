"""An independent Hertz calculation for the tests (a second route, not the kernels' table).

Johnson, *Contact Mechanics* (1985), §4.2, Eqs. (4.39)–(4.41) for an elliptical contact with
semi-axes a >= b, e^2 = 1 - b^2/a^2, the major axis along the smaller curvature A':
    A' = p0 b [K(e) - E(e)] / (E* a^2 e^2),   B' = p0 b [(a/b)^2 E(e) - K(e)] / (E* a^2 e^2),
    delta = p0 b K(e) / E*,                   P = (2/3) pi a b p0,
with E* = E / (2 (1 - nu^2)) for two identical bodies. The complete elliptic integrals come
from Carlson's symmetric forms, K = R_F(0, 1-m, 1) and E = R_F(0, 1-m, 1) - (m/3) R_D(0, 1-m, 1)
(scipy.special.elliprf / elliprd), and e from a root search on B'/A'.
"""

import math

from scipy.optimize import brentq
from scipy.special import elliprd, elliprf


def _KE(m):
    rf = elliprf(0.0, 1.0 - m, 1.0)
    return rf, rf - m / 3.0 * elliprd(0.0, 1.0 - m, 1.0)


def hertz_stiffness(A, B, E=2.06e11, nu=0.3, load_N=7.0e4):
    """(K in N/m^1.5, b/a) for curvature sums A, B (1/m), identical steel bodies."""
    a_small, b_big = min(A, B), max(A, B)
    ratio = b_big / a_small
    E_star = E / (2.0 * (1.0 - nu * nu))

    def f(e2):
        K, Ee = _KE(e2)
        return ((Ee / (1.0 - e2)) - K) / (K - Ee) - ratio

    e2 = brentq(f, 1e-10, 1.0 - 1e-12, xtol=1e-15, rtol=1e-15) if ratio > 1.0 + 1e-12 else 0.0
    K, Ee = _KE(e2)
    a = (3.0 * load_N * (K - Ee) / (2.0 * math.pi * E_star * a_small * e2)) ** (1.0 / 3.0)
    b = a * math.sqrt(1.0 - e2)
    p0 = a_small * E_star * a * a * e2 / (b * (K - Ee))
    delta = p0 * b * K / E_star
    return load_N / delta ** 1.5, b / a


def empirical_stiffness(rolling_radius_m, coef=3.86e-8, exp=-0.115):
    """Seed Eq. (7): K = G^(-3/2), G = 3.86e-8 R^-0.115 (worn-type tread, Zhai)."""
    return (coef * rolling_radius_m ** exp) ** -1.5
