"""Contact geometry of a rigid wheelset on its track: contact points over a lateral sweep, Δr, conicity.

The classic wheel-rail geometry calculation (EN 15302:2008+A1:2010 §4, the input to its
equivalent conicity): a rigid wheelset, shifted laterally by y (yaw fixed, default 0), takes the
roll phi at which both wheels touch their rails at once; its contacts are those of the contact
search of :mod:`kernels.contact_numpy` (seed Eqs. 1-5: contact trace, vertical penetration,
one contact per penetration zone) at a small approach below first touch, so that a second
zone shows up where two points of the wheel reach the rail within that approach.

* :func:`rigid_sweep` — for each y: roll, contact positions on wheel and rail, rolling radii,
  contact angles and zone count of each wheel (the contact of a wheel is its deepest zone);
* :func:`equivalent_conicity` — EN 15302 harmonic linearisation of the Δr function;
* :func:`contact_jumps` — where the contact point on a wheel moves abruptly between neighbouring y.

NumPy only, no Taichi; arrays in SI unless a name says mm.
"""

from __future__ import annotations

import math

import numpy as np

from kernels import contact_numpy, wheelset_statics
from kernels.contact_tables import S, ContactTables, zero_states

#: roll iteration: stop when the two wheels' first-touch heights agree to this (m)
ROLL_TOL_M = 1e-10
ROLL_ITERATIONS = 80
#: contact search model for the zones: one contact per zone at its largest vertical penetration (Model 2)
ZONE_MODEL = 2


def both_wheels_touch(tables: ContactTables, y: float, yaw: float = 0.0, phi0: float = 0.0) -> tuple[float, float]:
    """(roll, Z_w) at which a rigid wheelset shifted by y touches both rails at once.

    First touch heights move with roll as z_l(phi) ~ z_l(0) - b phi and z_r(phi) ~ z_r(0) + b phi
    (b the half span of the rolling circles), so the first step is phi + (z_l - z_r) / (2 b);
    then secant steps on g(phi) = z_l - z_r, kept inside the bracket found so far (bisection
    where a secant step leaves it), to |g| < ROLL_TOL_M.
    """
    b = tables.assembly.rolling_half_span_m

    def gap(phi):
        zl, zr = wheelset_statics.touch_height(tables, y, phi, yaw)
        return zl - zr, zl

    lo, hi = -math.inf, math.inf          # g > 0 at lo, g < 0 at hi (g decreases with phi)
    phi, (d, z) = phi0, gap(phi0)
    prev = None
    for _ in range(ROLL_ITERATIONS):
        if abs(d) < ROLL_TOL_M:
            break
        if d > 0:
            lo = max(lo, phi)
        else:
            hi = min(hi, phi)
        step = phi + d / (2.0 * b)
        if prev is not None and prev[1] != d:
            step = phi - d * (phi - prev[0]) / (d - prev[1])      # secant
        if not lo < step < hi:
            step = 0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi) else phi + d / (2.0 * b)
        prev = (phi, d)
        phi = step
        d, z = gap(phi)
    return phi, z


def _wheel_contact(tables, state, side):
    """The deepest zone's contact of one wheel and the zone count; None when it does not touch."""
    zones = contact_numpy.search_wheel(tables, state, side, ZONE_MODEL)
    if not zones:
        return None, 0, []
    deepest = max(zones, key=lambda c: c["delta_vertical"])
    return deepest, len(zones), [c["x_wheel"] for c in zones]


def rigid_sweep(tables: ContactTables, y_m, approach_m: float = 1e-5, yaw: float = 0.0) -> dict:
    """Contacts of a rigid wheelset over lateral shifts ``y_m`` (m, + to the left).

    Returns arrays (one entry per y): ``roll``, ``z``; per wheel ``[side]`` (0 left, 1 right):
    ``x_wheel``, ``x_rail`` (m, profile coordinates, negative toward flange / gauge face),
    ``rolling_radius`` (m), ``contact_angle`` (rad, positive toward the flange), ``zones`` and
    ``zone_x_wheel`` (the x_wheel of every zone, lists). NaN where a wheel does not touch.
    """
    y_m = np.asarray(y_m, float)
    n = y_m.size
    out = {"y": y_m, "roll": np.zeros(n), "z": np.zeros(n)}
    for key in ("x_wheel", "x_rail", "rolling_radius", "contact_angle"):
        out[key] = np.full((2, n), np.nan)
    out["zones"] = np.zeros((2, n), np.int64)
    out["zone_x_wheel"] = [[None] * n, [None] * n]
    phi = 0.0
    for i, y in enumerate(y_m):
        phi, z = both_wheels_touch(tables, float(y), yaw, phi)
        st = zero_states(1)[0]
        st[S["y"]], st[S["roll"]], st[S["yaw"]], st[S["z"]] = y, phi, yaw, z - approach_m
        out["roll"][i], out["z"][i] = phi, z
        for side in (0, 1):
            c, count, xs = _wheel_contact(tables, st, side)
            out["zones"][side, i] = count
            out["zone_x_wheel"][side][i] = xs
            if c is not None:
                for key in ("x_wheel", "x_rail", "rolling_radius", "contact_angle"):
                    out[key][side, i] = c[key]
    return out


