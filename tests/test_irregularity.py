"""Track irregularity spectra and samples (fragility.campaign.irregularity, docs/physics.md §5).

Independent references, stated per test: the spectrum formulas written out here from the fact
sheet, the closed-form band integral ∫S dΩ by scipy.integrate.quad, the fact sheet's reference RMS
values, and scipy.signal.welch periodograms.

Most tests use a realisation exactly one series period long (2π/ΔΩ, less one step): over a full
period the difference-frequency cross terms Σ_{k≠l} a_k a_l cos((Ω_k − Ω_l)s + …) average to zero
for any phases, so the sample variance equals Σ S(Ω_k) ΔΩ up to the mean and the sum-frequency
terms, which are O(1/(2 Ω_min L)) ≈ 0.5 % of the variance. A 2 km track is only ~17 (German) or
~10 (Chinese) of the longest wavelengths and its variance scatters by 1–19 % (1σ) between seeds,
which is the physics of a short track, not an error of the generator.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from fragility.errors import UserInputError
from fragility.campaign.irregularity import (
    COMPONENTS,
    HALF_RAIL_SPACING_M,
    IrregularitySample,
    effective_n_terms,
    irregularity_arrays,
    psd,
    psd_alignment,
    psd_cross_level,
    psd_gauge,
    psd_vertical_profile,
    sample_irregularity,
)

BANDS = {"german_low": (1.0, 120.0), "german_high": (1.0, 120.0), "chinese_ballastless": (2.0, 200.0)}
STEP = 0.25
FIELDS = {"vertical_profile": "vertical_profile_m", "alignment": "alignment_m",
          "cross_level": "cross_level_rad", "gauge": "gauge_m"}


def full_period_length(spectrum, n_terms=2048):
    """Grid length just inside one series period 2π/ΔΩ (so N stays at n_terms)."""
    lo, hi = BANDS[spectrum]
    period = 2 * math.pi * n_terms / (2 * math.pi / lo - 2 * math.pi / hi)
    return (math.floor(period / STEP) - 1) * STEP


def band_variance(component, spectrum):
    """∫ S dΩ over the band by adaptive quadrature (the closed-form spectrum, not the series)."""
    lo, hi = BANDS[spectrum]
    return quad(lambda o: float(psd(component, o, spectrum)), 2 * math.pi / hi, 2 * math.pi / lo, limit=400)[0]


def components_of(sample):
    return np.stack([getattr(sample, FIELDS[c]) for c in COMPONENTS])


# ---------------------------------------------------------------------------- spectra

def test_german_psd_equals_fact_sheet_formulas():
    """Reference: docs/physics.md §5.1 formulas and table, typed in here independently."""
    omega = np.geomspace(0.01, 10.0, 57)
    oc, orr, os_, b = 0.8246, 0.0206, 0.4380, 0.75
    d2 = (omega ** 2 + orr ** 2) * (omega ** 2 + oc ** 2)
    d3 = d2 * (omega ** 2 + os_ ** 2)
    for name, av, aa, ag in (("german_low", 4.032e-7, 2.119e-7, 0.532e-7), ("german_high", 10.80e-7, 6.125e-7, 1.032e-7)):
        np.testing.assert_allclose(psd_vertical_profile(omega, name), av * oc ** 2 / d2, rtol=1e-13)
        np.testing.assert_allclose(psd_alignment(omega, name), aa * oc ** 2 / d2, rtol=1e-13)
        np.testing.assert_allclose(psd_cross_level(omega, name), av / b ** 2 * oc ** 2 * omega ** 2 / d3, rtol=1e-13)
        np.testing.assert_allclose(psd_gauge(omega, name), ag * oc ** 2 * omega ** 2 / d3, rtol=1e-13)


def test_chinese_psd_equals_tbt3352_table_converted_to_omega():
    """Reference: docs/physics.md §5.2 table at one point inside every segment; S_Ω = S_f/(2π)·1e-6,
    cross-level height mapped to the angle by θ = Δh/(2b)."""
    cases = {  # component: [(f 1/m, A, n)] one point per segment
        "vertical_profile": [(0.01, 1.0544e-5, 3.3891), (0.03, 3.5588e-3, 1.9271), (0.1, 1.9784e-2, 1.3643), (0.3, 3.9488e-4, 3.4516)],
        "alignment": [(0.02, 3.9513e-3, 1.8670), (0.08, 1.1047e-2, 1.5354), (0.3, 7.5633e-4, 2.8171)],
        "cross_level": [(0.01, 3.6148e-3, 1.7278), (0.05, 4.3685e-2, 1.0461), (0.3, 4.5867e-3, 2.0939)],
        "gauge": [(0.05, 5.4978e-2, 0.8282), (0.2, 5.0701e-3, 1.9037), (0.4, 1.8778e-4, 4.5948)],
    }
    for component, points in cases.items():
        for f, a, n in points:
            expected = a / f ** n / (2 * math.pi) * 1e-6
            if component == "cross_level":
                expected /= (2 * 0.75) ** 2
            got = float(psd(component, 2 * math.pi * f, "chinese_ballastless"))
            assert got == pytest.approx(expected, rel=1e-12), (component, f)


def test_chinese_psd_is_continuous_at_breakpoints():
    """Reference: docs/physics.md §5.2, segment ratios 0.996–1.001 at every breakpoint."""
    breakpoints = {"vertical_profile": (0.0187, 0.0474, 0.1533), "alignment": (0.0450, 0.1234),
                   "cross_level": (0.0258, 0.1163), "gauge": (0.1090, 0.2938)}
    for component, fs in breakpoints.items():
        for f in fs:
            below, above = psd(component, 2 * math.pi * np.array([f * (1 - 1e-9), f * (1 + 1e-9)]), "chinese_ballastless")
            assert below / above == pytest.approx(1.0, abs=0.005), (component, f)


# fact sheet §5.1 / §5.2 reference RMS, with the number of decimals quoted there (mm or mrad)
REFERENCE_RMS = [
    ("german_low", {"vertical_profile": 2.57, "alignment": 1.86, "cross_level": 1.21, "gauge": 0.33}),
    ("german_high", {"vertical_profile": 4.21, "alignment": 3.17, "cross_level": 1.98, "gauge": 0.46}),
    # Chinese cross-level quoted as a height difference (mm): Δh = 2bθ
    ("chinese_ballastless", {"vertical_profile": 1.22, "alignment": 0.67, "cross_level": 0.52, "gauge": 0.34}),
]


def _to_quoted_unit(component, spectrum, sigma):
    """σ in the fact sheet's unit: mm, mrad for the German cross-level, mm of Δh for the Chinese one."""
    if component == "cross_level" and spectrum == "chinese_ballastless":
        return sigma * 2 * HALF_RAIL_SPACING_M * 1e3
    return sigma * 1e3


