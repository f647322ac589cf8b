"""Cases in, results rows out: the bridge between the case table and the batch kernel.

:func:`simulate_cases` takes the rows of one batch (pandas), loads and scales their records,
draws their irregularity samples from their seeds, hands NumPy arrays to
:func:`kernels.batch.run_batch` and returns one tidy row per case with every maximum and flag
of :mod:`fragility.campaign.schema`. Taichi is initialised lazily, on the calling thread.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from fragility.campaign import static_cache
from fragility.errors import UserInputError
from fragility.campaign.config import DEFAULT_PROFILES
from fragility.campaign.schema import WHEELS, with_default_profiles
from fragility.campaign.settings import SimulationSettings
from kernels.layout import HIST_POSE_FIELDS

#: derived static states and contact tables, per (vehicle, track, wheel step) — computed once
_CACHE: dict = {}


@dataclass
class SimulationResult:
    table: pd.DataFrame
    histories: dict = field(default_factory=dict)   # case_id -> DataFrame of channels
    static: dict = field(default_factory=dict)
    #: case_id -> the share of its wheel contact searches that scanned a warm window only
    #: (kernels.contact.warm_window; 0 with the warm search off)
    warm_search_fraction: dict = field(default_factory=dict)
    #: case_id -> the wheel samples its contact searches evaluated, per wheel search
    #: (kernels.contact.wheel_contacts; the search's work, independent of the machine's load)
    samples_per_search: dict = field(default_factory=dict)


def init_backend(arch: str = "cpu", threads: int | None = None) -> str:
    """Start Taichi on ``arch`` in this process (once); a backend this machine lacks is bad input.

    Called before anything else touches Taichi, so the library code that only asks for *a*
    Taichi (the static contact solves) runs on the same backend as the batch kernel.
    """
    from kernels import runtime

    if arch not in runtime.ARCHS:
        raise UserInputError(f"unknown arch {arch!r} (choose {' or '.join(runtime.ARCHS)})")
    try:
        return runtime.init(arch, threads)
    except runtime.ArchUnavailableError as exc:
        raise UserInputError(f"{exc}; run on the CPU instead (arch cpu)") from None


def _model_setup(settings: SimulationSettings, profile_pair: tuple[str, str] = DEFAULT_PROFILES):
    """Parameters, contact tables and static states of one vehicle/track and wheel/rail profile
    pair (shipped names or files), built once per process."""
    from fragility.campaign.params import load_model_params
    from fragility.profiles.files import load_profile
    from kernels.contact_tables import Assembly, build_tables

    key = (settings.vehicle, settings.track, settings.wheel_step_mm, settings.fast_contact_scan,
           settings.warm_contact_search, settings.coarse_contact_zones, settings.tracked_contact_zones,
           tuple(profile_pair))
    if key not in _CACHE:
        params = load_model_params(settings.vehicle, settings.track)
        r0 = params.vehicle["nominal_radius_m"]
        wheel, rail = load_profile(profile_pair[0], kind="wheel"), load_profile(profile_pair[1], kind="rail")
        plain = build_tables(wheel, rail, assembly=Assembly(nominal_radius_m=r0), wheel_step_mm=settings.wheel_step_mm)
        spin_name = "spin_" + static_cache.key(plain.floats, plain.ints, label="centred rolling radius")
        stored = static_cache.load(spin_name)
        if stored is not None:
            spin = float(stored["spin_radius_m"])
        else:
            spin = centred_rolling_radius(plain)
            static_cache.save(spin_name, {"spin_radius_m": np.asarray(spin)})
        tables = build_tables(wheel, rail, assembly=Assembly(nominal_radius_m=r0, spin_radius_m=spin),
                              wheel_step_mm=settings.wheel_step_mm, fast_scan=settings.fast_contact_scan,
                              warm_start=settings.warm_contact_search,
                              coarse_zones=settings.coarse_contact_zones,
                              tracked_zones=settings.tracked_contact_zones)
        _CACHE[key] = {"params": params, "tables": tables, "static": {}, "static_name": None}
    return _CACHE[key]


def _static_states_from_disk(setup) -> str:
    """Merge the stored static states for the current tables and parameters into the setup; the
    cache name (keyed on the parameter vectors as they are now)."""
    params, tables = setup["params"], setup["tables"]
    name = "static_" + static_cache.key(tables.floats, tables.ints, params.vp, params.tp, label="static equilibrium")
    if setup["static_name"] != name:
        for model, state in static_cache.load_static_states(name).items():
            setup["static"].setdefault(model, state)
        setup["static_name"] = name
    return name


def centred_rolling_radius(tables) -> float:
    """Rolling radius of the centred, statically loaded wheelset (m): the spin radius."""
    from kernels import contact, wheelset_statics
    from kernels.contact_tables import C

    st = wheelset_statics.solve_load(tables, 4, 0.0, 6.0e4)
    res = contact.solve_static(tables, st[None], 4)
    return float(res["contacts"][0, 0, 0, C["rolling_radius"]])


def _records(cases: pd.DataFrame, dt_s: float):
    """Unique records of the batch (acc in m/s², dt) and each case's index into them (-1: none)."""
    from fragility.records.io import load_record

    names, index = [], []
    arrays = []
    for rec, scale in zip(cases["record"], cases["scale_factor"]):
        if rec is None or (isinstance(rec, float) and math.isnan(rec)) or str(rec) in ("", "none") or scale == 0:
            index.append(-1)
            continue
        rec = str(rec)
        if rec not in names:
            r = load_record(rec)
            names.append(rec)
            arrays.append((np.asarray(r.acc_mps2, float), r.dt_s))
        index.append(names.index(rec))
    return arrays, np.array(index, int)


