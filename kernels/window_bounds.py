"""Range-maximum tables of the tracked contact search's concavity certificate (NumPy, no Taichi).

The certificate (kernels.window_concavity, docs/design.md "the contact searches") bounds the second
differences of the local-vertical gap over a window of wheel samples from maxima of profile
quantities over that window: of the wheel's second difference of radius, slope and their
differences over a range of samples, of the rail's Hermite curvature and slope over a range of
its cells (the Hermite's one home: :func:`hermite_coefficients`, the per-cell polynomials the
kernels evaluate). A sparse table answers each such maximum with two lookups: level j holds, for every
start i, the maximum over [i, i + 2^j); the maximum over [a, b] is that of levels
j = floor(log2(b - a + 1)) at a and at b - 2^j + 1.

Ends where a difference is not defined hold NOT_DEFINED, a value so large that a certificate
reading it fails (it is never the result of a window inside the profile's samples).
"""

import numpy as np

#: stands for a second difference at a profile's first or last sample (no neighbour on one side)
NOT_DEFINED = 1.0

#: wheel channels, per sample k: the second difference of the radius increment h (signed), its
#: magnitude, |slope|, |slope[k+1] - slope[k]|, |h[k+1] - h[k]| (pairs: NOT_DEFINED at the last
#: sample) and |slope[k+1] - 2 slope[k] + slope[k-1]|
W_D2H, W_D2H_ABS, W_SLOPE_ABS, W_DSLOPE_ABS, W_DH_ABS, W_D2SLOPE_ABS = range(6)
N_WHEEL_CHANNELS = 6
#: rail channels, per cell i (samples i, i + 1): the largest second derivative and the largest
#: |slope| of the cubic Hermite the kernels evaluate on it
R_F2_MAX, R_F1_ABS = range(2)
N_RAIL_CHANNELS = 2


def second_difference(v: np.ndarray, magnitude: bool = False) -> np.ndarray:
    """v[k+1] - 2 v[k] + v[k-1] (its magnitude with ``magnitude``) inside, NOT_DEFINED at both ends."""
    v = np.asarray(v, float)
    out = np.full(v.size, NOT_DEFINED)
    d2 = v[2:] - 2.0 * v[1:-1] + v[:-2]
    out[1:-1] = np.abs(d2) if magnitude else d2
    return out


def forward_difference_abs(v: np.ndarray) -> np.ndarray:
    """|v[k+1] - v[k]|, NOT_DEFINED at the last sample."""
    v = np.asarray(v, float)
    return np.concatenate([np.abs(np.diff(v)), [NOT_DEFINED]])


def wheel_channels(h_m: np.ndarray, slope: np.ndarray) -> np.ndarray:
    """(n, N_WHEEL_CHANNELS) per-sample values of the wheel's radius increment h (m) and slope dh/dx."""
    d2h = second_difference(h_m)
    cols = {W_D2H: d2h, W_D2H_ABS: second_difference(h_m, magnitude=True),
            W_SLOPE_ABS: np.abs(np.asarray(slope, float)), W_DSLOPE_ABS: forward_difference_abs(slope),
            W_DH_ABS: forward_difference_abs(h_m), W_D2SLOPE_ABS: second_difference(slope, magnitude=True)}
    return np.stack([cols[c] for c in range(N_WHEEL_CHANNELS)], axis=1)