@pytest.mark.parametrize("spectrum,reference", REFERENCE_RMS)
def test_band_integral_matches_fact_sheet_rms(spectrum, reference):
    """Reference: fact sheet RMS (quoted to 0.01 mm / 0.01 mrad); quad of our PSD must round to it."""
    for component, quoted in reference.items():
        sigma = _to_quoted_unit(component, spectrum, math.sqrt(band_variance(component, spectrum)))
        assert abs(sigma - quoted) <= 0.005 + 1e-9, (component, sigma, quoted)


def test_psd_rejects_negative_wavenumber_and_unknown_names():
    with pytest.raises(UserInputError):
        psd_vertical_profile(-1.0)
    with pytest.raises(UserInputError):
        psd_gauge(1.0, "british")
    with pytest.raises(UserInputError):
        psd("twist", 1.0)


# ---------------------------------------------------------------------------- samples: variance and RMS

@pytest.mark.parametrize("spectrum", list(BANDS))
def test_sample_variance_equals_band_integral(spectrum):
    """Reference: ∫S dΩ by quad. Tolerance 2 % on the variance over one series period: the
    residual terms are O(1/(2 Ω_min L)) ≈ 0.5 % (module docstring); the largest seen over 160
    seed × component trials was 1.1 %."""
    lo, hi = BANDS[spectrum]
    length = full_period_length(spectrum)
    for seed in (0, 1, 2):
        sample = sample_irregularity(seed, length, spectrum, wavelength_min_m=lo, wavelength_max_m=hi)
        for component, x in zip(COMPONENTS, components_of(sample)):
            assert np.var(x) / band_variance(component, spectrum) == pytest.approx(1.0, abs=0.02), (seed, component)