#: wavelength band (m) sampled for each spectrum: the band of its definition (docs/physics.md §5)
IRREGULARITY_BANDS_M = {"german_low": (1.0, 120.0), "german_high": (1.0, 120.0), "chinese_ballastless": (2.0, 200.0)}


def _irregularities(cases: pd.DataFrame, settings: SimulationSettings, car_length_m: float):
    from fragility.campaign.irregularity import irregularity_arrays, sample_irregularity

    step = 0.25
    lengths = cases["speed_kmh"].to_numpy(float) / 3.6 * cases["duration_s"].to_numpy(float) + car_length_m + 10.0
    length = float(lengths.max())
    arrays = []
    for seed in cases["irregularity_seed"]:
        if int(seed) < 0:
            n = int(math.ceil(length / step)) + 2
            arrays.append(np.zeros((4, n)))
        else:
            lo, hi = IRREGULARITY_BANDS_M.get(settings.irregularity_spectrum, (1.0, 120.0))
            s = sample_irregularity(int(seed), length, spectrum=settings.irregularity_spectrum, step_m=step,
                                    wavelength_min_m=lo, wavelength_max_m=hi)
            arrays.append(irregularity_arrays(s))
    n = max(a.shape[1] for a in arrays)
    out = np.zeros((len(arrays), 4, n))
    for i, a in enumerate(arrays):
        out[i, :, :a.shape[1]] = a
        out[i, :, a.shape[1]:] = a[:, -1:]
    return out, step


def run_cases(cases: pd.DataFrame, settings: SimulationSettings = SimulationSettings(), progress=None,
              history_case_ids=(), history_decimation: int = 10, sim_overrides: dict | None = None) -> SimulationResult:
    """Simulate the rows of ``cases``: one batch kernel per wheel/rail profile pair (columns
    ``wheel_profile``, ``rail_profile``; the default pair where absent), since a kernel holds one
    pair's contact tables. The derailment and divergence criteria come from
    fragility/data/simulation_criteria.json. ``sim_overrides``: simulator constants by
    :data:`kernels.layout.SIM_SLOTS` name (benchmarks/stage_costs.py switches stages off with
    ``profile_skip``; never in production)."""
    cases = with_default_profiles(cases)
    pairs = list(dict.fromkeys(zip(cases["wheel_profile"].astype(str), cases["rail_profile"].astype(str))))
    if len(pairs) == 1:
        return _run_pair(cases, pairs[0], settings, progress, history_case_ids, history_decimation, sim_overrides)
    parts = []
    for i, pair in enumerate(pairs):
        rows = cases[(cases["wheel_profile"] == pair[0]) & (cases["rail_profile"] == pair[1])]
        share = None if progress is None else (lambda f, s=None, i=i: progress((i + f) / len(pairs), s))
        parts.append(_run_pair(rows, pair, settings, share, history_case_ids, history_decimation, sim_overrides))
    order = cases["case_id"].to_numpy(int)
    table = pd.concat([p.table for p in parts]).set_index("case_id").loc[order].reset_index()
    return SimulationResult(table=table, histories={k: v for p in parts for k, v in p.histories.items()},
                            static={pair: p.static for pair, p in zip(pairs, parts)},
                            warm_search_fraction={k: v for p in parts for k, v in p.warm_search_fraction.items()},
                            samples_per_search={k: v for p in parts for k, v in p.samples_per_search.items()})


