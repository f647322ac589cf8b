"""Elastic SDOF response and response spectra by the exact piecewise-linear recurrence.

Pure functions over arrays (eqsig style, ``calc_<measure>(acc, dt)``); SI units: acceleration in
m/s², periods in s, displacement in m.

The oscillator is ü + 2ζω u̇ + ω² u = −a_g(t) (u relative to the ground). Between samples the
ground acceleration is taken as linear, for which the response over one step is exact:

    [u_{i+1}, u̇_{i+1}]ᵀ = A [u_i, u̇_i]ᵀ + B [a_i, a_{i+1}]ᵀ

with A, B from Nigam & Jennings (1969), "Calculation of response spectra from strong-motion
earthquake records", BSSA 59(2), 909–922, Eqs. (25)–(27) (also Chopra, *Dynamics of Structures*,
§5.2 "interpolation of excitation"). The recurrence is evaluated as a second-order IIR filter
(its z-transform) with :func:`scipy.signal.lfilter`, which is the same recurrence in C.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: default spectrum periods: 0.02–5 s, log spaced
DEFAULT_PERIODS_S = np.geomspace(0.02, 5.0, 100)


def nigam_jennings_coefficients(period_s: float, damping: float, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A (2×2) and B (2×2) of the exact step for piecewise-linear ground acceleration.

    Nigam & Jennings (1969) Eqs. (25)–(27), for 0 ≤ ζ < 1. Returns (A, B) such that
    x_{i+1} = A x_i + B [a_i, a_{i+1}] with x = [u, u̇].
    """
    w = 2.0 * np.pi / period_s
    z = damping
    if not 0.0 <= z < 1.0:
        raise ValueError(f"damping ratio must be in [0, 1), got {damping}")
    h = dt_s
    sq = np.sqrt(1.0 - z * z)
    wd = w * sq
    e = np.exp(-z * w * h)
    s, c = np.sin(wd * h), np.cos(wd * h)
    # free vibration over one step (homogeneous solution)
    a11 = e * (z / sq * s + c)
    a12 = e * s / wd
    a21 = -w / sq * e * s
    a22 = e * (c - z / sq * s)
    # particular solution for the linear ramp of -a_g
    k1 = (2.0 * z * z - 1.0) / (w * w * h)
    k2 = 2.0 * z / (w ** 3 * h)
    b11 = e * ((k1 + z / w) * s / wd + (k2 + 1.0 / w ** 2) * c) - k2
    b12 = -e * (k1 * s / wd + k2 * c) - 1.0 / w ** 2 + k2
    b21 = (e * ((k1 + z / w) * (c - z / sq * s) - (k2 + 1.0 / w ** 2) * (wd * s + z * w * c))
           + 1.0 / (w * w * h))
    b22 = -e * (k1 * (c - z / sq * s) - k2 * (wd * s + z * w * c)) - 1.0 / (w * w * h)
    return np.array([[a11, a12], [a21, a22]]), np.array([[b11, b12], [b21, b22]])


def _recurrence_filters(A: np.ndarray, B: np.ndarray):
    """Numerator/denominator of u and u̇ as IIR filters of a_g (zero initial state).

    From z·X = A X + (B₀ + z B₁) a:  X = adj(zI − A)(B₀ + z B₁) a / det(zI − A).
    """
    (a11, a12), (a21, a22) = A
    b0, b1 = B[:, 0], B[:, 1]
    den = np.array([1.0, -(a11 + a22), a11 * a22 - a12 * a21])
    num_u = np.array([b1[0], b0[0] - a22 * b1[0] + a12 * b1[1], -a22 * b0[0] + a12 * b0[1]])
    num_v = np.array([b1[1], b0[1] - a11 * b1[1] + a21 * b1[0], -a11 * b0[1] + a21 * b0[0]])
    return num_u, num_v, den


def _interpolate(acc: np.ndarray, n_sub: int) -> np.ndarray:
    """Linear interpolation with n_sub sub-steps per step (the same piecewise-linear excitation)."""
    if n_sub <= 1:
        return acc
    x_old = np.arange(acc.size)
    x_new = np.arange((acc.size - 1) * n_sub + 1) / n_sub
    return np.interp(x_new, x_old, acc)


