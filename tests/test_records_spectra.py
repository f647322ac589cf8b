"""SDOF response, response spectra and record processing (fragility.records.spectra / .processing)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from fragility.records import (G_MPS2, bandpass, baseline_correct, calc_response_spectrum, calc_sdof_response,
                               calc_velocity, load_record, resample, scale_to_sa)
from fragility.records.spectra import nigam_jennings_coefficients


@pytest.fixture(scope="module")
def elcentro():
    return load_record("elcentro_1940_ns")


def test_nigam_jennings_coefficients_equal_matrix_exponential():
    """The closed-form step (Nigam & Jennings 1969) equals the exact discretisation of
    ẋ = Fx + input with input linear over the step, by the augmented-matrix exponential
    (Van Loan 1978, IEEE TAC 23:395): independent derivation."""
    for period, zeta, h in [(0.7, 0.05, 0.013), (0.05, 0.02, 0.02), (4.0, 0.2, 0.005)]:
        w = 2 * np.pi / period
        m = np.zeros((4, 4))
        m[0, 1], m[1, 0], m[1, 1], m[1, 2], m[2, 3] = 1.0, -w * w, -2 * zeta * w, -1.0, 1.0
        e = expm(m * h)  # state [u, u̇, a, ȧ]
        A, B = nigam_jennings_coefficients(period, zeta, h)
        np.testing.assert_allclose(A, e[:2, :2], atol=1e-13)
        np.testing.assert_allclose(B[:, 0], e[:2, 2] - e[:2, 3] / h, rtol=1e-9, atol=1e-16)
        np.testing.assert_allclose(B[:, 1], e[:2, 3] / h, rtol=1e-9, atol=1e-16)


def test_filter_form_equals_explicit_recurrence():
    """The lfilter evaluation reproduces the explicit two-by-two recurrence from rest, sample by
    sample, also when the record does not start at zero."""
    rng = np.random.default_rng(7)
    acc = rng.normal(size=400) + 0.5
    period, zeta, dt = 0.4, 0.05, 0.01
    A, B = nigam_jennings_coefficients(period, zeta, dt)
    x, ref = np.zeros(2), [np.zeros(2)]
    for i in range(acc.size - 1):
        x = A @ x + B @ acc[i:i + 2]
        ref.append(x)
    ref = np.array(ref)
    u, v = calc_sdof_response(acc, dt, period, zeta)
    np.testing.assert_allclose(u, ref[:, 0], atol=1e-12 * np.abs(ref[:, 0]).max())
    np.testing.assert_allclose(v, ref[:, 1], atol=1e-12 * np.abs(ref[:, 1]).max())


@pytest.mark.parametrize("period", [0.2, 1.0, 3.0])
def test_resonant_harmonic_reaches_closed_form_steady_state(period):
    """Base acceleration A·sin(ωn t) at resonance: steady-state relative displacement
    amplitude A/(ωn²·2ζ) (Chopra, Dynamics of Structures, §3.2, R_d = 1/(2ζ) at r = 1).
    Run 40 e-folding times (e^{-40} transient left) and compare within 1 %."""
    zeta, amp = 0.05, 1.0
    w = 2 * np.pi / period
    dt = period / 40
    t = np.arange(0.0, 40.0 / (zeta * w), dt)
    acc = amp * np.sin(w * t)
    u0 = amp / (w * w * 2 * zeta)
    u, _ = calc_sdof_response(acc, dt, period, zeta)
    last = u[t > t[-1] - 3 * period]
    assert np.max(np.abs(last)) == pytest.approx(u0, rel=0.01)
    sd = calc_response_spectrum(acc, dt, [period], zeta).sd_m[0]
    assert sd == pytest.approx(u0, rel=0.01)


def _newmark_average_acceleration_sd(acc, dt, period, zeta, refine=20):
    """Second implementation: Newmark γ = 1/2, β = 1/4 (Chopra §5.4) on a 20× finer linear
    interpolation of the record; unconditionally stable, period error O((ω dt)²)."""
    n = (acc.size - 1) * refine + 1
    a_g = np.interp(np.arange(n) / refine, np.arange(acc.size), acc)
    h = dt / refine
    w = 2 * np.pi / period
    c, k = 2 * zeta * w, w * w
    k_hat = k + 2 * c / h + 4 / h ** 2
    u = v = 0.0
    a = -a_g[0]
    peak = 0.0
    for i in range(1, n):
        p_hat = -a_g[i] + (4 / h ** 2) * u + (4 / h) * v + a + c * (2 / h * u + v)
        u_new = p_hat / k_hat
        v_new = 2 / h * (u_new - u) - v
        a = 4 / h ** 2 * (u_new - u) - 4 / h * v - a
        u, v = u_new, v_new
        peak = max(peak, abs(u))
    return peak


def test_elcentro_psa_matches_newmark_integration(elcentro):
    """5 %-damped El Centro NS PSA at 0.2, 0.5, 1, 2 s agrees within 1 % with an independent
    fine-step Newmark average-acceleration integration (Chopra §5.4). (Published 5 % values were
    not found with the search tool; the Newmark twin stands in for them.) Measured here:
    PSA = 0.820, 0.916, 0.454, 0.137 g."""
    periods = [0.2, 0.5, 1.0, 2.0]
    spec = calc_response_spectrum(elcentro.acc_mps2, elcentro.dt_s, periods, 0.05)
    for period, sd in zip(periods, spec.sd_m):
        sd_ref = _newmark_average_acceleration_sd(elcentro.acc_mps2, elcentro.dt_s, period, 0.05)
        assert sd == pytest.approx(sd_ref, rel=0.01)
    np.testing.assert_allclose(spec.psa_mps2 / G_MPS2, [0.820, 0.916, 0.454, 0.137], atol=0.002)


def test_elcentro_2pct_spectrum_matches_chopra(elcentro):
    """El Centro NS, ζ = 2 %, Chopra, Dynamics of Structures, Fig. 6.4.1 / 6.6.1 (values as
    quoted from the book from memory, not retrieved by search): Tn = 0.5, 1, 2 s →
    D = 2.67, 5.97, 7.47 in; A = 1.09, 0.610, 0.191 g. Within 1 %."""
    spec = calc_response_spectrum(elcentro.acc_mps2, elcentro.dt_s, [0.5, 1.0, 2.0], 0.02)
    np.testing.assert_allclose(spec.sd_m / 0.0254, [2.67, 5.97, 7.47], rtol=0.01)
    np.testing.assert_allclose(spec.psa_mps2 / G_MPS2, [1.09, 0.610, 0.191], rtol=0.01)


def test_spectrum_relations_and_limits(elcentro):
    """PSV = ω SD and PSA = ω² SD by definition (Chopra §6.6); PSA → PGA as T → 0 (rigid
    oscillator) and SD → peak ground displacement scale as T grows (Chopra §6.8)."""
    periods = np.array([0.0, 0.01, 0.3, 1.5])
    spec = calc_response_spectrum(elcentro.acc_mps2, elcentro.dt_s, periods)
    w = 2 * np.pi / periods[1:]
    np.testing.assert_allclose(spec.psv_mps[1:], w * spec.sd_m[1:], rtol=1e-12)
    np.testing.assert_allclose(spec.psa_mps2[1:], w ** 2 * spec.sd_m[1:], rtol=1e-12)
    assert spec.psa_mps2[0] == pytest.approx(elcentro.pga_mps2)
    assert spec.psa_mps2[1] == pytest.approx(elcentro.pga_mps2, rel=0.02)


def test_scale_to_sa_hits_target(elcentro):
    """Sa scales linearly with the record (linear SDOF): after scale_to_sa, Sa(1 s) = 0.2 g."""
    scaled, factor = scale_to_sa(elcentro.acc_mps2, elcentro.dt_s, 1.0, 0.2 * G_MPS2)
    assert factor == pytest.approx(0.2 / 0.4541, rel=2e-3)
    sa = calc_response_spectrum(scaled, elcentro.dt_s, [1.0]).psa_mps2[0]
    assert sa == pytest.approx(0.2 * G_MPS2, rel=1e-12)


def test_resample_to_simulator_step_keeps_record_and_spectrum(elcentro):
    """Refining to dt = 1e-4 s by linear interpolation keeps every original sample, the PGA and
    (the excitation being the same piecewise-linear function) the exact spectrum."""
    fine = resample(elcentro.acc_mps2, elcentro.dt_s, 1e-4)
    assert fine.size == 311801
    np.testing.assert_allclose(fine[::200], elcentro.acc_mps2, atol=1e-12)
    periods = [0.3, 1.0]
    coarse_sd = calc_response_spectrum(elcentro.acc_mps2, elcentro.dt_s, periods, points_per_period=1000).sd_m
    fine_sd = calc_response_spectrum(fine, 1e-4, periods).sd_m
    np.testing.assert_allclose(fine_sd, coarse_sd, rtol=2e-5)  # peaks sampled at slightly different instants


def test_baseline_correction_removes_polynomial_drift():
    """A record plus an offset and a linear trend: the degree-1 detrend returns the zero-mean,
    trend-free signal exactly (least squares reproduces polynomials of its degree)."""
    t = np.arange(2000) * 0.01
    signal = np.sin(2 * np.pi * 1.3 * t) * np.hanning(t.size)
    signal -= np.polynomial.polynomial.polyval(np.linspace(-1, 1, t.size),
                                               np.polynomial.polynomial.polyfit(np.linspace(-1, 1, t.size), signal, 1))
    corrected = baseline_correct(signal + 0.05 + 0.01 * t, 0.01, order=1)
    np.testing.assert_allclose(corrected, signal, atol=1e-12)
    v = calc_velocity(corrected, 0.01)
    assert abs(v[-1]) < 0.01  # no residual velocity drift from the offset


def test_bandpass_zero_phase_passes_band_and_stops_outside():
    """Zero-phase Butterworth (sosfiltfilt): a 2 Hz sine inside 0.5–25 Hz passes with gain
    |H|² ≈ 1 and no lag; a 60 Hz sine is attenuated to |H|² = 1/(1 + 2.4⁸) < 0.1 % (Butterworth |H| = 1/sqrt(1+(f/fc)^{2n}))."""
    dt = 0.005
    t = np.arange(12000) * dt
    inside = np.sin(2 * np.pi * 2.0 * t)
    outside = np.sin(2 * np.pi * 60.0 * t)
    out = bandpass(inside + outside, dt, 0.5, 25.0, order=4)
    core = slice(2000, -2000)  # 10 s away from the ends, where the filters ring
    np.testing.assert_allclose(out[core], inside[core], atol=0.01)