def hermite_coefficients(z: np.ndarray, slope: np.ndarray, dx: float) -> np.ndarray:
    """The rail's cubic Hermite on heights z and slopes at samples dx apart, as the kernels
    evaluate it (kernels.contact.rail_profile_at): per-cell polynomials in the cell's local
    coordinate t in [0, 1], row i (c0, c1, c2, c3), f = c0 + c1 t + c2 t^2 + c3 t^3 between samples
    i and i + 1 (the Hermite basis expanded: c0 = z_i, c1 = d_i, c2 = 3 (z_{i+1} - z_i) - 2 d_i -
    d_{i+1}, c3 = 2 (z_i - z_{i+1}) + d_i + d_{i+1}, d = slope dx); the last row (z_{n-1}, d_{n-1},
    0, 0) continues the profile linearly beyond its end. Flattened row by row, 4 n values."""
    z = np.asarray(z, float)
    d = np.asarray(slope, float) * dx
    c = np.zeros((z.size, 4))
    c[:, 0] = z
    c[:, 1] = d
    c[:-1, 2] = 3.0 * (z[1:] - z[:-1]) - 2.0 * d[:-1] - d[1:]
    c[:-1, 3] = 2.0 * (z[:-1] - z[1:]) + d[:-1] + d[1:]
    return c.reshape(-1)


def hermite_cells(z: np.ndarray, slope: np.ndarray, dx: float) -> np.ndarray:
    """(n - 1, 4) :func:`hermite_coefficients` of the cells between samples (the linear last row
    dropped)."""
    return hermite_coefficients(z, slope, dx).reshape(-1, 4)[:-1]


def hermite_slope(cells: np.ndarray, u, dx_m: float):
    """Slope of the Hermite on its cells (:func:`hermite_cells`) at u in [0, 1] (broadcast against
    the cells' column)."""
    c1, c2, c3 = cells[:, 1:2], cells[:, 2:3], cells[:, 3:4]
    return (c1 + u * (2.0 * c2 + 3.0 * u * c3)) / dx_m


def rail_channels(z_m: np.ndarray, slope: np.ndarray, dx_m: float) -> np.ndarray:
    """(n - 1, N_RAIL_CHANNELS) per-cell maxima of the cubic Hermite through the rail samples
    (:func:`hermite_coefficients`): its second derivative (2 c2 + 6 c3 t) / dx^2 is linear in each
    cell, so largest at a cell end; its slope is quadratic, so largest in magnitude at an end or
    where the second derivative vanishes."""
    cells = hermite_cells(z_m, slope, dx_m)
    c2, c3 = cells[:, 2], cells[:, 3]
    f2_start = 2.0 * c2 / dx_m**2
    f2_end = (2.0 * c2 + 6.0 * c3) / dx_m**2
    with np.errstate(divide="ignore", invalid="ignore"):
        u_v = np.where(c3 != 0.0, -c2 / (3.0 * c3), 0.0)
    u_v = np.clip(u_v, 0.0, 1.0)
    f1 = np.max(np.abs(np.concatenate([hermite_slope(cells, u, dx_m) for u in (0.0, 1.0, u_v[:, None])], axis=1)),
                axis=1)
    return np.stack([np.maximum(f2_start, f2_end), f1], axis=1)


def sparse_max_table(values: np.ndarray) -> np.ndarray:
    """Flattened sparse table of an (n, channels) array: entry ((j * n) + i) * channels + c is the
    maximum of values[i : i + 2^j, c] (levels j = 0 .. floor(log2 n); starts past n - 2^j repeat
    the last full one, never read by a query inside [0, n))."""
    v = np.asarray(values, float)
    n = v.shape[0]
    levels = [v]
    span = 1
    while 2 * span <= n:
        prev = levels[-1]
        nxt = prev.copy()
        nxt[: n - span] = np.maximum(prev[: n - span], prev[span:])
        levels.append(nxt)
        span *= 2
    return np.concatenate([lv.reshape(-1) for lv in levels])


def range_max(table: np.ndarray, n: int, channels: int, channel: int, i0: int, i1: int) -> float:
    """The maximum of channel ``channel`` over [i0, i1] from a :func:`sparse_max_table` (the
    kernels' lookup, kernels.window_concavity.range_max, in NumPy: for the tests)."""
    length = i1 - i0 + 1
    j = length.bit_length() - 1
    a = table[((j * n) + i0) * channels + channel]
    b = table[((j * n) + i1 - (1 << j) + 1) * channels + channel]
    return float(max(a, b))