def _run_pair(cases: pd.DataFrame, profile_pair, settings, progress, history_case_ids, history_decimation,
              sim_overrides) -> SimulationResult:
    """The cases of one profile pair in one batch kernel."""
    from fragility.campaign.params import load_simulation_criteria
    from kernels import batch

    required = ("case_id", "model", "record", "scale_factor", "irregularity_seed", "speed_kmh", "duration_s")
    missing = [c for c in required if c not in cases.columns]
    if missing:
        raise UserInputError(f"case table lacks column(s) {', '.join(missing)}")
    if len(cases) == 0:
        raise UserInputError("no cases to simulate")
    models = cases["model"].to_numpy(int)
    if np.any((models < 1) | (models > 5)):
        raise UserInputError("contact model must be 1, 2, 3, 4 or 5")
    if np.any(cases["scale_factor"].to_numpy(float) < 0):
        raise UserInputError("record scale factors must not be negative")
    if np.any(cases["duration_s"].to_numpy(float) <= 0) or np.any(cases["speed_kmh"].to_numpy(float) < 0):
        raise UserInputError("durations must be positive and speeds not negative")
    if not settings.dt_s > 0:
        raise UserInputError("the time step must be positive")
    init_backend(settings.arch, settings.threads)
    setup = _model_setup(settings, profile_pair)
    params, tables = setup["params"], setup["tables"]
    v = params.vehicle
    records, rec_index = _records(cases, settings.dt_s)
    car_length = 2 * (v["bogie_half_distance_m"] + v["wheelbase_half_m"])
    irr, irr_step = _irregularities(cases, settings, car_length)
    case_arrays = {
        "model": models,
        "speed_mps": cases["speed_kmh"].to_numpy(float) / 3.6,
        "duration_s": cases["duration_s"].to_numpy(float),
        "record": rec_index,
        "scale": cases["scale_factor"].to_numpy(float),
        "irr_ramp_m": np.full(len(cases), settings.irregularity_ramp_m),
    }
    ids = list(cases["case_id"].to_numpy(int))
    hist_rows = [ids.index(c) for c in history_case_ids if c in ids]
    static_name = _static_states_from_disk(setup)
    known = set(setup["static"])
    res = batch.run_batch(tables, params.vp, params.tp, case_arrays, records, irr, irr_step,
                          criteria=load_simulation_criteria(), dt=settings.dt_s,
                          chunk_steps=settings.chunk_steps, history_cases=hist_rows,
                          history_decimation=history_decimation, sim_overrides=sim_overrides,
                          progress=progress, threads=settings.threads,
                          arch=settings.arch, static_cache=setup["static"])
    if set(setup["static"]) - known:
        static_cache.save_static_states(static_name, setup["static"])
    table = peaks_table(res, ids, params.wheel_load_N)
    histories = {ids[r]: pd.DataFrame(h, columns=batch.HIST_CHANNELS) for r, h in res["histories"].items()}
    warm = dict(zip(ids, res["warm_search_fraction"].tolist()))
    samples = dict(zip(ids, res["samples_per_search"].tolist()))
    return SimulationResult(table=table, histories=histories, static=res["static"], warm_search_fraction=warm,
                            samples_per_search=samples)


#: contact-state fields of the leading wheelset that a history records as ``ws1_<field>``
#: (kernels.batch.HIST_CHANNELS): enough to redo its static contact solution at any recorded instant
POSE_FIELDS = HIST_POSE_FIELDS


def leading_wheelset_state(row) -> np.ndarray:
    """The contact state (kernels.contact_tables.STATE_FIELDS; rates and speed zero) of the leading
    wheelset at one recorded instant: ``row`` maps ``ws1_<field>`` channel names to values."""
    from kernels.contact_tables import S, zero_states

    state = zero_states(1)[0]
    for name in POSE_FIELDS:
        state[S[name]] = float(row[f"ws1_{name}"])
    return state


