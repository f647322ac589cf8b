"""Synthetic ground motions: Clough–Penzien filtered white noise and design-spectrum-compatible records.

Stationary part by the spectral representation method (Shinozuka & Deodatis 1991, Appl. Mech.
Rev. 44(4):191–204, Eq. (45) with one-sided spectra; docs/physics.md §12.2):

    a(t) = Σ_k sqrt(2 G(ω_k) Δω) cos(ω_k t + φ_k),   φ_k ~ U[0, 2π),

with G the one-sided power spectral density in (m/s²)²/(rad/s), so that σ_a² = ∫₀^∞ G dω.
The sum is evaluated by one inverse FFT (ω_k = kΔω on an FFT grid at least twice the record
length, so the periodicity of the sum does not show). Non-stationarity by a deterministic time
envelope (Jennings, Housner & Tsai 1968; Amin & Ang 1968). All randomness comes from one
``numpy.random.Generator`` (or an int seed): the same seed gives the same record.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

import numpy as np

from fragility.errors import UserInputError
from fragility.records.record import Record
from fragility.units import G_MPS2


@lru_cache(maxsize=None)
def _site_table() -> dict:
    text = resources.files("fragility.records").joinpath("data/clough_penzien_sites.json").read_text(encoding="utf-8")
    return json.loads(text)["sites"]


def site_names() -> list[str]:
    """Site classes with Clough–Penzien parameters: firm/medium/soft (Der Kiureghian &
    Neuenhofer 1992) and the Chinese site classes I–IV."""
    return list(_site_table())


def site_parameters(site) -> dict:
    """ω_g, ζ_g, ω_f, ζ_f (rad/s, –) of a site class, from ``data/clough_penzien_sites.json``."""
    table = _site_table()
    key = str(site).strip()
    for candidate in (key, key.lower(), key.upper(), {"1": "I", "2": "II", "3": "III", "4": "IV"}.get(key, key)):
        if candidate in table:
            entry = table[candidate]
            return {k: float(entry[k]) for k in ("omega_g", "zeta_g", "omega_f", "zeta_f")}
    raise UserInputError(f"unknown site class {site!r} for Clough-Penzien parameters "
                         f"(one of: {', '.join(table)})")


def clough_penzien_psd(omega, omega_g, zeta_g, omega_f, zeta_f, g0: float = 1.0) -> np.ndarray:
    """One-sided Clough–Penzien PSD G(ω) (units of g0) at circular frequencies ``omega`` (rad/s).

    Kanai–Tajimi soil filter times the Clough–Penzien high-pass (Clough & Penzien,
    *Dynamics of Structures*, 1975, §21; docs/physics.md §12.1):
    G = g0 · [1 + 4ζ_g²r_g²] / [(1 − r_g²)² + 4ζ_g²r_g²] · r_f⁴ / [(1 − r_f²)² + 4ζ_f²r_f²],
    r_g = ω/ω_g, r_f = ω/ω_f.
    """
    omega = np.asarray(omega, dtype=float)
    rg2 = (omega / omega_g) ** 2
    rf2 = (omega / omega_f) ** 2
    kanai_tajimi = (1.0 + 4.0 * zeta_g ** 2 * rg2) / ((1.0 - rg2) ** 2 + 4.0 * zeta_g ** 2 * rg2)
    high_pass = rf2 ** 2 / ((1.0 - rf2) ** 2 + 4.0 * zeta_f ** 2 * rf2)
    return g0 * kanai_tajimi * high_pass


def jennings_envelope(t, t1: float, t2: float, c: float) -> np.ndarray:
    """Jennings et al. (1968) / Amin–Ang (1968) envelope: (t/t1)² rising, 1 strong phase, e^{−c(t−t2)} decay."""
    t = np.asarray(t, dtype=float)
    rise = np.clip(t / t1, 0.0, 1.0) ** 2 if t1 > 0 else np.ones_like(t)
    decay = np.exp(-c * np.clip(t - t2, 0.0, None))
    return rise * decay


def default_envelope(duration_s: float) -> tuple[float, float, float]:
    """(t1, t2, c) scaled to the duration: rise over 7.5 %, strong phase to 50 %, 5 % left at the end.

    For 20 s this is t1 = 1.5 s, t2 = 10 s, c = 0.30 1/s, inside the typical ranges of
    docs/physics.md §12.2 (t1 1–2 s, t2 6–15 s, c 0.1–0.5 1/s).
    """
    return 0.075 * duration_s, 0.5 * duration_s, np.log(20.0) / (0.5 * duration_s)


def _rng(seed) -> np.random.Generator:
    return seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)


def spectral_representation(npts: int, dt_s: float, psd, seed=None) -> np.ndarray:
    """A stationary Gaussian sample with one-sided PSD ``psd(omega)`` by the spectral representation.

    a(t_n) = Σ_k A_k cos(ω_k t_n + φ_k), A_k = sqrt(2 G(ω_k) Δω), ω_k = kΔω (k = 1 … M/2 − 1),
    Δω = 2π/(M dt) with M ≥ 2·npts a power of two; evaluated as Re(M · ifft(A e^{iφ})).
    """
    rng = _rng(seed)
    n_fft = 1 << int(np.ceil(np.log2(2 * npts)))
    d_omega = 2.0 * np.pi / (n_fft * dt_s)
    k = np.arange(1, n_fft // 2)
    amplitude = np.sqrt(2.0 * psd(k * d_omega) * d_omega)
    phase = rng.uniform(0.0, 2.0 * np.pi, size=k.size)
    spectrum = np.zeros(n_fft, dtype=complex)
    spectrum[k] = amplitude * np.exp(1j * phase)
    return (n_fft * np.fft.ifft(spectrum)).real[:npts]


def simulate_clough_penzien(duration_s: float, dt_s: float, site="medium", pga=None, g0: float = 1.0,
                            envelope="default", seed=None) -> np.ndarray:
    """One Clough–Penzien ground-acceleration sample (m/s² when ``pga``/``g0`` are SI).

    ``site`` names a parameter set (:func:`site_names`). ``envelope`` is ``"default"``
    (:func:`default_envelope`), a (t1, t2, c) tuple or ``None`` for the stationary process.
    With ``pga`` the sample is scaled to exactly that peak (the usual calibration by simulation,
    docs/physics.md §12.1), otherwise its PSD level is ``g0`` (m/s²)²/(rad/s).
    """
    if not (duration_s > 0 and dt_s > 0):
        raise UserInputError("duration and time step must be positive")
    p = site_parameters(site)
    npts = int(round(duration_s / dt_s)) + 1
    acc = spectral_representation(npts, dt_s, lambda w: clough_penzien_psd(w, g0=g0, **p), seed)
    if envelope is not None:
        t1, t2, c = default_envelope(duration_s) if isinstance(envelope, str) else envelope
        acc = acc * jennings_envelope(np.arange(npts) * dt_s, t1, t2, c)
    if pga is not None:
        acc = acc * (float(pga) / np.max(np.abs(acc)))
    return acc


def clough_penzien_record(duration_s: float = 20.0, dt_s: float = 0.01, site="medium", pga_g: float = 0.1,
                          envelope="default", seed=None) -> Record:
    """:func:`simulate_clough_penzien` wrapped as a Record (PGA given in g)."""
    acc = simulate_clough_penzien(duration_s, dt_s, site, pga=pga_g * G_MPS2, envelope=envelope, seed=seed)
    return Record(name=f"cp_{site}_seed{seed}", dt_s=dt_s, acc_mps2=acc, units="g",
                  source=f"synthetic: Clough-Penzien site {site}, seed {seed}",
                  metadata={"site": str(site), "seed": str(seed), "pga_g": f"{pga_g:g}"})


def match_spectrum(acc, dt_s, periods, target_psa, damping: float = 0.05, n_iter: int = 40,
                   band=None):
    """Iteratively scale Fourier amplitudes by target/computed PSA; return the best iterate.

    The classical frequency-domain adjustment (Gasparini & Vanmarcke 1976, SIMQKE; Preumont
    1984): at every iteration the Fourier amplitude at f = 1/T is multiplied by
    Sa_target(T)/Sa(T) (interpolated in log f between the control periods, held constant beyond
    them), phases kept. The error max |Sa/Sa_target − 1| over ``band`` (T_min, T_max; default all
    control periods) does not fall monotonically, so the best iterate is kept.
    Returns (acc, max_rel_error, iteration_of_best).
    """
    from fragility.records.spectra import calc_response_spectrum

    acc = np.asarray(acc, dtype=float).copy()
    periods = np.asarray(periods, dtype=float)
    target_psa = np.asarray(target_psa, dtype=float)
    order = np.argsort(1.0 / periods)
    log_f_ctrl = np.log(1.0 / periods[order])
    in_band = np.ones(periods.size, bool) if band is None else (periods >= band[0]) & (periods <= band[1])
    f = np.fft.rfftfreq(acc.size, dt_s)
    log_f = np.log(np.maximum(f, f[1]))
    best = (np.inf, acc, 0)
    for i_iter in range(n_iter + 1):
        ratio = target_psa / calc_response_spectrum(acc, dt_s, periods, damping).psa_mps2
        error = float(np.max(np.abs(ratio[in_band] - 1.0)))
        if error < best[0]:
            best = (error, acc, i_iter)
        if i_iter < n_iter:
            correction = np.interp(log_f, log_f_ctrl, ratio[order])
            acc = np.fft.irfft(np.fft.rfft(acc) * correction, acc.size)
    return best[1], best[0], best[2]


def spectrum_compatible_record(pga_g: float, site_class="II", zone: int = 1, duration_s: float = 20.0,
                               dt_s: float = 0.01, damping: float = 0.05, seed=None, band=(0.1, 3.0),
                               tol: float = 0.08, max_candidates: int = 10, n_iter: int = 40) -> Record:
    """A record whose 5 %-damped spectrum matches GB 50111-2006 for A_g = ``pga_g`` (g) over ``band``.

    Each candidate: a Clough–Penzien sample for the Chinese site class (docs/physics.md §12.1) under
    the default envelope, scaled to ``pga_g``, then :func:`match_spectrum` against
    Sa(T) = A_g β(T) at 120 control periods over 0.04–5 s. A candidate is accepted when its
    error on an independent, denser grid over ``band`` (240 periods) is at most ``tol``;
    otherwise the next candidate is drawn from the same Generator (the classical generate-and-
    check practice of SIMQKE), and after ``max_candidates`` the best is returned. The metadata
    reports the achieved error and the record's own PGA ends near, not exactly at, A_g (the
    code spectrum is matched, not the peak).
    """
    from fragility.records.design_spectrum import characteristic_period, design_spectrum, site_class_name
    from fragility.records.spectra import calc_response_spectrum

    site = site_class_name(site_class)
    tg = characteristic_period(site, zone)
    rng = _rng(seed)
    pga = pga_g * G_MPS2
    periods = np.geomspace(0.04, 5.0, 120)
    target = design_spectrum(periods, pga, site, zone)
    check_periods = np.geomspace(band[0], band[1], 240)
    check_target = design_spectrum(check_periods, pga, site, zone)
    best = None
    for i_candidate in range(max_candidates):
        acc0 = simulate_clough_penzien(duration_s, dt_s, site, pga=pga, seed=rng)
        acc, _, _ = match_spectrum(acc0, dt_s, periods, target, damping, n_iter, band=band)
        psa = calc_response_spectrum(acc, dt_s, check_periods, damping).psa_mps2
        error = float(np.max(np.abs(psa / check_target - 1.0)))
        if best is None or error < best[0]:
            best = (error, acc, i_candidate)
        if error <= tol:
            break
    error, acc, i_candidate = best
    return Record(name=f"gb50111_{site}_z{zone}_{pga_g:g}g_seed{seed}", dt_s=dt_s, acc_mps2=acc, units="g",
                  source=f"synthetic: GB 50111-2006 spectrum-compatible, site {site}, zone {zone}, seed {seed}",
                  metadata={"site_class": site, "zone": str(zone), "Tg_s": f"{tg:g}", "A_g": f"{pga_g:g} g",
                            "seed": str(seed), "band_s": f"{band[0]:g}-{band[1]:g}",
                            "match_max_error": f"{error:.4f}", "candidate": str(i_candidate)})