def equivalent_conicity(y, delta_r, amplitude: float, n_phase: int = 1440) -> float:
    """Equivalent conicity by harmonic linearisation (EN 15302:2008+A1:2010, harmonic
    linearisation method): the conicity of the cone wheelset whose Δr has the same fundamental
    harmonic as the real Δr(y) under a sinusoidal lateral motion y = A sin(theta),

        gamma_e(A) = 1 / (pi A) * integral over one period of (Δr(A sin theta) / 2) sin(theta) d theta.

    ``y`` and ``delta_r`` in the same length unit as ``amplitude``; Δr(y) is interpolated linearly
    between the given points, which must cover [-A, A]. The integral over one period of the
    periodic integrand is taken with the trapezoidal rule on ``n_phase`` equal steps.
    A cone (Δr = 2 gamma y) gives gamma; a linear Δr = s y gives s / 2.
    """
    y = np.asarray(y, float)
    delta_r = np.asarray(delta_r, float)
    if not amplitude > 0:
        raise ValueError("amplitude must be positive")
    ok = np.isfinite(delta_r)
    y, delta_r = y[ok], delta_r[ok]
    if y.size < 2 or y.min() > -amplitude or y.max() < amplitude:
        raise ValueError(f"the Δr function must cover y = ±{amplitude}")
    theta = 2.0 * math.pi * np.arange(n_phase) / n_phase
    dr = np.interp(amplitude * np.sin(theta), y, delta_r)
    # (1 / (pi A)) * sum (dr / 2) sin(theta) * (2 pi / n)  =  sum(dr sin(theta)) / (n A)
    return float(np.sum(dr * np.sin(theta)) / (n_phase * amplitude))


def kinematic_wavelength(conicity: float, nominal_radius: float, half_span: float) -> float:
    """Klingel's wavelength of a free wheelset, lambda = 2 pi sqrt(r0 e0 / gamma) (same unit as r0, e0)."""
    return 2.0 * math.pi * math.sqrt(nominal_radius * half_span / conicity) if conicity > 0 else math.inf


def contact_jumps(y, x_wheel, threshold: float) -> list[tuple[int, int]]:
    """(i, i + 1) for every pair of neighbouring sweep points between which the contact point on
    the wheel moves by more than ``threshold`` (same unit as x_wheel), or appears / disappears.
    These are candidates: a steep but continuous motion also moves far over a coarse step
    (:func:`confirm_jump`)."""
    x = np.asarray(x_wheel, float)
    out = []
    for i in range(x.size - 1):
        a, b = x[i], x[i + 1]
        if np.isfinite(a) != np.isfinite(b) or (np.isfinite(a) and abs(b - a) > threshold):
            out.append((i, i + 1))
    return out


#: a jump candidate is bisected down to this interval of y (m)
JUMP_RESOLUTION_M = 1e-6


def _x_wheel_at(tables, y, side, approach_m, yaw, phi0):
    phi, z = both_wheels_touch(tables, y, yaw, phi0)
    st = zero_states(1)[0]
    st[S["y"]], st[S["roll"]], st[S["yaw"]], st[S["z"]] = y, phi, yaw, z - approach_m
    c, _, _ = _wheel_contact(tables, st, side)
    return (math.nan if c is None else c["x_wheel"]), phi


def confirm_jump(tables: ContactTables, y_a: float, y_b: float, side: int, threshold: float,
                 approach_m: float = 1e-5, yaw: float = 0.0, phi0: float = 0.0):
    """Bisect [y_a, y_b] (m) down to JUMP_RESOLUTION_M, keeping the half over which the contact
    point on wheel ``side`` moves most. A jump (a discontinuity of the contact point) still moves
    it by more than threshold / 2 (m) over that last interval; a continuous motion does not.

    Returns (y_before, y_after, x_before, x_after) in m for a jump, None otherwise.
    """
    xa, phi = _x_wheel_at(tables, y_a, side, approach_m, yaw, phi0)
    xb, _ = _x_wheel_at(tables, y_b, side, approach_m, yaw, phi)
    while y_b - y_a > JUMP_RESOLUTION_M:
        ym = 0.5 * (y_a + y_b)
        xm, _ = _x_wheel_at(tables, ym, side, approach_m, yaw, phi)
        left = abs(xm - xa) if np.isfinite(xm) and np.isfinite(xa) else math.inf
        right = abs(xb - xm) if np.isfinite(xm) and np.isfinite(xb) else math.inf
        if left >= right:
            y_b, xb = ym, xm
        else:
            y_a, xa = ym, xm
    moved = abs(xb - xa) if np.isfinite(xa) and np.isfinite(xb) else math.inf
    return (y_a, y_b, xa, xb) if moved > 0.5 * threshold else None
