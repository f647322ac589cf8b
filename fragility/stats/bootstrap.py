"""Group resamples shared by every fragility estimator (paired bootstrap across models).

A replicate draws ``n_groups`` groups with replacement (Efron & Tibshirani 1993, ch. 6); it is
stored as the multiplicity of each group (a row of multinomial counts). Every estimator of one
(IM, speed) block gets the same ``random_state`` and the same ordered group list, so replicate r
of Model 1 and replicate r of Model 4 resample the same records and irregularity samples, and
their differences carry the paired design (Efron & Tibshirani 1993, §13 percentile intervals).
"""

from __future__ import annotations

import numpy as np
import pandas as pd


def group_weights(n_groups: int, n_boot: int, random_state) -> np.ndarray:
    """(n_boot, n_groups) multiplicities of the groups in each bootstrap replicate."""
    rng = np.random.default_rng(random_state)
    return rng.multinomial(n_groups, np.full(n_groups, 1.0 / n_groups), size=n_boot).astype(float)


def group_codes(groups, group_levels=None) -> tuple[np.ndarray, int]:
    """(code of each row's group in ``group_levels``, number of groups); ValueError for an unlisted group."""
    groups = np.asarray(groups).reshape(-1)
    levels = pd.unique(groups) if group_levels is None else np.asarray(group_levels)
    codes = pd.Index(levels).get_indexer(groups)
    if np.any(codes < 0):
        raise ValueError("every group must be listed in group_levels")
    return codes, len(levels)


def percentile_interval(values: np.ndarray, level: float) -> list[float]:
    """Two-sided percentile interval of the finite ``values`` at ``level`` ([nan, nan] if none)."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if not len(values):
        return [float("nan"), float("nan")]
    q = [50.0 * (1.0 - level), 50.0 * (1.0 + level)]
    return [float(v) for v in np.percentile(values, q)]
