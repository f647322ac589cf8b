"""Hertz ellipse and Kalker creep coefficients: tables built once on the host (SciPy), plus
plain NumPy evaluators of the same tables.

Hertz, identical elastic bodies (docs/physics.md §6.1–§6.2; seed Eq. (8)):

* gap h = A x^2 + B y^2, x rolling, y lateral; A = (1/R_wx + 1/R_rx)/2, B = (1/R_wy + 1/R_ry)/2,
  R_wx = r / cos(delta) (wheel rolling radius r, profile angle delta), R_rx = inf on tangent
  track; transverse radii signed, convex +, concave -;
* auxiliary angle cos(theta) = |B - A| / (A + B); ellipse ratio g = b/a <= 1 (minor/major) from
  (larger curvature)/(smaller curvature) = [E(e)/g^2 - K(e)] / [K(e) - E(e)], e^2 = 1 - g^2;
* semi-axes major = m c0, minor = n c0, c0 = [3 N (1 - nu^2) / (2 E (A + B))]^(1/3),
  m = [2 E(e) / (pi g^2)]^(1/3), n = g m; the major axis lies along the smaller curvature;
* F_N = K delta^(3/2) with K = pi E / (3 (1 - nu^2)) * S(theta) / sqrt(A + B),
  S = sqrt(E(e)) / (g K(e)^(3/2)).

The table is uniform in theta on [THETA_MIN_DEG, 90°]; below THETA_MIN_DEG (extremely
elongated or conformal contact, where Hertz does not hold) values are clamped.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

#: smallest auxiliary angle tabulated (b/a ~ 0.005); conformal contacts are clamped to it
THETA_MIN_DEG = 1.0


@dataclass(frozen=True)
class HertzTable:
    theta0_rad: float
    dtheta_rad: float
    g: np.ndarray       # b/a (minor / major)
    m: np.ndarray       # major semi-axis coefficient
    n: np.ndarray       # minor semi-axis coefficient
    S: np.ndarray       # stiffness shape factor sqrt(E)/(g K^1.5)


def _ratio_from_g(g):
    """Larger/smaller curvature ratio for ellipse ratio g (docs/physics.md §6.1)."""
    from scipy.special import ellipe, ellipk

    m2 = 1.0 - g * g
    K = ellipk(m2)
    E = ellipe(m2)
    return (E / (g * g) - K) / (K - E)


def _read_only(*arrays):
    for a in arrays:
        a.setflags(write=False)


@functools.lru_cache(maxsize=4)
def build_hertz_table(n_points: int = 1781) -> HertzTable:
    """Tabulate g, m, n and S on a uniform theta grid (default 0.05° steps). Kept per process
    (read-only arrays): its 1781 root solves are a tenth of a second of every start."""
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    theta = np.linspace(math.radians(THETA_MIN_DEG), math.pi / 2, n_points)
    g = np.empty_like(theta)
    for i, th in enumerate(theta):
        c = math.cos(th)
        target = (1.0 + c) / (1.0 - c)
        if target <= 1.0 + 1e-12:
            g[i] = 1.0
            continue
        g[i] = brentq(lambda gg: _ratio_from_g(gg) - target, 1e-6, 1.0 - 1e-12, xtol=1e-15, rtol=1e-14)
    m2 = 1.0 - g * g
    K = ellipk(m2)
    E = ellipe(m2)
    # g -> 1 limit: K = E = pi/2, m = n = 1
    mcoef = np.cbrt(2.0 * E / (math.pi * g * g))
    S = np.sqrt(E) / (g * K**1.5)
    ncoef = g * mcoef
    _read_only(g, mcoef, ncoef, S)
    return HertzTable(theta0_rad=float(theta[0]), dtheta_rad=float(theta[1] - theta[0]),
                      g=g, m=mcoef, n=ncoef, S=S)


def lookup_hertz(table: HertzTable, cos_theta):
    """Linear interpolation of (g, m, n, S) at cos(theta) (NumPy, vectorised)."""
    theta = np.arccos(np.clip(cos_theta, 0.0, 1.0))
    u = (theta - table.theta0_rad) / table.dtheta_rad
    u = np.clip(u, 0.0, table.g.size - 1.000001)
    i = np.floor(u).astype(int)
    w = u - i
    out = []
    for arr in (table.g, table.m, table.n, table.S):
        out.append(arr[i] * (1.0 - w) + arr[i + 1] * w)
    return tuple(out)


# --------------------------------------------------------------------------------------------
# Kalker linear creep coefficients
# --------------------------------------------------------------------------------------------

#: Kalker (1990), Table E.3, as carried by CONTACT src/m_hertz.f90 (docs/physics.md §7.1):
#: rows: key ratio; columns: nu = 0, 0.25, 0.5 for C11, C22, C23, C33.
#: First block a <= b keyed by a/b, second block a > b keyed by b/a (a = rolling semi-axis).
_KALKER_A_LE_B = {
    0.1: ((2.51, 3.31, 4.85), (2.51, 2.52, 2.53), (0.334, 0.473, 0.731), (6.42, 8.28, 11.7)),
    0.2: ((2.59, 3.37, 4.81), (2.59, 2.63, 2.66), (0.483, 0.603, 0.809), (3.46, 4.27, 5.66)),
    0.3: ((2.68, 3.44, 4.80), (2.68, 2.75, 2.81), (0.607, 0.715, 0.889), (2.49, 2.96, 3.72)),
    0.4: ((2.78, 3.53, 4.82), (2.78, 2.88, 2.98), (0.720, 0.823, 0.977), (2.02, 2.32, 2.77)),
    0.5: ((2.88, 3.62, 4.83), (2.88, 3.01, 3.14), (0.827, 0.929, 1.07), (1.74, 1.93, 2.22)),
    0.6: ((2.98, 3.72, 4.91), (2.98, 3.14, 3.31), (0.930, 1.03, 1.18), (1.56, 1.68, 1.86)),
    0.7: ((3.09, 3.81, 4.97), (3.09, 3.28, 3.48), (1.03, 1.14, 1.29), (1.43, 1.50, 1.60)),
    0.8: ((3.19, 3.91, 5.05), (3.19, 3.41, 3.65), (1.13, 1.25, 1.40), (1.34, 1.37, 1.42)),
    0.9: ((3.29, 4.01, 5.12), (3.29, 3.54, 3.82), (1.23, 1.36, 1.51), (1.27, 1.27, 1.27)),
    1.0: ((3.40, 4.12, 5.20), (3.40, 3.67, 3.98), (1.33, 1.47, 1.63), (1.21, 1.19, 1.16)),
}
_KALKER_A_GT_B = {
    0.9: ((3.51, 4.22, 5.30), (3.51, 3.81, 4.16), (1.44, 1.59, 1.77), (1.16, 1.11, 1.06)),
    0.8: ((3.65, 4.36, 5.42), (3.65, 3.99, 4.39), (1.58, 1.75, 1.94), (1.10, 1.04, 0.954)),
    0.7: ((3.82, 4.54, 5.58), (3.82, 4.21, 4.67), (1.76, 1.95, 2.18), (1.05, 0.965, 0.852)),
    0.6: ((4.06, 4.78, 5.80), (4.06, 4.50, 5.04), (2.01, 2.23, 2.50), (1.01, 0.892, 0.751)),
    0.5: ((4.37, 5.10, 6.11), (4.37, 4.90, 5.56), (2.35, 2.62, 2.96), (0.958, 0.819, 0.650)),
    0.4: ((4.84, 5.57, 6.57), (4.84, 5.48, 6.31), (2.88, 3.24, 3.70), (0.912, 0.747, 0.549)),
    0.3: ((5.57, 6.34, 7.34), (5.57, 6.40, 7.51), (3.79, 4.32, 5.01), (0.868, 0.674, 0.446)),
    0.2: ((6.96, 7.78, 8.82), (6.96, 8.14, 9.79), (5.72, 6.63, 7.89), (0.828, 0.601, 0.341)),
    0.1: ((10.7, 11.7, 12.9), (10.7, 12.8, 16.0), (12.2, 14.6, 18.0), (0.795, 0.526, 0.228)),
}


def _interp_nu(c3, nu):
    """CONTACT's interpolation in Poisson's ratio: a parabola in 1/C through nu = 0, 0.25, 0.5."""
    inv = 1.0 / np.asarray(c3, float)
    nus = np.array([0.0, 0.25, 0.5])
    coef = np.polyfit(nus, inv, 2)
    return 1.0 / np.polyval(coef, nu)


@dataclass(frozen=True)
class KalkerTable:
    """C11, C22, C23, C33 on a uniform grid of q = ln(a/b), a = rolling semi-axis."""

    q0: float
    dq: float
    C: np.ndarray  # shape (n, 4)


def build_kalker_table(nu: float, n_points: int = 401) -> KalkerTable:
    """Kalker coefficients for Poisson's ratio ``nu``, resampled linearly in ln(a/b) on [0.1, 10]."""
    keys = []
    rows = []
    for r, c in sorted(_KALKER_A_LE_B.items()):
        keys.append(math.log(r))
        rows.append([_interp_nu(cij, nu) for cij in c])
    for r, c in sorted(_KALKER_A_GT_B.items(), reverse=True):
        keys.append(math.log(1.0 / r))
        rows.append([_interp_nu(cij, nu) for cij in c])
    keys = np.array(keys)
    rows = np.array(rows)
    q = np.linspace(keys[0], keys[-1], n_points)
    C = np.stack([np.interp(q, keys, rows[:, j]) for j in range(4)], axis=1)
    return KalkerTable(q0=float(q[0]), dq=float(q[1] - q[0]), C=C)


def lookup_kalker(table: KalkerTable, a_over_b):
    """Linear interpolation of (C11, C22, C23, C33) at a/b (clamped to 0.1 ... 10)."""
    q = np.log(np.asarray(a_over_b, float))
    u = np.clip((q - table.q0) / table.dq, 0.0, table.C.shape[0] - 1.000001)
    i = np.floor(u).astype(int)
    w = (u - i)[..., None]
    return table.C[i] * (1.0 - w) + table.C[i + 1] * w