def _from_rest(num: np.ndarray, den: np.ndarray, acc: np.ndarray, b_row: np.ndarray) -> np.ndarray:
    """Run the recurrence as ``lfilter(num, den, acc)`` from rest at t = 0 (x_0 = 0).

    The IIR form holds from the third sample on; the initial filter state (transposed direct
    form II) is set so that y_0 = 0 and y_1 = B_row·[a_0, a_1], the exact first step from rest.
    """
    from scipy.signal import lfilter

    y1 = b_row[0] * acc[0] + b_row[1] * acc[1]
    zi = np.array([-num[0] * acc[0], y1 - num[0] * acc[1] - num[1] * acc[0]])
    y, _ = lfilter(num, den, acc, zi=zi)
    return y


def calc_sdof_response(acc, dt, period, damping=0.05, n_sub: int = 1):
    """Relative displacement u (m) and velocity u̇ (m/s) of a linear SDOF under ground acceleration.

    Exact for ground acceleration linear between samples (Nigam & Jennings 1969), starting from
    rest at t = 0. With ``n_sub`` > 1 the response is also reported at n_sub − 1 points inside
    every step (same excitation, finer look at the peaks). Returns two arrays of length
    (npts − 1)·n_sub + 1.
    """
    acc_fine = _interpolate(np.asarray(acc, dtype=float), n_sub)
    A, B = nigam_jennings_coefficients(period, damping, dt / n_sub)
    num_u, num_v, den = _recurrence_filters(A, B)
    return _from_rest(num_u, den, acc_fine, B[0]), _from_rest(num_v, den, acc_fine, B[1])


@dataclass(frozen=True)
class ResponseSpectrum:
    """Linear elastic response spectrum (all arrays of shape (n_periods,)).

    periods_s : s; psa_mps2 : pseudo-spectral acceleration ω²·SD; psv_mps : pseudo-spectral
    velocity ω·SD; sd_m : spectral displacement max|u|; damping : ratio of critical.
    """

    periods_s: np.ndarray
    psa_mps2: np.ndarray
    psv_mps: np.ndarray
    sd_m: np.ndarray
    damping: float


def calc_response_spectrum(acc, dt, periods=None, damping=0.05, points_per_period: int = 20) -> ResponseSpectrum:
    """PSA, PSV and SD of ``acc`` (m/s², step ``dt`` s) at ``periods`` (s), 5 % damping by default.

    SD(T) = max_t |u(t)| by the exact piecewise-linear recurrence (Nigam & Jennings 1969);
    PSV = ω·SD, PSA = ω²·SD (Chopra, *Dynamics of Structures*, §6.6). Where dt > T/points_per_period
    the response is also sampled inside the steps (same excitation), so short-period peaks are
    not missed. A period of 0 gives the rigid-oscillator limit PSA = PGA.
    """
    acc = np.asarray(acc, dtype=float)
    periods = DEFAULT_PERIODS_S if periods is None else np.atleast_1d(np.asarray(periods, dtype=float))
    if np.any(periods < 0):
        raise ValueError("periods must be non-negative")
    sd = np.empty(periods.size)
    psa = np.empty(periods.size)
    fine_cache: dict[int, np.ndarray] = {}
    for i_period, period in enumerate(periods):
        if period == 0.0:
            sd[i_period], psa[i_period] = 0.0, np.max(np.abs(acc))
            continue
        n_sub = max(1, int(np.ceil(points_per_period * dt / period)))
        if n_sub not in fine_cache:
            fine_cache[n_sub] = _interpolate(acc, n_sub)
        A, B = nigam_jennings_coefficients(period, damping, dt / n_sub)
        num_u, _, den = _recurrence_filters(A, B)
        sd[i_period] = np.max(np.abs(_from_rest(num_u, den, fine_cache[n_sub], B[0])))
        psa[i_period] = (2.0 * np.pi / period) ** 2 * sd[i_period]
    omega = 2.0 * np.pi / np.where(periods > 0, periods, np.inf)  # 0 for the rigid limit, where SD = 0
    psv = sd * omega
    return ResponseSpectrum(periods_s=periods, psa_mps2=psa, psv_mps=psv, sd_m=sd, damping=float(damping))


def calc_psa(acc, dt, period, damping=0.05) -> float:
    """Pseudo-spectral acceleration Sa(T, ζ) in m/s² at one period (see calc_response_spectrum)."""
    return float(calc_response_spectrum(acc, dt, [period], damping).psa_mps2[0])
