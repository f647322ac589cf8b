"""Processing of acceleration histories: baseline correction, filtering, scaling, resampling, measures.

Pure functions over NumPy arrays (SI: acceleration m/s², time step s); none of them changes its
input. Scaling functions return ``(scaled_acc, factor)`` so the factor can be stored in a case table.
"""

from __future__ import annotations

import numpy as np

from fragility.errors import UserInputError
from fragility.units import G_MPS2


def baseline_correct(acc, dt, order: int = 1) -> np.ndarray:
    """Remove the least-squares polynomial of degree ``order`` in time from the acceleration.

    The classical baseline correction of strong-motion records (e.g. Boore & Bommer 2005,
    Soil Dyn. Earthq. Eng. 25:93–115, §4): an offset (order 0) or trend in the acceleration
    integrates to a spurious parabolic drift in displacement. Time is mapped to [−1, 1] before
    the fit for conditioning.
    """
    acc = np.asarray(acc, dtype=float)
    if order < 0:
        raise ValueError("order must be >= 0")
    x = np.linspace(-1.0, 1.0, acc.size)
    coef = np.polynomial.legendre.legfit(x, acc, order)
    return acc - np.polynomial.legendre.legval(x, coef)


def bandpass(acc, dt, f_low_hz: float | None = 0.1, f_high_hz: float | None = 25.0, order: int = 4) -> np.ndarray:
    """Zero-phase (forward–backward) Butterworth band-pass; ``None`` drops that corner.

    Acausal Butterworth filtering as used in strong-motion processing (Boore & Akkar 2003;
    Boore & Bommer 2005 §5): forward and backward passes give no phase shift and an effective
    order of 2·order. Implemented with second-order sections (scipy.signal.sosfiltfilt).
    """
    from scipy.signal import butter, sosfiltfilt

    acc = np.asarray(acc, dtype=float)
    nyquist = 0.5 / dt
    if f_high_hz is not None and not 0.0 < f_high_hz < nyquist:
        raise UserInputError(f"high corner {f_high_hz} Hz must lie below the Nyquist frequency {nyquist:g} Hz")
    if f_low_hz is not None and not 0.0 < f_low_hz < (f_high_hz or nyquist):
        raise UserInputError(f"low corner {f_low_hz} Hz must be positive and below the high corner")
    if f_low_hz is None and f_high_hz is None:
        return acc.copy()
    if f_low_hz is None:
        sos = butter(order, f_high_hz, btype="lowpass", fs=1.0 / dt, output="sos")
    elif f_high_hz is None:
        sos = butter(order, f_low_hz, btype="highpass", fs=1.0 / dt, output="sos")
    else:
        sos = butter(order, [f_low_hz, f_high_hz], btype="bandpass", fs=1.0 / dt, output="sos")
    return sosfiltfilt(sos, acc)


def calc_pga(acc) -> float:
    """Peak ground acceleration max |a| (same units as ``acc``)."""
    return float(np.max(np.abs(np.asarray(acc, dtype=float))))


def calc_velocity(acc, dt) -> np.ndarray:
    """Ground velocity by trapezoidal integration from rest (exact for piecewise-linear acc)."""
    acc = np.asarray(acc, dtype=float)
    return np.concatenate(([0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * dt)))


def calc_pgv(acc, dt) -> float:
    """Peak ground velocity max |v| (m/s for acc in m/s²)."""
    return float(np.max(np.abs(calc_velocity(acc, dt))))


def calc_arias_intensity(acc, dt, g: float = G_MPS2) -> float:
    """Arias intensity I_A = π/(2g) ∫ a² dt (Arias 1970), m/s for acc in m/s²."""
    acc = np.asarray(acc, dtype=float)
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # NumPy < 2 has only trapz
    return float(np.pi / (2.0 * g) * trapezoid(acc * acc, dx=dt))


def scale_to_pga(acc, target_pga) -> tuple[np.ndarray, float]:
    """Scale ``acc`` so that max |a| equals ``target_pga`` (same units); returns (scaled, factor)."""
    acc = np.asarray(acc, dtype=float)
    if not target_pga > 0:
        raise UserInputError(f"target PGA must be positive, got {target_pga}")
    pga = calc_pga(acc)
    if pga == 0.0:
        raise UserInputError("cannot scale an all-zero record")
    factor = float(target_pga) / pga
    return acc * factor, factor


def scale_to_sa(acc, dt, period, target_sa, damping: float = 0.05) -> tuple[np.ndarray, float]:
    """Scale ``acc`` so that its pseudo-spectral acceleration Sa(T, ζ) equals ``target_sa``.

    Linear SDOF response is proportional to the excitation, so one factor target/Sa does it
    (the usual Sa(T1) scaling for fragility analysis, e.g. Shome et al. 1998).
    """
    from fragility.records.spectra import calc_psa

    acc = np.asarray(acc, dtype=float)
    if not target_sa > 0:
        raise UserInputError(f"target Sa must be positive, got {target_sa}")
    sa = calc_psa(acc, dt, period, damping)
    if sa == 0.0:
        raise UserInputError("cannot scale a record with zero spectral acceleration")
    factor = float(target_sa) / sa
    return acc * factor, factor


def resample(acc, dt, new_dt, anti_alias: bool = True) -> np.ndarray:
    """Resample to step ``new_dt`` over the same duration, by linear interpolation.

    Linear interpolation is the piecewise-linear reading of the samples that the response
    spectrum (Nigam & Jennings 1969) and the trapezoidal velocity assume, so refining to a
    simulator step (e.g. 1e-4 s) changes neither. When coarsening (new_dt > dt) the record is
    first low-passed at 0.8 × the new Nyquist frequency (zero-phase Butterworth) against aliasing.
    Returns samples at t = 0, new_dt, 2·new_dt, … ≤ (npts − 1)·dt.
    """
    acc = np.asarray(acc, dtype=float)
    if not new_dt > 0:
        raise UserInputError(f"time step must be positive, got {new_dt}")
    duration = (acc.size - 1) * dt
    n_new = int(np.floor(duration / new_dt * (1.0 + 1e-12))) + 1
    if new_dt > dt and anti_alias:
        acc = bandpass(acc, dt, f_low_hz=None, f_high_hz=0.8 * 0.5 / new_dt)
    t_new = np.arange(n_new) * new_dt
    return np.interp(t_new, np.arange(acc.size) * dt, acc)