@pytest.mark.parametrize("spectrum,reference", REFERENCE_RMS)
def test_sample_rms_matches_fact_sheet(spectrum, reference):
    """Reference: fact sheet RMS. Tolerance: 1 % of σ (half the 2 % variance tolerance) plus half a
    unit of the last quoted digit (0.005)."""
    lo, hi = BANDS[spectrum]
    sample = sample_irregularity(7, full_period_length(spectrum), spectrum, wavelength_min_m=lo, wavelength_max_m=hi)
    rms = sample.rms()
    for component, quoted in reference.items():
        got = _to_quoted_unit(component, spectrum, rms[FIELDS[component]])
        assert abs(got - quoted) <= 0.01 * quoted + 0.005, (component, got, quoted)


@pytest.mark.parametrize("spectrum", ["german_low", "chinese_ballastless"])
def test_seed_averaged_periodogram_follows_target_psd(spectrum):
    """Reference: scipy.signal.welch (Hann, 50 % overlap), averaged over 16 seeds, against the
    closed-form PSD at every Welch bin inside the band (2 Ω_min … Ω_max/1.25, away from the band
    edges where the window leaks the cut-off). Tolerance 15 % per bin (seen: ≤ 9 %), 10 % on the
    average over each of 8 log-spaced sub-bands (seen: ≤ 5.3 %)."""
    lo, hi = BANDS[spectrum]
    length = full_period_length(spectrum)
    nperseg = 1024 if spectrum.startswith("german") else 2048      # 256 m / 512 m segments
    total = 0.0
    n_seeds = 16
    for seed in range(n_seeds):
        sample = sample_irregularity(1000 + seed, length, spectrum, wavelength_min_m=lo, wavelength_max_m=hi)
        f, p = welch(components_of(sample), fs=1.0 / STEP, window="hann", nperseg=nperseg, detrend=False)
        total = total + p
    omega = 2 * math.pi * f
    s_est = total / n_seeds / (2 * math.pi)                        # one-sided, per 1/m → per rad/m
    inside = (omega >= 2 * 2 * math.pi / hi) & (omega <= 2 * math.pi / lo / 1.25)
    edges = np.geomspace(omega[inside][0], omega[inside][-1] * (1 + 1e-9), 9)
    sub_band = np.digitize(omega[inside], edges) - 1
    for i, component in enumerate(COMPONENTS):
        ratio = s_est[i, inside] / psd(component, omega[inside], spectrum)
        assert np.max(np.abs(ratio - 1)) < 0.15, component
        band_means = np.array([ratio[sub_band == j].mean() for j in range(8)])
        assert np.max(np.abs(band_means - 1)) < 0.10, (component, band_means)


# ---------------------------------------------------------------------------- samples: seeds, independence

def test_same_seed_same_arrays_and_different_seeds_differ():
    a = sample_irregularity(42, 500.0)
    b = sample_irregularity(42, 500.0)
    c = sample_irregularity(43, 500.0)
    for name in FIELDS.values():
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert np.max(np.abs(getattr(a, name) - getattr(c, name))) > 0.1 * a.rms()[name]
    assert a.seed == 42 and a.spectrum == "german_low" and a.step_m == STEP


