"""Replays of case b's recorded flange-contact poses in the NumPy contact twin (seed §4.2.1,
Figs. 15–18): why (or whether) two-point contact appears, and how Models 2–4 compare on the same
pose.

The kernel reports how many contacts a wheel held (``max_contacts``) and the peaks of the
dynamics; this module rebuilds the leading wheelset's contact state from its recorded pose
channels at every instant where one of its wheels carries flange-region force and asks the twin
(:mod:`kernels.contact_numpy`) two things. How close was the wheel to a second zone: the distance
from the present approach to the nearest approach window in which one exists
(:mod:`kernels.contact_zones`), with a static map over lateral displacement, wheelset roll and
rail roll of where such windows exist at all. And what each model's compression rule and
stiffness formula give on that very pose, free of the dynamics that follow from them. Pure NumPy
and pandas; no Taichi.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from fragility.campaign.simulation import POSE_FIELDS, SimulationSettings, leading_wheelset_state
from kernels import contact_numpy, contact_zones
from kernels.contact_tables import Assembly, S, build_tables, zero_states

#: the history channels of the leading wheelset's recorded pose
POSE_CHANNELS = tuple(f"ws1_{name}" for name in POSE_FIELDS)
#: the static map: wheelset roll and rail roll (rad), lateral displacements (m), approaches (m)
MAP_ROLLS = (-4e-3, 0.0, 4e-3)
MAP_RAIL_ROLLS = (-1e-2, 0.0, 1e-2)
MAP_Y = np.round(np.arange(6.0, 12.5001, 0.05), 2) * 1e-3
MAP_APPROACHES = (5e-5, 1e-4, 2e-4)


def replay_tables(vehicle: dict):
    """The contact tables the simulator used (its wheel sampling, the vehicle's nominal radius), for
    replays in the NumPy twin (the spin radius, which only the creep forces use, left at its default)."""
    return build_tables(assembly=Assembly(nominal_radius_m=vehicle["nominal_radius_m"]),
                        wheel_step_mm=SimulationSettings().wheel_step_mm)


def _state(pose: dict):
    st = zero_states(1)[0]
    for field, value in pose.items():
        st[S[field]] = value
    return st


def instant_margin(tables, state, side: int) -> dict:
    """The zones of one wheel in one pose, and where its two-zone windows lie (lengths in mm).

    ``to_two_zones_mm``: distance from the present approach to the nearest window (0 inside one);
    ``joined``: a window lies below the present approach, i.e. two regions of the profile both
    penetrate but the gap between them (``saddle_mm`` above the deepest point) has sunk below the
    rail too, so the segment search sees one zone; ``zone_width_mm``: the lateral extent of the
    deepest zone on the wheel profile."""
    xw, gap = contact_numpy.vertical_gaps(tables, state, side)
    approach = -float(gap[np.isfinite(gap)].min())
    w = contact_zones.approach_windows(gap)
    below = w[w[:, 1] <= approach]
    k = int(np.argmin(gap))
    pen = gap < 0.0
    lo = hi = k
    while lo > 0 and pen[lo - 1]:
        lo -= 1
    while hi < len(gap) - 1 and pen[hi + 1]:
        hi += 1
    return {"approach_mm": approach * 1e3, "zones": contact_zones.zone_count(gap, approach),
            "to_two_zones_mm": contact_zones.distance_to_two_zones(gap, approach) * 1e3,
            "joined": bool(len(below)), "saddle_mm": float(below[:, 1].max()) * 1e3 if len(below) else float("nan"),
            "zone_width_mm": float(xw[hi] - xw[lo]) * 1e3}


def flange_instants(histories: dict, table: pd.DataFrame):
    """Yield (case row, time s, wheel name, side, contact state) for every recorded instant where a
    wheel of the leading wheelset carries flange-region (zone 2) force, the state rebuilt from the
    pose channels."""
    for _, case in table.iterrows():
        h = histories.get(case["case_id"])
        if h is None or not set(POSE_CHANNELS) <= set(h.columns):
            continue
        for side, wheel in enumerate(("w1l", "w1r")):
            for _, r in h[h[f"fn_z2_{wheel}"] > 0.0].iterrows():
                yield case, float(r["t"]), wheel, side, leading_wheelset_state(r)


def _key(case, t, wheel) -> dict:
    return {"case_id": int(case["case_id"]), "model": int(case["model"]),
            "irregularity_seed": int(case["irregularity_seed"]), "t_s": t, "wheel": wheel}


def flange_instant_margins(tables, histories: dict, table: pd.DataFrame) -> pd.DataFrame:
    """:func:`instant_margin` for every (case, recorded instant, WS1 wheel) with flange-region force."""
    rows = [{**_key(case, t, wheel), **instant_margin(tables, st, side)}
            for case, t, wheel, side, st in flange_instants(histories, table)]
    return pd.DataFrame(rows, columns=["case_id", "model", "irregularity_seed", "t_s", "wheel", "approach_mm", "zones",
                                       "to_two_zones_mm", "joined", "saddle_mm", "zone_width_mm"])


def compression_at_identical_states(tables, histories: dict, table: pd.DataFrame) -> pd.DataFrame:
    """Models 2, 3 and 4 on the same poses: every flange instant replayed in the NumPy twin under the
    vertical-penetration rule (Model 2, seed Eq. 4: δ = δz / cos θ), the normal penetration (Model 3,
    Eq. 3) and Hertz's stiffness (Model 4, Eq. 8); the flange-zone contact's compression (mm) and normal
    force (kN) under each, and the contact angle (deg)."""
    rows = []
    for case, t, wheel, side, st in flange_instants(histories, table):
        got = {}
        for model in (2, 3, 4):
            flange = [c for c in contact_numpy.search_wheel(tables, st, side, model) if c["zone"] == 1]
            if flange:
                got[model] = flange[0]
        if len(got) == 3:
            rows.append({**_key(case, t, wheel),
                         **{f"delta{m}_mm": got[m]["delta"] * 1e3 for m in (2, 3, 4)},
                         **{f"fn{m}_kN": got[m]["normal_force"] / 1e3 for m in (2, 3, 4)},
                         "angle_deg": float(np.degrees(got[3]["contact_angle"]))})
    return pd.DataFrame(rows, columns=["case_id", "model", "irregularity_seed", "t_s", "wheel", "delta2_mm",
                                       "delta3_mm", "delta4_mm", "fn2_kN", "fn3_kN", "fn4_kN", "angle_deg"])


def two_zone_map(tables, rolls=MAP_ROLLS, rail_rolls=MAP_RAIL_ROLLS, ys=MAP_Y, approaches=MAP_APPROACHES,
                 side: int = 0) -> pd.DataFrame:
    """Where the pair can hold two zones: per wheelset roll, rail roll and approach, the lateral
    displacements (mm) at which the wheel of ``side`` has at least two zones (zero yaw, rail in place)."""
    rows = []
    for roll in rolls:
        for rail_roll in rail_rolls:
            rail = "rail_l_dgamma" if side == 0 else "rail_r_dgamma"
            gaps = [contact_numpy.vertical_gaps(tables, _state({"y": y, "roll": roll, rail: rail_roll}), side)[1]
                    for y in ys]
            for a in approaches:
                two = [round(float(y) * 1e3, 2) for y, g in zip(ys, gaps) if contact_zones.zone_count(g, a) >= 2]
                rows.append({"roll_mrad": roll * 1e3, "rail_roll_mrad": rail_roll * 1e3, "approach_mm": a * 1e3,
                             "y_two_zones_mm": two, "width_mm": len(two) * float(ys[1] - ys[0]) * 1e3})
    return pd.DataFrame(rows)


def summary(margins: pd.DataFrame, zone_map: pd.DataFrame) -> dict:
    """The numbers the validation report quotes (lengths in mm)."""
    m = margins
    j = m[m["joined"]] if len(m) else m
    nan = float("nan")
    return {
        "flange_instants": len(m),
        "instants_with_two_zones": int((m["zones"] >= 2).sum()) if len(m) else 0,
        "instants_joined": len(j),
        "joined_saddle_median_mm": float(j["saddle_mm"].median()) if len(j) else nan,
        "joined_saddle_max_mm": float(j["saddle_mm"].max()) if len(j) else nan,
        "joined_approach_min_mm": float(j["approach_mm"].min()) if len(j) else nan,
        "zone_width_median_mm": float(m["zone_width_mm"].median()) if len(m) else nan,
        "closest_to_two_zones_mm": float(m["to_two_zones_mm"].min()) if len(m) else nan,
        "approach_mm_range": [float(m["approach_mm"].min()), float(m["approach_mm"].max())] if len(m) else [nan, nan],
        "map_poses_with_two_zones": int((zone_map["width_mm"] > 0).sum()),
        "map_poses": len(zone_map),
        "map_widest_mm": float(zone_map["width_mm"].max()) if len(zone_map) else 0.0,
    }
