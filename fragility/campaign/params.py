"""Vehicle and track parameter sets: data files of the package -> packed arrays for the kernels.

``fragility/data/vehicle_<name>.json`` and ``fragility/data/track_<name>.json`` hold every value
with its source; this module only reads them, checks them and packs them in the slot order of
:mod:`kernels.layout`. Derived values (static wheel load, nominal wheel radius) are added here:
the static wheel load P = m_total g / 8, with standard gravity :data:`G_MPS2`, is how gravity
reaches the kernels. ``fragility/data/simulation_criteria.json`` holds the simulator's
derailment and divergence thresholds (:func:`load_simulation_criteria`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from fragility.errors import UserInputError
from fragility.units import G_MPS2


@dataclass(frozen=True)
class ModelParams:
    vehicle_name: str
    track_name: str
    vehicle: dict          # name -> value (SI)
    track: dict
    vp: np.ndarray         # packed, kernels.layout.VEHICLE_SLOTS
    tp: np.ndarray         # packed, kernels.layout.TRACK_SLOTS

    @property
    def wheel_load_N(self) -> float:
        return float(self.vehicle["wheel_load_N"])

    @property
    def total_mass_kg(self) -> float:
        v = self.vehicle
        return v["car_mass_kg"] + 2 * v["bogie_mass_kg"] + 4 * v["wheelset_mass_kg"]


def _read(kind: str, name: str) -> dict:
    """The ``values`` of fragility/data/<kind>_<name>.json as name -> float."""
    path = resources.files("fragility") / "data" / f"{kind}_{name}.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise UserInputError(f"unknown {kind} preset {name!r}") from None
    values = {}
    for key, item in doc["values"].items():
        v = item["value"]
        if not isinstance(v, (int, float)) or not np.isfinite(v):
            raise UserInputError(f"{kind} preset {name!r}: {key} is not a finite number")
        values[key] = float(v)
    return values


def load_simulation_criteria() -> dict:
    """The simulator's thresholds (fragility/data/simulation_criteria.json, each with its source):
    flange_height_m and derail_lateral_m (derailed), diverge_limit (diverged),
    qp_min_vertical_load_N (the least vertical wheel load at which Q/P is evaluated)."""
    from kernels.layout import CRITERIA

    values = _read("simulation", "criteria")
    missing = [k for k in CRITERIA if k not in values]
    if missing:
        raise UserInputError(f"simulation criteria lack {', '.join(missing)}")
    return {k: values[k] for k in CRITERIA}


def load_model_params(vehicle: str = "crh2", track: str = "crts2", nominal_radius_m: float = 0.43) -> ModelParams:
    from kernels.layout import TRACK_SLOTS, VEHICLE_SLOTS

    v = _read("vehicle", vehicle)
    t = _read("track", track)
    v["nominal_radius_m"] = nominal_radius_m
    v["wheel_load_N"] = (v["car_mass_kg"] + 2 * v["bogie_mass_kg"] + 4 * v["wheelset_mass_kg"]) * G_MPS2 / 8.0
    t.setdefault("n_nodes", 0.0)
    t.setdefault("rail_crown_y_m", 0.0)
    missing = [k for k in VEHICLE_SLOTS if k not in v] + [k for k in TRACK_SLOTS if k not in t]
    if missing:
        raise UserInputError(f"parameter set lacks {', '.join(missing)}")
    vp = np.array([v[k] for k in VEHICLE_SLOTS], float)
    tp = np.array([t[k] for k in TRACK_SLOTS], float)
    return ModelParams(vehicle, track, v, t, vp, tp)