def test_shorter_track_is_a_prefix_of_a_longer_one_with_the_same_terms():
    """Same seed, same N (both lengths need the same number of terms) → same track where they overlap."""
    assert effective_n_terms(800.0) == effective_n_terms(2000.0) == 2048
    short, long_ = sample_irregularity(5, 800.0), sample_irregularity(5, 2000.0)
    n = len(short.s_m)
    np.testing.assert_array_equal(short.s_m, long_.s_m[:n])
    np.testing.assert_allclose(short.vertical_left_m, long_.vertical_left_m[:n], rtol=0, atol=1e-15)


def test_series_evaluation_equals_direct_cosine_sum():
    """Reference: the §5.3 sum written out with np.cos, with the documented phase spawning."""
    n_terms, lo, hi = 300, 1.0, 120.0
    sample = sample_irregularity(11, 150.0, "german_high", n_terms=n_terms)
    d_omega = (2 * math.pi / lo - 2 * math.pi / hi) / n_terms
    omega = 2 * math.pi / hi + (np.arange(1, n_terms + 1) - 0.5) * d_omega
    children = np.random.SeedSequence(11).spawn(4)
    for child, component in zip(children, COMPONENTS):
        phase = np.random.default_rng(child).uniform(0, 2 * math.pi, n_terms)
        amp = np.sqrt(2 * psd(component, omega, "german_high") * d_omega)
        direct = np.cos(np.outer(sample.s_m, omega) + phase) @ amp
        got = getattr(sample, FIELDS[component])
        np.testing.assert_allclose(got, direct, rtol=0, atol=1e-12 * np.max(np.abs(direct)))


def test_components_are_uncorrelated():
    """Reference: for independent phase sets over one series period the correlation of components
    i, j is Σ_k a_ik a_jk cos(Δφ_k)/2 / (σ_i σ_j): mean 0, σ_ρ = sqrt(Σ a_i² a_j² / 2) / sqrt(Σ a_i² Σ a_j²),
    computed here from the spectrum. German vertical and alignment share one spectral shape, so
    shared phases would give ρ = 1 exactly. Checks over 24 seeds: every |ρ| < 5 σ_ρ, the mean
    within 4 σ_ρ/√24, and σ_ρ itself small (< 0.2)."""
    spectrum, length, n_terms = "german_low", full_period_length("german_low"), 2048
    d_omega = (2 * math.pi - 2 * math.pi / 120) / n_terms
    omega = 2 * math.pi / 120 + (np.arange(1, n_terms + 1) - 0.5) * d_omega
    a2 = np.stack([2 * psd(c, omega, spectrum) * d_omega for c in COMPONENTS])
    rhos = np.array([np.corrcoef(components_of(sample_irregularity(seed, length, spectrum)))
                     for seed in range(24)])
    for i in range(4):
        for j in range(i + 1, 4):
            sigma_rho = math.sqrt(np.sum(a2[i] * a2[j]) / 2) / math.sqrt(np.sum(a2[i]) * np.sum(a2[j]))
            assert sigma_rho < 0.2
            assert np.max(np.abs(rhos[:, i, j])) < 5 * sigma_rho, (COMPONENTS[i], COMPONENTS[j])
            assert abs(np.mean(rhos[:, i, j])) < 4 * sigma_rho / math.sqrt(24), (COMPONENTS[i], COMPONENTS[j])


# ---------------------------------------------------------------------------- rails and API

