"""Sine-wave track excitation of a few cycles (Nishimura et al. 2009; seed §5).

The seed excites the track laterally with "five-circle sine waves" of given frequency and
displacement amplitude (0.5 Hz / 320 mm, 0.8 Hz / 105 mm, 1.5 Hz / 100 mm). The simulator takes
ground *acceleration*, so the record is the second derivative of a displacement history.

A bare ``d(t) = A sin(ωt)`` starts with velocity ``Aω`` (up to 1 m/s here): fed as acceleration
``-ω² A sin(ωt)`` to a system at rest, it integrates to ``v = Aω(cos ωt − 1)`` and
``d = A(sin ωt − ωt)`` — the ground drifts by ``2πA`` per cycle. So the displacement is tapered:

    d(t) = A · w(t) · sin(ωt),   0 ≤ t ≤ T = n/f,

with ``w`` a Tukey (cosine-ramp) window that rises as ``sin²(π t / (2 T_r))`` over the first
``T_r`` (one period by default), stays 1, and falls the same way over the last ``T_r``.
Then d, ḋ and d̈ are all zero at both ends (no jolt at the start, no drift after the end), the
cycles away from the ramps reach exactly ±A, and the acceleration is the closed-form second
derivative (product rule), so double integration of the record gives d(t) back to
discretisation error. After T the ground is at rest (zeros), leaving time for free vibration.

Why a one-period ramp: the ramp adds ``2ω A w'`` and ``A w''`` to the acceleration. Over one
period the peak acceleration stays within 5 % of the nominal ω²A (0.322, 0.270, 0.905 g for the
three seed cases, docs/physics.md §10); a half-period ramp overshoots by 37 %, a quarter period by
200 %. Three of the five cycles reach the full amplitude.
"""

from __future__ import annotations

import numpy as np

from fragility.errors import UserInputError
from fragility.records.record import Record
from fragility.units import G_MPS2


def _window(t, duration_s: float, ramp_s: float):
    """Tukey window w and its first two time derivatives (w', w'') at times t."""
    w = np.where((t >= 0) & (t <= duration_s), 1.0, 0.0)
    dw = np.zeros_like(t)
    ddw = np.zeros_like(t)
    k = np.pi / (2.0 * ramp_s)
    for mask, s, sign in (((t >= 0) & (t < ramp_s), t, 1.0),
                          ((t > duration_s - ramp_s) & (t <= duration_s), duration_s - t, -1.0)):
        # w = sin²(k s), dw/ds = k sin(2ks), d²w/ds² = 2k² cos(2ks); ds/dt = sign
        w[mask] = np.sin(k * s[mask]) ** 2
        dw[mask] = sign * k * np.sin(2 * k * s[mask])
        ddw[mask] = 2 * k * k * np.cos(2 * k * s[mask])
    return w, dw, ddw


def _check(freq_hz: float, amplitude_m: float, cycles: float, ramp_cycles: float) -> None:
    if not (np.isfinite(freq_hz) and freq_hz > 0):
        raise UserInputError(f"sine excitation: frequency must be positive, got {freq_hz}")
    if not (np.isfinite(amplitude_m) and amplitude_m >= 0):
        raise UserInputError(f"sine excitation: amplitude must be zero or positive, got {amplitude_m}")
    if not (cycles > 0 and 0 < ramp_cycles <= cycles / 2):
        raise UserInputError(f"sine excitation: need cycles > 0 and 0 < ramp <= cycles/2 (got {cycles}, {ramp_cycles})")


def sine_displacement_m(t_s, freq_hz: float, amplitude_m: float, cycles: float = 5.0, ramp_cycles: float = 1.0):
    """Tapered sine displacement d(t) = A w(t) sin(2πft), m (module docstring)."""
    _check(freq_hz, amplitude_m, cycles, ramp_cycles)
    t = np.asarray(t_s, dtype=float)
    w, _, _ = _window(t, cycles / freq_hz, ramp_cycles / freq_hz)
    return amplitude_m * w * np.sin(2 * np.pi * freq_hz * t)


def sine_acceleration_mps2(t_s, freq_hz: float, amplitude_m: float, cycles: float = 5.0, ramp_cycles: float = 1.0):
    """d̈(t) = A [w'' sin ωt + 2ω w' cos ωt − ω² w sin ωt], m/s² (exact derivative of the displacement)."""
    _check(freq_hz, amplitude_m, cycles, ramp_cycles)
    t = np.asarray(t_s, dtype=float)
    om = 2 * np.pi * freq_hz
    w, dw, ddw = _window(t, cycles / freq_hz, ramp_cycles / freq_hz)
    s, c = np.sin(om * t), np.cos(om * t)
    return amplitude_m * (ddw * s + 2 * om * dw * c - om * om * w * s)


def sine_record(freq_hz: float, amplitude_m: float, cycles: float = 5.0, ramp_cycles: float = 1.0,
                dt_s: float = 0.002, tail_s: float = 2.0) -> Record:
    """The excitation as a :class:`Record` (m/s²): ``cycles`` tapered cycles, then ``tail_s`` of rest."""
    _check(freq_hz, amplitude_m, cycles, ramp_cycles)
    if not (dt_s > 0 and tail_s >= 0):
        raise UserInputError("sine excitation: dt must be positive and the tail not negative")
    duration = cycles / freq_hz + tail_s
    t = np.arange(round(duration / dt_s) + 1) * dt_s
    acc = sine_acceleration_mps2(t, freq_hz, amplitude_m, cycles, ramp_cycles)
    label = f"sine_{freq_hz:g}hz_{amplitude_m * 1e3:g}mm"
    return Record(name=label, dt_s=dt_s, acc_mps2=acc, units="m/s2",
                  source=f"synthetic: {cycles:g}-cycle tapered sine, {freq_hz:g} Hz, {amplitude_m * 1e3:g} mm",
                  metadata={"event": label, "component": "lateral",
                            "peak_acc_nominal_g": f"{(2 * np.pi * freq_hz) ** 2 * amplitude_m / G_MPS2:.4f}"})
