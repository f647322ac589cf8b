"""Track irregularity samples from a seed: spectra and the spectral representation (docs/physics.md §5).

Four components of random track geometry along the track coordinate s (m):

* vertical profile z_v (m), alignment y_a (m), cross-level angle θ (rad), gauge deviation g (m).

Spectra (tables in ``fragility/data/irregularity_spectra.json``, each with its source), all
one-sided in angular wavenumber Ω (rad/m), SI: S in m²/(rad/m), cross-level in rad²/(rad/m):

* ``german_low``, ``german_high`` — German high-speed spectra, low / high interference
  (docs/physics.md §5.1). The cross-level PSD is for the angle θ (it carries A_v / b²).
* ``chinese_ballastless`` — TB/T 3352-2014 ballastless-track spectrum (docs/physics.md §5.2), a
  piecewise power law S_f(f) = A/fⁿ in f (1/m) and mm²/(1/m), converted once on evaluation:
  S_Ω(Ω) = S_f(Ω/2π) / (2π) · 10⁻⁶. Its cross-level table is a **height difference** Δh (mm), not
  an angle; it is mapped to the angle by θ = Δh / (2b), i.e. S_θ = S_Δh / (2b)², so that every
  spectrum yields the same θ component. The table is stated for f = 0.005–0.5 1/m (λ = 2–200 m);
  outside that range the end segments are extended (the default band 1–120 m reaches λ = 1 m,
  where all four components fall off as f^-2.1 … f^-4.6 and add little variance; pass
  ``wavelength_min_m=2, wavelength_max_m=200`` to stay inside the table).

Samples (docs/physics.md §5.3; Shinozuka & Deodatis 1991, Appl. Mech. Rev. 44(4), Eq. (45)):

    x(s) = Σ_{k=1..N} sqrt(2 S(Ω_k) ΔΩ) cos(Ω_k s + φ_k),  Ω_k = Ω_min + (k − ½)ΔΩ,
    ΔΩ = (Ω_max − Ω_min)/N,  φ_k ~ U(0, 2π),

with Ω_min = 2π/λ_max, Ω_max = 2π/λ_min, so that the variance of x is Σ S(Ω_k) ΔΩ ≈ ∫ S dΩ over
the band. The four phase sets are independent: ``SeedSequence(seed).spawn(4)`` in the order
vertical, alignment, cross-level, gauge. The series repeats its autocorrelation after the period
2π/ΔΩ; when that is not longer than the track, N is raised to the next multiple of 512 that makes
it so (:func:`effective_n_terms`); the same seed then gives the same track for every length that
needs the same N (a shorter track is a prefix of a longer one).

Rails (track frame: Y to the left, Z up; b = 0.75 m half rail-centre distance):

    z_left = z_v + Δh/2, z_right = z_v − Δh/2,  Δh = 2 b θ;
    y_left = y_a + g/2,  y_right = y_a − g/2   (positive gauge deviation = wider gauge).

Pure NumPy: no Taichi, no files written.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from fragility.errors import UserInputError

#: spectrum names accepted by :func:`sample_irregularity` and the ``psd_*`` functions
SPECTRA = ("german_low", "german_high", "chinese_ballastless")
#: the four irregularity components, in the order their phase sets are spawned
COMPONENTS = ("vertical_profile", "alignment", "cross_level", "gauge")
#: N is raised in steps of this many terms when the series period would not exceed the track
N_TERMS_STEP = 512
#: refuse a track so long that the series would need more terms than this
N_TERMS_MAX = 2 ** 16
_TWO_PI = 2.0 * math.pi
_MM2_TO_M2 = 1.0e-6


@lru_cache(maxsize=None)
def _data() -> dict:
    text = (resources.files("fragility") / "data" / "irregularity_spectra.json").read_text(encoding="utf-8")
    return json.loads(text)


#: half rail-centre distance b (m), docs/physics.md §5.1; Δh = 2 b θ
HALF_RAIL_SPACING_M = float(_data()["half_rail_spacing_m"]["value"])


def spectrum_table(spectrum: str) -> dict:
    """The table of one spectrum as stored in the data file (parameters, units, source)."""
    table = _data()["spectra"]
    if not isinstance(spectrum, str) or spectrum not in table:
        raise UserInputError(f"unknown irregularity spectrum {spectrum!r} (one of: {', '.join(SPECTRA)})")
    return table[spectrum]


# --------------------------------------------------------------------------------------------
# spectra: S(Ω), one-sided, SI
# --------------------------------------------------------------------------------------------

def _omega_array(omega) -> np.ndarray:
    omega = np.asarray(omega, dtype=float)
    if np.any(omega < 0.0):
        raise UserInputError("angular wavenumber omega must be >= 0 rad/m (the spectra are one-sided)")
    return omega


def _german(component: str, omega: np.ndarray, p: dict) -> np.ndarray:
    # docs/physics.md §5.1 (German high-speed spectra)
    oc2, or2, os2 = p["omega_c_rad_per_m"] ** 2, p["omega_r_rad_per_m"] ** 2, p["omega_s_rad_per_m"] ** 2
    o2 = omega ** 2
    base = oc2 / ((o2 + or2) * (o2 + oc2))
    if component == "vertical_profile":
        return p["A_v"] * base                                      # S_v = A_v Ωc² / [(Ω²+Ωr²)(Ω²+Ωc²)]
    if component == "alignment":
        return p["A_a"] * base                                      # S_a = A_a Ωc² / [(Ω²+Ωr²)(Ω²+Ωc²)]
    if component == "cross_level":
        b = HALF_RAIL_SPACING_M
        return (p["A_v"] / b ** 2) * base * o2 / (o2 + os2)         # S_c = (A_v/b²) Ωc² Ω² / [(…)(…)(Ω²+Ωs²)]
    return p["A_g"] * base * o2 / (o2 + os2)                        # S_g = A_g Ωc² Ω² / [(…)(…)(Ω²+Ωs²)]


def _power_law(component: str, omega: np.ndarray, p: dict) -> np.ndarray:
    # docs/physics.md §5.2 (TB/T 3352-2014): S_f = A_i / f^n_i on segment i, f = Ω/2π
    seg = p["components"][component]
    f = omega / _TWO_PI
    i_seg = np.searchsorted(np.asarray(seg["breakpoints_per_m"], dtype=float), f, side="right")
    a = np.asarray(seg["A"], dtype=float)[i_seg]
    n = np.asarray(seg["n"], dtype=float)[i_seg]
    with np.errstate(divide="ignore"):
        s_f_mm2 = a / f ** n                                        # mm²/(1/m)
    s_omega = s_f_mm2 / _TWO_PI * _MM2_TO_M2                        # S_Ω = S_f/(2π), mm² → m²
    if component == "cross_level":                                  # table is Δh; θ = Δh/(2b)
        s_omega = s_omega / (2.0 * HALF_RAIL_SPACING_M) ** 2
    return s_omega


def psd(component: str, omega, spectrum: str = "german_low") -> np.ndarray:
    """One-sided PSD of ``component`` at angular wavenumbers ``omega`` (rad/m), SI.

    m²/(rad/m) for vertical_profile, alignment and gauge; rad²/(rad/m) for the cross-level angle.
    """
    if component not in COMPONENTS:
        raise UserInputError(f"unknown irregularity component {component!r} (one of: {', '.join(COMPONENTS)})")
    p = spectrum_table(spectrum)
    omega = _omega_array(omega)
    if p["form"] == "german":
        return _german(component, omega, p)
    return _power_law(component, omega, p)


def psd_vertical_profile(omega, spectrum: str = "german_low") -> np.ndarray:
    """S_v(Ω), m²/(rad/m): vertical profile (docs/physics.md §5.1 / §5.2 高低)."""
    return psd("vertical_profile", omega, spectrum)


def psd_alignment(omega, spectrum: str = "german_low") -> np.ndarray:
    """S_a(Ω), m²/(rad/m): alignment (docs/physics.md §5.1 / §5.2 轨向)."""
    return psd("alignment", omega, spectrum)


def psd_cross_level(omega, spectrum: str = "german_low") -> np.ndarray:
    """S_θ(Ω), rad²/(rad/m): cross-level angle (docs/physics.md §5.1; §5.2 水平 mapped by θ = Δh/(2b))."""
    return psd("cross_level", omega, spectrum)


def psd_gauge(omega, spectrum: str = "german_low") -> np.ndarray:
    """S_g(Ω), m²/(rad/m): gauge deviation (docs/physics.md §5.1 / §5.2 轨距)."""
    return psd("gauge", omega, spectrum)


# --------------------------------------------------------------------------------------------
# samples
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class IrregularitySample:
    """One realisation of the four irregularity components on a uniform grid, and the rails.

    All arrays have shape (n,) with n = len(s_m), float64, read-only. SI units.
    """

    seed: int
    spectrum: str            # "german_low" | "german_high" | "chinese_ballastless"
    step_m: float
    s_m: np.ndarray          # positions along the track, 0 .. length (last point >= length)
    vertical_profile_m: np.ndarray
    alignment_m: np.ndarray
    cross_level_rad: np.ndarray
    gauge_m: np.ndarray
    # derived rail irregularities (SI, track frame: Y to the left, Z up):
    #   vertical: z_left = z_v + Δh/2, z_right = z_v − Δh/2, Δh = 2 b θ (b = 0.75 m)
    #   lateral:  y_left = y_a + g/2,  y_right = y_a − g/2   (positive gauge deviation = wider gauge)
    vertical_left_m: np.ndarray
    vertical_right_m: np.ndarray
    lateral_left_m: np.ndarray
    lateral_right_m: np.ndarray

    def rms(self) -> dict:
        """Root mean square (about zero) of every component and rail, keyed by field name."""
        names = ("vertical_profile_m", "alignment_m", "cross_level_rad", "gauge_m",
                 "vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
        return {name: float(np.sqrt(np.mean(np.square(getattr(self, name))))) for name in names}


def effective_n_terms(length_m: float, wavelength_min_m: float = 1.0, wavelength_max_m: float = 120.0,
                      n_terms: int = 2048) -> int:
    """Number of terms actually used: ``n_terms``, or the next multiple of :data:`N_TERMS_STEP`
    whose series period 2π/ΔΩ = 2π N / (Ω_max − Ω_min) is longer than ``length_m``."""
    band = _TWO_PI / wavelength_min_m - _TWO_PI / wavelength_max_m
    needed = math.floor(length_m * band / _TWO_PI) + 1             # smallest N with 2πN/band > length
    n = n_terms if n_terms >= needed else N_TERMS_STEP * math.ceil(needed / N_TERMS_STEP)
    if n > N_TERMS_MAX:
        raise UserInputError(f"a {length_m:g} m track needs more than {N_TERMS_MAX} series terms for the "
                             f"irregularity period to exceed it; shorten the track or narrow the wavelength band")
    return n


def _check_inputs(seed, length_m, spectrum, step_m, wavelength_min_m, wavelength_max_m, n_terms, scale) -> None:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise UserInputError(f"irregularity seed must be a non-negative integer, got {seed!r}")
    if isinstance(n_terms, bool) or not isinstance(n_terms, numbers.Integral) or n_terms < 1:
        raise UserInputError(f"n_terms must be a positive integer, got {n_terms!r}")
    spectrum_table(spectrum)
    for name, value in (("length_m", length_m), ("step_m", step_m), ("wavelength_min_m", wavelength_min_m),
                        ("wavelength_max_m", wavelength_max_m), ("scale", scale)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
            raise UserInputError(f"{name} must be a finite number, got {value!r}")
    if length_m < 0:
        raise UserInputError(f"length_m must be >= 0, got {length_m!r}")
    if step_m <= 0:
        raise UserInputError(f"step_m must be > 0, got {step_m!r}")
    if scale < 0:
        raise UserInputError(f"scale must be >= 0, got {scale!r}")
    if not 0 < wavelength_min_m < wavelength_max_m:
        raise UserInputError(f"need 0 < wavelength_min_m < wavelength_max_m, got "
                             f"{wavelength_min_m!r} and {wavelength_max_m!r}")
    if step_m > wavelength_min_m / 2:
        raise UserInputError(f"step_m={step_m!r} is coarser than half the shortest wavelength "
                             f"({wavelength_min_m!r} m): the samples would alias; use step_m <= {wavelength_min_m / 2:g}")


def _cis(x: np.ndarray) -> np.ndarray:
    """e^{ix} from the real cos and sin (several times faster than the complex exp)."""
    out = np.empty(x.shape, dtype=complex)
    np.cos(x, out=out.real)
    np.sin(x, out=out.imag)
    return out


def _sum_cosines(amplitude: np.ndarray, phase: np.ndarray, omega: np.ndarray, step_m: float, n: int) -> np.ndarray:
    """x[c, j] = Σ_k amplitude[c, k] cos(omega[k] j step_m + phase[c, k]) for j = 0 .. n−1, exactly.

    Blocked complex matrix product: with j = q B + m,
    x = Re Σ_k [a_k e^{i(Ω_k qBh + φ_k)}] · e^{iΩ_k m h}, i.e. (rows: component × block q) @ (N × B).
    Every phase is taken directly (no recurrences), so round-off does not grow along the track.
    """
    n_comp, n_k = amplitude.shape
    block = int(min(128, max(16, 2 ** 21 // n_k), max(n, 1)))       # B points per block (E ≤ 32 MiB)
    n_blocks = -(-n // block)
    within = _cis(np.outer(omega, np.arange(block) * step_m))       # (N, B): e^{iΩ_k m h}
    weight = amplitude * _cis(phase)                                # (C, N): a_k e^{iφ_k}
    out = np.empty((n_comp, n_blocks * block))
    blocks_per_chunk = max(1, 2 ** 21 // (n_k * n_comp))            # coefficient matrix ≤ 32 MiB
    for q0 in range(0, n_blocks, blocks_per_chunk):
        q = np.arange(q0, min(n_blocks, q0 + blocks_per_chunk))
        start = _cis(np.outer(q * (block * step_m), omega))         # (Q, N): e^{iΩ_k s_q}
        coeff = (weight[:, None, :] * start[None, :, :]).reshape(n_comp * len(q), n_k)
        x = (coeff @ within).real.reshape(n_comp, len(q) * block)
        out[:, q0 * block:(q[-1] + 1) * block] = x
    return out[:, :n]


def sample_irregularity(seed: int, length_m: float, spectrum: str = "german_low", step_m: float = 0.25,
                        wavelength_min_m: float = 1.0, wavelength_max_m: float = 120.0,
                        n_terms: int = 2048, scale: float = 1.0) -> IrregularitySample:
    """A realisation of the track irregularities of ``spectrum`` from ``seed`` (module docstring).

    The grid is s = 0, step_m, … up to the first point at or beyond ``length_m``. ``scale``
    multiplies every amplitude (the PSD by scale²); 0 gives a perfect track. Raises
    :class:`~fragility.errors.UserInputError` on bad arguments.
    """
    _check_inputs(seed, length_m, spectrum, step_m, wavelength_min_m, wavelength_max_m, n_terms, scale)
    seed, length_m, step_m, scale = int(seed), float(length_m), float(step_m), float(scale)
    n_points = max(1, math.ceil(length_m / step_m - 1e-9)) + 1 if length_m > 0 else 1
    s_m = np.arange(n_points) * step_m
    n_k = effective_n_terms(float(s_m[-1]), wavelength_min_m, wavelength_max_m, int(n_terms))

    omega_min, omega_max = _TWO_PI / wavelength_max_m, _TWO_PI / wavelength_min_m
    d_omega = (omega_max - omega_min) / n_k
    omega = omega_min + (np.arange(1, n_k + 1) - 0.5) * d_omega     # Ω_k = Ω_min + (k − ½)ΔΩ
    amplitude = np.stack([scale * np.sqrt(2.0 * psd(c, omega, spectrum) * d_omega)  # sqrt(2 S(Ω_k) ΔΩ)
                          for c in COMPONENTS])
    phase = np.stack([np.random.default_rng(child).uniform(0.0, _TWO_PI, n_k)       # φ_k ~ U(0, 2π)
                      for child in np.random.SeedSequence(seed).spawn(len(COMPONENTS))])
    z_v, y_a, theta, gauge = _sum_cosines(amplitude, phase, omega, step_m, n_points)

    half_dh = HALF_RAIL_SPACING_M * theta                           # Δh/2 = b θ
    half_g = 0.5 * gauge
    arrays = dict(s_m=s_m, vertical_profile_m=z_v, alignment_m=y_a, cross_level_rad=theta, gauge_m=gauge,
                  vertical_left_m=z_v + half_dh, vertical_right_m=z_v - half_dh,
                  lateral_left_m=y_a + half_g, lateral_right_m=y_a - half_g)
    for a in arrays.values():
        a.flags.writeable = False
    return IrregularitySample(seed=seed, spectrum=spectrum, step_m=step_m, **arrays)


def irregularity_arrays(sample: IrregularitySample) -> np.ndarray:
    """(4, n) float64 array [vertical_left, vertical_right, lateral_left, lateral_right] for the kernels."""
    return np.ascontiguousarray(np.stack([sample.vertical_left_m, sample.vertical_right_m,
                                          sample.lateral_left_m, sample.lateral_right_m]), dtype=np.float64)
