"""Synthetic records and the GB 50111-2006 design spectrum (fragility.records.synthetic / .design_spectrum)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from fragility.errors import UserInputError
from fragility.records import G_MPS2, calc_response_spectrum
from fragility.records.design_spectrum import (amplification_factor, characteristic_period, design_acceleration_g,
                                               design_spectrum)
from fragility.records.synthetic import (clough_penzien_psd, clough_penzien_record, jennings_envelope, site_parameters,
                                         simulate_clough_penzien, spectral_representation,
                                         spectrum_compatible_record)


def test_same_seed_same_record_different_seed_different_record():
    """All randomness flows from one numpy Generator seed (scikit-learn random_state practice)."""
    a = clough_penzien_record(10.0, 0.01, "medium", 0.2, seed=42)
    b = clough_penzien_record(10.0, 0.01, "medium", 0.2, seed=42)
    c = clough_penzien_record(10.0, 0.01, "medium", 0.2, seed=43)
    np.testing.assert_array_equal(a.acc_mps2, b.acc_mps2)
    assert not np.allclose(a.acc_mps2, c.acc_mps2)
    assert a.pga_g == pytest.approx(0.2, rel=1e-12) and a.npts == 1001


def test_site_parameter_table():
    """Der Kiureghian & Neuenhofer (1992) firm/medium/soft and Chinese site II values
    (docs/physics.md §12.1) are what the data table holds."""
    assert site_parameters("firm") == {"omega_g": 15.0, "zeta_g": 0.6, "omega_f": 1.5, "zeta_f": 0.6}
    assert site_parameters("soft")["omega_g"] == 5.0 and site_parameters("medium")["zeta_g"] == 0.4
    assert site_parameters("II")["omega_g"] == pytest.approx(17.95)
    assert site_parameters(2) == site_parameters("II")
    with pytest.raises(UserInputError):
        site_parameters("rock-ish")


def test_kanai_tajimi_integral_closed_form():
    """With the high-pass removed (ω_f → 0), ∫₀^∞ G dω = π G0 ω_g (1 + 4ζ_g²)/(4ζ_g)
    (docs/physics.md §12.1, Kanai–Tajimi variance)."""
    wg, zg = 10.0, 0.4
    val, _ = quad(lambda w: clough_penzien_psd(w, wg, zg, 1e-6, 0.6), 0, np.inf, limit=400)
    assert val == pytest.approx(np.pi * wg * (1 + 4 * zg ** 2) / (4 * zg), rel=1e-4)


def test_mean_psd_of_200_samples_matches_clough_penzien_target():
    """Spectral representation (Shinozuka & Deodatis 1991): the ensemble-mean PSD of 200
    stationary samples (Welch estimate, one-sided, per rad/s) equals the Clough–Penzien target
    within 10 % wherever the target is at least 30 % of its peak (the dominant band, 1.2–14.7
    rad/s for the medium site); measured max error 7 %."""
    p = site_parameters("medium")
    dt, npts, g0 = 0.01, 4096, 0.01
    rng = np.random.default_rng(2024)
    psd_sum = None
    for _ in range(200):
        acc = spectral_representation(npts, dt, lambda w: clough_penzien_psd(w, g0=g0, **p), rng)
        f, pxx = welch(acc, fs=1.0 / dt, nperseg=2048)
        psd_sum = pxx if psd_sum is None else psd_sum + pxx
    omega = 2 * np.pi * f
    estimate = psd_sum / 200 / (2 * np.pi)  # per Hz → per rad/s
    target = clough_penzien_psd(omega, g0=g0, **p)
    band = target >= 0.3 * target.max()
    assert band.sum() > 20
    rel = np.abs(estimate[band] / target[band] - 1)
    assert rel.max() < 0.10


def test_envelope_shape():
    """Jennings et al. (1968) envelope: (t/t1)² rise, flat strong phase, e^{−c(t−t2)} decay."""
    t = np.array([0.0, 1.0, 2.0, 5.0, 10.0, 12.0])
    f = jennings_envelope(t, 2.0, 10.0, 0.3)
    np.testing.assert_allclose(f, [0.0, 0.25, 1.0, 1.0, 1.0, np.exp(-0.6)])


def test_enveloped_sample_is_quiet_at_the_start():
    """Under the envelope the first 0.5 s carry (0.5/1.5)² ≈ 11 % of the amplitude or less."""
    acc = simulate_clough_penzien(20.0, 0.01, "firm", pga=1.0, seed=3)
    assert np.abs(acc[:50]).max() < 0.3 * np.abs(acc).max()


def test_gb50111_table_values_and_branches():
    """GB 50111-2006 (docs/physics.md §12.3): T_g(zone 2, site III) = 0.55 s; β = 1 + 12.5T,
    2.25, 2.25T_g/T, 0.45; continuous at 0.1 s, T_g and 5T_g; A_g(8, 0.20g, rare) = 0.38 g."""
    assert characteristic_period("III", 2) == 0.55 and characteristic_period(1, 1) == 0.25
    tg = 0.45
    beta = amplification_factor([0.0, 0.05, 0.1, 0.3, tg, 1.0, 5 * tg, 4.0], tg)
    np.testing.assert_allclose(beta, [1.0, 1.625, 2.25, 2.25, 2.25, 2.25 * tg / 1.0, 0.45, 0.45])
    eps = 1e-9
    for t_knot in (0.1, tg, 5 * tg):
        left, right = amplification_factor([t_knot - eps, t_knot + eps], tg)
        assert left == pytest.approx(right, abs=1e-6)
    assert design_acceleration_g("8 (0.20g)", "rare") == 0.38
    assert design_acceleration_g("0.30g", "frequent") == 0.10
    assert design_spectrum([0.2], 0.2, "II", 1)[0] == pytest.approx(0.45)
    with pytest.raises(UserInputError):
        characteristic_period("V", 1)


@pytest.mark.parametrize("site_class, zone, seed", [("II", 1, 0), ("IV", 2, 0)])
def test_spectrum_compatible_record_within_10pct(site_class, zone, seed):
    """A spectrum-compatible record (iterative Fourier-amplitude scaling, Gasparini & Vanmarcke
    1976) lies within ±10 % of the GB 50111-2006 5 % spectrum for A_g = 0.2 g over 0.1–3 s,
    checked here on 300 periods that are not the 120 control periods."""
    record = spectrum_compatible_record(0.2, site_class, zone, duration_s=20.0, dt_s=0.01, seed=seed)
    periods = np.geomspace(0.1, 3.0, 300)
    psa = calc_response_spectrum(record.acc_mps2, record.dt_s, periods, 0.05).psa_mps2
    target = design_spectrum(periods, 0.2 * G_MPS2, site_class, zone)
    assert np.max(np.abs(psa / target - 1)) <= 0.10
    assert 0.15 < record.pga_g < 0.27  # the peak stays near A_g (β(0) = 1)
    again = spectrum_compatible_record(0.2, site_class, zone, duration_s=20.0, dt_s=0.01, seed=seed)
    np.testing.assert_array_equal(again.acc_mps2, record.acc_mps2)
