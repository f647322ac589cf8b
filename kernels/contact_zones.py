"""Approach windows of multi-point contact: for how much further approach would a wheel hold two
contact zones at once (seed Eq. 5, segment search)?

Pure NumPy over one gap function ΔZ(x) of a wheel (:func:`kernels.contact_numpy.vertical_gaps`).
Lowering the wheel by an approach a shifts every vertical gap by about −a, so the zones at
approach a are the maximal runs of ΔZ − min ΔZ < a. A local minimum m of ΔZ other than the
deepest one is its own zone for a in [ΔZ(m) − min ΔZ, H(m) − min ΔZ), H(m) the highest gap on the
way from m to the next deeper minimum (the saddle); below that window m is clear, above it the
two zones have merged into one. Two-point contact at the present approach a0 = −min ΔZ therefore
needs a0 inside one of these windows; how far a0 lies from the nearest window says how close the
wheel came to it.
"""

from __future__ import annotations

import numpy as np

#: a saddle must rise this far above a minimum for the minimum to count as its own zone (m):
#: well above the profile interpolation's ripple, well below any compression (0.05–0.3 mm)
MIN_SADDLE_M = 1.0e-6


def approach_windows(gap: np.ndarray, min_saddle: float = MIN_SADDLE_M) -> np.ndarray:
    """(n, 2) windows [lo, hi) of approach beyond first touch (m) in which some minimum other than
    the deepest forms a separate zone; rows sorted by lo. ``gap``: ΔZ per sample (+inf off the rail)."""
    g = np.asarray(gap, float)
    finite = np.isfinite(g)
    if finite.sum() < 3:
        return np.zeros((0, 2))
    g0 = g[finite].min()
    rel = np.where(finite, g - g0, np.inf)
    n = rel.size
    rows = []
    # local minima (plateaus count once, at their first sample)
    for m in range(n):
        if not np.isfinite(rel[m]) or rel[m] <= 0.0:
            continue
        left = rel[m - 1] if m > 0 else np.inf
        right_idx = m + 1
        while right_idx < n and rel[right_idx] == rel[m]:
            right_idx += 1
        right = rel[right_idx] if right_idx < n else np.inf
        if not (rel[m] < left and rel[m] < right):
            continue
        # the saddle towards the nearest deeper sample on either side (inf: off the rail that way)
        saddle = np.inf
        for step in (-1, 1):
            k, top = m, rel[m]
            while 0 <= k < n and np.isfinite(rel[k]) and rel[k] >= rel[m]:
                top = max(top, rel[k])
                k += step
            if 0 <= k < n and np.isfinite(rel[k]):
                saddle = min(saddle, top)
        if np.isfinite(saddle) and saddle - rel[m] >= min_saddle:
            rows.append((rel[m], saddle))
    return np.array(sorted(rows)).reshape(-1, 2)


def zone_count(gap: np.ndarray, approach: float) -> int:
    """Number of maximal runs of ΔZ − min ΔZ < approach (seed Eq. 5 zones at that approach)."""
    g = np.asarray(gap, float)
    pen = g - g[np.isfinite(g)].min() < approach
    edges = np.diff(np.concatenate([[0], pen.astype(np.int8), [0]]))
    return int((edges == 1).sum())


def distance_to_two_zones(gap: np.ndarray, approach: float, min_saddle: float = MIN_SADDLE_M) -> float:
    """How far (m) the present approach lies from the nearest two-zone window: 0 inside one, +inf
    where the profile pair has none in this pose."""
    w = approach_windows(gap, min_saddle)
    if not len(w):
        return float("inf")
    inside = (w[:, 0] <= approach) & (approach < w[:, 1])
    if inside.any():
        return 0.0
    return float(np.min(np.where(approach < w[:, 0], w[:, 0] - approach, approach - w[:, 1])))