@pytest.mark.parametrize("spectrum", list(BANDS))
def test_left_right_construction_identities(spectrum):
    """Reference: docs/physics.md §5.3 / module docstring, z_L,R = z_v ± bθ, y_L,R = y_a ± g/2 (exact)."""
    s = sample_irregularity(3, 300.0, spectrum)
    b = 0.75
    assert HALF_RAIL_SPACING_M == b
    np.testing.assert_array_equal(s.vertical_left_m, s.vertical_profile_m + b * s.cross_level_rad)
    np.testing.assert_array_equal(s.vertical_right_m, s.vertical_profile_m - b * s.cross_level_rad)
    np.testing.assert_array_equal(s.lateral_left_m, s.alignment_m + 0.5 * s.gauge_m)
    np.testing.assert_array_equal(s.lateral_right_m, s.alignment_m - 0.5 * s.gauge_m)
    # and back: Δh = 2bθ, gauge = y_L − y_R (to round-off)
    np.testing.assert_allclose(s.vertical_left_m - s.vertical_right_m, 2 * b * s.cross_level_rad, rtol=0, atol=1e-17)
    np.testing.assert_allclose(s.lateral_left_m - s.lateral_right_m, s.gauge_m, rtol=0, atol=1e-17)


def test_grid_and_kernel_arrays():
    s = sample_irregularity(1, 100.1, step_m=0.2)
    assert isinstance(s, IrregularitySample)
    assert s.s_m[0] == 0.0 and s.s_m[-1] >= 100.1 and s.s_m[-1] - 100.1 < 0.2
    np.testing.assert_allclose(np.diff(s.s_m), 0.2, rtol=1e-12)
    exact = sample_irregularity(1, 100.0)
    assert len(exact.s_m) == 401 and exact.s_m[-1] == 100.0
    arr = irregularity_arrays(s)
    assert arr.shape == (4, len(s.s_m)) and arr.dtype == np.float64 and arr.flags.c_contiguous
    for row, name in zip(arr, ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")):
        np.testing.assert_array_equal(row, getattr(s, name))
    with pytest.raises(ValueError):
        s.vertical_left_m[0] = 1.0                                  # frozen sample, read-only arrays
    assert set(s.rms()) >= {"vertical_profile_m", "alignment_m", "cross_level_rad", "gauge_m",
                            "vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m"}


def test_scale_multiplies_amplitudes():
    one, two, zero = (sample_irregularity(9, 200.0, scale=k) for k in (1.0, 2.0, 0.0))
    np.testing.assert_allclose(two.vertical_profile_m, 2 * one.vertical_profile_m, rtol=1e-14, atol=0)
    assert not np.any(zero.lateral_left_m)


def test_long_track_raises_the_number_of_terms():
    """2π/ΔΩ must exceed the track: 2048 terms give a 2065 m period for λ 1–120 m."""
    assert effective_n_terms(2000.0) == 2048
    n = effective_n_terms(2100.0)
    assert n % 512 == 0 and 2 * math.pi * n / (2 * math.pi - 2 * math.pi / 120) > 2100.0
    s = sample_irregularity(0, 2100.0)
    assert len(s.s_m) == 8401
    with pytest.raises(UserInputError, match="series terms"):
        sample_irregularity(0, 1.0e6)


@pytest.mark.parametrize("kwargs", [
    dict(seed=1, length_m=-1.0),
    dict(seed=1, length_m=100.0, spectrum="german_medium"),
    dict(seed=1, length_m=100.0, wavelength_min_m=120.0, wavelength_max_m=120.0),
    dict(seed=1, length_m=100.0, wavelength_min_m=150.0),
    dict(seed=1, length_m=100.0, step_m=0.0),
    dict(seed=1, length_m=100.0, step_m=-0.25),
    dict(seed=1, length_m=100.0, step_m=0.6),                       # coarser than λ_min/2: aliasing
    dict(seed=1.5, length_m=100.0),
    dict(seed="1", length_m=100.0),
    dict(seed=True, length_m=100.0),
    dict(seed=-3, length_m=100.0),
    dict(seed=1, length_m=float("nan")),
    dict(seed=1, length_m=100.0, n_terms=0),
    dict(seed=1, length_m=100.0, scale=-1.0),
])
def test_bad_input_raises_user_input_error(kwargs):
    with pytest.raises(UserInputError) as info:
        sample_irregularity(**kwargs)
    assert "\n" not in str(info.value)
