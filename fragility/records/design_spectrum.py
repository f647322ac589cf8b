"""The Chinese railway seismic design spectrum, GB 50111-2006 (2009 ed.), 5 % damping.

Sa(T) = A_g · β(T) with the dynamic amplification factor (docs/physics.md §12.3)

    β = 1 + 12.5 T            0 ≤ T < 0.1 s
        2.25                  0.1 s ≤ T < T_g
        2.25 T_g / T          T_g ≤ T < 5 T_g
        0.45                  T ≥ 5 T_g

and the characteristic period T_g from the zone (1–3) and site class (I–IV). The tables live in
``data/gb50111_2006.json``; this module only reads and evaluates them.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources

import numpy as np

from fragility.errors import UserInputError

SITE_CLASSES = ("I", "II", "III", "IV")
_ROMAN = {"1": "I", "2": "II", "3": "III", "4": "IV"}


@lru_cache(maxsize=None)
def code_tables() -> dict:
    """The GB 50111-2006 tables as stored in ``fragility/records/data/gb50111_2006.json``."""
    text = resources.files("fragility.records").joinpath("data/gb50111_2006.json").read_text(encoding="utf-8")
    return json.loads(text)


def site_class_name(site_class) -> str:
    """``"I"``–``"IV"`` from ``"I"``/``"ii"``/``3``/``"4"``."""
    key = str(site_class).strip().upper()
    key = _ROMAN.get(key, key)
    if key not in SITE_CLASSES:
        raise UserInputError(f"unknown site class {site_class!r} (use I, II, III or IV)")
    return key


def characteristic_period(site_class, zone: int = 1) -> float:
    """T_g in s for a site class (I–IV) and characteristic-period zone (1–3)."""
    table = code_tables()["characteristic_period_s"]
    if str(zone) not in table:
        raise UserInputError(f"unknown characteristic-period zone {zone!r} (use 1, 2 or 3)")
    return float(table[str(zone)][site_class_name(site_class)])


def amplification_factor(periods, tg_s: float) -> np.ndarray:
    """Dynamic amplification factor β(T) of GB 50111-2006 for characteristic period ``tg_s``."""
    p = code_tables()["amplification"]
    beta_max, t0, tail, beta_tail = p["beta_max"], p["T0_s"], p["tail_factor"], p["beta_tail"]
    periods = np.asarray(periods, dtype=float)
    beta = np.where(periods < t0, 1.0 + (beta_max - 1.0) * periods / t0, beta_max)
    beta = np.where(periods >= tg_s, beta_max * tg_s / np.maximum(periods, 1e-300), beta)
    return np.where(periods >= tail * tg_s, beta_tail, beta)


def design_spectrum(periods, pga, site_class, zone: int = 1) -> np.ndarray:
    """Design pseudo-acceleration Sa(T) = A_g β(T) (same units as ``pga`` = A_g), 5 % damping."""
    return float(pga) * amplification_factor(periods, characteristic_period(site_class, zone))


def design_acceleration_g(intensity: str, level: str = "design") -> float:
    """A_g in g for a fortification intensity (e.g. ``"8 (0.20g)"`` or ``"8"``/``"0.20g"``) and level."""
    table = code_tables()["design_acceleration_g"]
    key = str(intensity).strip()
    matches = [k for k in table if k == key or k.startswith(key + " ") or f"({key})" in k
               or f"({key}g)" in k]
    if len(matches) != 1:
        raise UserInputError(f"unknown or ambiguous fortification intensity {intensity!r} "
                             f"(one of: {', '.join(k for k in table if not k.startswith('_'))})")
    row = table[matches[0]]
    if level not in row:
        raise UserInputError(f"unknown earthquake level {level!r} (frequent, design or rare)")
    return float(row[level])