#: contact-patch fields that :func:`wheelset_contact_states` returns (kernels.contact_tables.C names)
PATCH_FIELDS = ("pos_y", "pos_z", "semi_axis_lateral", "contact_angle", "normal_force", "zone")


def wheelset_contact_states(settings, models, rows, profile_pair: tuple[str, str] = DEFAULT_PROFILES) -> dict:
    """The static contact solution of the leading wheelset at recorded instants, as plain arrays.

    ``rows[i]`` maps ``ws1_<field>`` pose channels (as :func:`leading_wheelset_state` reads them)
    of an instant simulated under ``models[i]``. Returns ``{(model, side): {"rail_y", "rail_z",
    "wheel_y", "wheel_z"`` (placed profiles, m), ``"rail_y0"`` (nominal rail centre, m),
    ``"patches"`` (one dict of :data:`PATCH_FIELDS` per contact, SI)``}}`` — what a report needs,
    so that it never calls a kernel itself.
    """
    from kernels import contact, contact_numpy
    from kernels.contact_tables import C, zero_states

    tables = _model_setup(settings, profile_pair)["tables"]
    states = zero_states(len(models))
    for i, row in enumerate(rows):
        states[i] = leading_wheelset_state(row)
    sol = contact.solve_static(tables, states, np.asarray(models, np.int32))
    out = {}
    for i, m in enumerate(models):
        for side in (0, 1):
            rail_y, rail_z, wheel_y, wheel_z = contact_numpy.placed_profiles(tables, states[i], side)
            patches = [{name: (int if name == "zone" else float)(sol["contacts"][i, side, j][C[name]])
                        for name in PATCH_FIELDS} for j in range(int(sol["counts"][i, side]))]
            out[(int(m), side)] = {"rail_y": rail_y, "rail_z": rail_z, "wheel_y": wheel_y, "wheel_z": wheel_z,
                                   "rail_y0": float(tables.rail_y0), "patches": patches}
    return out


def peaks_table(res: dict, case_ids, wheel_load_N: float) -> pd.DataFrame:
    """Kernel peaks -> the results-schema columns (SI converted to kN / mm at this edge)."""
    from kernels import batch

    from kernels.layout import PK_DPP, PK_FY, PK_FZ, PK_LIFT, PK_QP, sum_q_peak, wheel_peak

    pk = res["peaks"]
    out = {"case_id": np.asarray(case_ids, int)}
    for w, name in enumerate(WHEELS):
        out[f"max_qp_{name}"] = pk[:, wheel_peak(w, PK_QP)]
        out[f"max_dpp_{name}"] = pk[:, wheel_peak(w, PK_DPP)]
        out[f"max_fy_kN_{name}"] = pk[:, wheel_peak(w, PK_FY)] / 1e3
        out[f"max_fz_kN_{name}"] = pk[:, wheel_peak(w, PK_FZ)] / 1e3
        out[f"max_lift_mm_{name}"] = pk[:, wheel_peak(w, PK_LIFT)] * 1e3
    for k in range(4):
        out[f"max_sum_q_kN_ws{k + 1}"] = pk[:, sum_q_peak(k)] / 1e3
    df = pd.DataFrame(out)
    for prefix, overall in (("max_qp", "max_qp"), ("max_dpp", "max_dpp"), ("max_fy_kN", "max_fy_kN"),
                            ("max_fz_kN", "max_fz_kN"), ("max_lift_mm", "max_wheel_lift_mm")):
        df[overall] = df[[f"{prefix}_{w}" for w in WHEELS]].max(axis=1)
    df["max_sum_q_kN"] = df[[f"max_sum_q_kN_ws{k + 1}" for k in range(4)]].max(axis=1)
    df["max_contacts"] = res["max_contacts"].astype(int)
    df["derailed"] = res["status"] == batch.STATUS_DERAILED
    df["diverged"] = res["status"] == batch.STATUS_DIVERGED
    df["t_stop_s"] = res["t_stop"]
    return df


def simulate_cases(cases: pd.DataFrame, settings: SimulationSettings = SimulationSettings(), progress=None) -> pd.DataFrame:
    """The campaign runner's entry point: one results row per case (no histories)."""
    return run_cases(cases, settings, progress).table
