"""Quantities of the validation cases, computed from the per-case peaks and time histories.

Pure functions over the tables of :class:`fragility.validation.runs.ValidationRuns` (no
simulation here). History channels follow :data:`kernels.batch.HIST_CHANNELS`: per wheel
``fy``, ``fz``, ``lift``, ``n_contacts``; per contact zone (z1 tread, z2 flange region)
``delta`` (m), ``k`` (N/m^1.5), ``fn`` (N). SI in, kN / mm out where the name says so.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

WHEELS = tuple(f"w{k}{s}" for k in range(1, 5) for s in "lr")
TABLE3_INDICES = ("max_qp", "max_dpp", "max_sum_q_kN")


def zone_columns(quantity: str, zone: int, wheels=WHEELS) -> list[str]:
    return [f"{quantity}_z{zone}_{w}" for w in wheels]


def flange_region_maxima(histories: dict, case_ids) -> dict:
    """Largest flange-region (zone 2) compression (mm) and normal force (kN) over wheels, time and cases."""
    delta = fn = 0.0
    for cid in case_ids:
        h = histories[cid]
        delta = max(delta, float(h[zone_columns("delta", 2)].to_numpy().max()) * 1e3)
        fn = max(fn, float(h[zone_columns("fn", 2)].to_numpy().max()) / 1e3)
    return {"delta_mm": delta, "fn_kN": fn}


def active_stiffness(histories: dict, case_ids, zone: int, wheels=WHEELS) -> np.ndarray:
    """K (N/m^1.5) of every recorded sample where the zone carries a normal force."""
    values = []
    for cid in case_ids:
        h = histories[cid]
        k = h[zone_columns("k", zone, wheels)].to_numpy()
        fn = h[zone_columns("fn", zone, wheels)].to_numpy()
        values.append(k[fn > 0])
    return np.concatenate(values) if values else np.zeros(0)


def wheel_force_columns() -> list[str]:
    """The maxima of seed Fig. 18: vertical and lateral force of every wheel."""
    return [f"max_{q}_kN_{w}" for q in ("fz", "fy") for w in WHEELS]


def delta_ranges(table: pd.DataFrame, pairs=((1, 2), (2, 3), (3, 4))) -> dict:
    """min and max of Δab = (R_a − R_b)/R_b over every wheel force maximum and sample (seed §4.2.1, Fig. 18).

    Pairs cases by irregularity sample (the same record and speed under every model) through
    :func:`fragility.stats.compare.relative_differences`.
    """
    from fragility.stats.compare import relative_differences

    if not pairs:
        return {}
    results = table.assign(irregularity_sample=table["irregularity_seed"], im_name="pga_g",
                           im=0.0, diverged=table["diverged"].astype(bool))
    rel = relative_differences(results, pairs=pairs, columns=wheel_force_columns())
    out = {}
    for (a, b), sub in rel.groupby(["model_a", "model_b"]):
        out[f"Delta{a}{b}"] = (float(sub["min"].min()), float(sub["max"].max()))
    return out


def table3(table: pd.DataFrame) -> pd.DataFrame:
    """Per model: median, min and max over the samples of the maxima of Q/P, ΔP/P, ΣQ (seed Table 3)."""
    g = table.groupby("model")[list(TABLE3_INDICES)]
    parts = {"median": g.median(), "min": g.min(), "max": g.max()}
    return pd.concat(parts, axis=1)


def verdicts(table: pd.DataFrame, limits: dict) -> pd.DataFrame:
    """Per model: the safety verdict of its median indices, and how many samples exceed any limit.

    ``limits``: index column -> limit value (a case is unsafe when an index is strictly above it,
    as in :mod:`fragility.stats.limit_states`).
    """
    rows = []
    for m, sub in table.groupby("model"):
        med = sub[list(limits)].median()
        over = [c for c, lim in limits.items() if med[c] > lim]
        unsafe_each = np.zeros(len(sub), bool)
        for c, lim in limits.items():
            unsafe_each |= sub[c].to_numpy(float) > lim
        rows.append({"model": int(m), "verdict": "unsafe" if over else "safe", "indices_over": over,
                     "samples_unsafe": int(unsafe_each.sum()), "samples": len(sub)})
    return pd.DataFrame(rows)


def force_spread(table: pd.DataFrame, column: str = "max_fz_kN") -> float:
    """(max − min)/min over the models of one maximum (ordinary running: the models should agree)."""
    v = table[column].to_numpy(float)
    return float((v.max() - v.min()) / v.min())


def total_lateral_force_kN(history: pd.DataFrame) -> np.ndarray:
    """Sum of the lateral wheel-rail forces of the eight wheels at every recorded instant, kN."""
    return history[[f"fy_{w}" for w in WHEELS]].to_numpy().sum(axis=1) / 1e3


def vehicle_mass_kg(vehicle: dict) -> float:
    """Car body + 2 bogies + 4 wheelsets (the mass the wheel-rail forces accelerate laterally)."""
    return vehicle["car_mass_kg"] + 2 * vehicle["bogie_mass_kg"] + 4 * vehicle["wheelset_mass_kg"]


def sine_case_summary(row: pd.Series, history: pd.DataFrame, vehicle: dict) -> dict:
    """What a sine case shows: peak forces, lift, Q/P, ΣQ and the total lateral force against M·a."""
    from fragility.units import G_MPS2

    peak_acc = (2 * np.pi * row["freq_hz"]) ** 2 * row["amplitude_m"]
    total = total_lateral_force_kN(history)
    inertia_kN = vehicle_mass_kg(vehicle) * peak_acc / 1e3
    return {"freq_hz": float(row["freq_hz"]), "amplitude_mm": float(row["amplitude_m"]) * 1e3,
            "nominal_peak_acc_g": peak_acc / G_MPS2, "max_fz_kN": float(row["max_fz_kN"]),
            "max_fy_kN": float(row["max_fy_kN"]), "max_qp": float(row["max_qp"]), "max_dpp": float(row["max_dpp"]),
            "max_sum_q_kN": float(row["max_sum_q_kN"]), "max_wheel_lift_mm": float(row["max_wheel_lift_mm"]),
            "max_contacts": int(row["max_contacts"]), "derailed": bool(row["derailed"]),
            "diverged": bool(row["diverged"]), "t_stop_s": float(row["t_stop_s"]), "peak_total_lateral_kN": float(np.abs(total).max()),
            "inertia_M_a_kN": inertia_kN}
