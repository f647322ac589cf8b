"""Accuracy of the contact search against a converged reference.

    python benchmarks/contact_accuracy.py [--duration-s 6] [--samples 2] [--reference-step-mm 0.05]
        [--check-step-mm 0.025] [--step-mm 0.5] [--decimation 10] [--threads N] [--no-dynamic] [--json]

**The reference** is the same contact search (kernels/contact_numpy.py, steps 1-8; seed Eqs. 1-9)
taken to convergence: the wheel profile sampled every ``--reference-step-mm`` (0.05 mm) instead of
the simulator's 0.5 mm, the rail as always every 0.05 mm (cubic Hermite on exact slopes), the same
parabolic refinement, fast scan on (the same contacts as the plain scan, checked here). Its
convergence is shown, not assumed: halving the step again (``--check-step-mm``) must change every
quantity by much less than the 0.5 mm scan's error, the fast and the plain scan must agree to the bit
at the reference step, and the Newton solves of the penetrations (2 vertical, 3 normal iterations)
are compared with 10 iterations each in the NumPy twin (largest change of delta must be below
1e-12 m: the kernels' iterations already meet the 1e-12 m tolerance, no tighter option is needed).

**The case** is validation case b (README "Validation"; seed §4.2): El Centro 1940 NS scaled to
PGA 0.3 g, 300 km/h, Models 1-4, irregularity samples 0 .. samples-1, shortened to ``--duration-s``
(El Centro's strong shaking is 1.5-10 s, PGA at 2.02 s).

Two measures:

1. **replay** (primary, per step): the leading wheelset's recorded poses (every ``--decimation``
   steps of the run with today's settings, both wheels) solved by ``kernels.contact.solve_static``
   with today's tables and with the reference tables; the same poses, so the errors are the
   search's alone. Per zone (tread / flange, by the reference's label): contact position on the
   wheel and on the rail, delta, K, F_N; per wheel: number of contacts, Q and P.
2. **dynamic** (second): the whole batch run with today's step under the warm scan and under the
   default search (tracked: it needs the previous step's choice, so only a run exercises it, not
   the replay's standalone poses), and with ``SimulationSettings(wheel_step_mm=reference)``; the
   case maxima of Q/P, dP/P, sum Q, Fz and lift, which include the trajectories' divergence, and
   how many cases' maxima differ in any bit between the scan and the default search.

Errors are reported as distributions (median, 90th and 99th percentile, max).
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

#: F_N (N) and delta (m) below which relative errors are not formed (a touching contact's
#: relative error says nothing); its absolute error is still counted
FN_REL_MIN_N = 1.0e3
DELTA_REL_MIN_M = 1.0e-6
#: per-contact quantities compared, with the unit and scale of their absolute error
CONTACT_QUANTITIES = (("x_wheel", "mm", 1e3), ("x_rail", "mm", 1e3), ("delta", "um", 1e6),
                      ("k", "rel", None), ("normal_force", "kN", 1e-3))
#: case maxima compared (fragility.campaign.schema columns)
MAXIMA = ("max_qp", "max_dpp", "max_sum_q_kN", "max_fz_kN", "max_wheel_lift_mm")
NEWTON_CHECK_ITERATIONS = (10, 10)


def case_b(duration_s: float, samples: int):
    """The case table of validation case b, shortened (fragility.validation.runs), Models 1-4: the
    NumPy twin the reference is checked with knows the Hertzian models only."""
    from fragility.validation.runs import ValidationPlan, case_table

    plan = ValidationPlan(groups=("b",), seismic_duration_s=duration_s, seismic_seeds=tuple(range(samples)),
                          models=(1, 2, 3, 4))
    plan.validate()
    return case_table(plan, {})


def run_dynamic(cases, wheel_step_mm: float, decimation: int, threads, search: str = "warm"):
    """One batch of ``cases`` with histories of every case under the contact search ``search``
    (fragility.campaign.settings.CONTACT_SEARCHES); (results table, histories, wall s)."""
    from fragility.campaign.settings import CONTACT_SEARCHES
    from fragility.campaign.simulation import SimulationSettings, run_cases

    cols = ["case_id", "model", "record", "scale_factor", "irregularity_seed", "speed_kmh", "duration_s"]
    t0 = time.time()
    settings = SimulationSettings(wheel_step_mm=wheel_step_mm, threads=threads, **CONTACT_SEARCHES[search])
    res = run_cases(cases[cols], settings, history_case_ids=list(cases["case_id"]), history_decimation=decimation)
    return res.table, res.histories, time.time() - t0


def contact_tables(wheel_step_mm: float, fast_scan: bool = True, coarse_zones: bool = False):
    """Contact tables of the simulator's LMA / CHN60 pair at a wheel step (mm); the spin radius
    is left nominal: the replayed states have no speed, so no creep."""
    from fragility.campaign.params import load_model_params
    from kernels.contact_tables import Assembly, build_tables

    r0 = load_model_params().vehicle["nominal_radius_m"]
    return build_tables(assembly=Assembly(nominal_radius_m=r0), wheel_step_mm=wheel_step_mm, fast_scan=fast_scan,
                        coarse_zones=coarse_zones)


def recorded_poses(histories: dict, cases):
    """States (kernels.contact_tables.STATE_FIELDS) of the leading wheelset at every recorded
    instant of every case, and the model each was simulated under."""
    from fragility.campaign.simulation import POSE_FIELDS
    from kernels.contact_tables import S, zero_states

    model_of = dict(zip(cases["case_id"], cases["model"]))
    states, models = [], []
    for case_id, h in histories.items():
        st = zero_states(len(h))
        for name in POSE_FIELDS:
            st[:, S[name]] = h[f"ws1_{name}"].to_numpy(float)
        states.append(st)
        models.append(np.full(len(h), int(model_of[case_id]), np.int32))
    return np.concatenate(states), np.concatenate(models)


def solve(tables, states, models, chunk: int = 20000) -> dict:
    """kernels.contact.solve_static in chunks (contacts, counts, totals)."""
    from kernels import contact

    parts = [contact.solve_static(tables, states[i:i + chunk], models[i:i + chunk])
             for i in range(0, len(states), chunk)]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def distribution(values) -> dict:
    """Median, 90th and 99th percentile and max of |values| (NaN-free), and their count."""
    v = np.abs(np.asarray(values, float))
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"n": 0, "median": None, "p90": None, "p99": None, "max": None}
    q = np.percentile(v, [50, 90, 99])
    return {"n": int(v.size), "median": float(q[0]), "p90": float(q[1]), "p99": float(q[2]), "max": float(v.max())}


def contact_errors(ref: dict, test: dict) -> dict:
    """Errors of ``test`` against ``ref`` (two solve() results on the same states).

    Contacts are paired slot by slot (lateral order) on wheels where both found the same number;
    each pair is filed under the reference's zone (0 tread, 1 flange). Returns per zone and
    quantity the distribution of the absolute error (unit in the name) and, for delta and F_N,
    of the relative error; per wheel the share with a different number of contacts and the
    distributions of the Q (lateral) and P (vertical) wheel-force errors (kN)."""
    from kernels.contact_tables import C

    same = ref["counts"] == test["counts"]
    out = {"wheels": int(same.size), "count_mismatch_share": float(1.0 - same.mean()),
           "count_mismatches": int((~same).sum())}
    rows = {0: {}, 1: {}}
    n_max = int(ref["counts"].max(initial=0))
    for slot in range(n_max):
        both = same & (ref["counts"] > slot)
        rc = ref["contacts"][:, :, slot][both]
        tc = test["contacts"][:, :, slot][both]
        for zone in (0, 1):
            z = rc[:, C["zone"]] == zone
            for name, unit, scale in CONTACT_QUANTITIES:
                r, t = rc[z, C[name]], tc[z, C[name]]
                if unit == "rel":
                    rows[zone].setdefault(f"{name}_rel", []).append((t - r) / r)
                    continue
                rows[zone].setdefault(f"{name}_{unit}", []).append((t - r) * scale)
                if name in ("delta", "normal_force"):
                    floor = DELTA_REL_MIN_M if name == "delta" else FN_REL_MIN_N
                    keep = r > floor
                    rows[zone].setdefault(f"{name}_rel", []).append((t[keep] - r[keep]) / r[keep])
    out["zones"] = {("tread", "flange")[z]: {k: distribution(np.concatenate(v)) for k, v in q.items()}
                    for z, q in rows.items()}
    wheels = ref["totals"][:, :2]
    wt = test["totals"][:, :2]
    out["wheel_Q_kN"] = distribution((wt[..., 1] - wheels[..., 1]).ravel() * 1e-3)
    out["wheel_P_kN"] = distribution((wt[..., 2] - wheels[..., 2]).ravel() * 1e-3)
    return out


def newton_check(tables, states, models, n_poses: int = 200) -> dict:
    """Largest change of the contacts (delta, position, F_N) when the NumPy twin's Newton solves run
    NEWTON_CHECK_ITERATIONS instead of the kernels' iterations, on ``n_poses`` evenly spread poses:
    how far today's penetration solves are converged at the reference step."""
    from kernels import contact_numpy

    idx = np.linspace(0, len(states) - 1, min(n_poses, len(states))).astype(int)
    worst = {"delta_m": 0.0, "x_wheel_m": 0.0, "normal_force_rel": 0.0, "contacts": 0, "count_mismatches": 0}
    for i in idx:
        a = contact_numpy.search_states(tables, states[i], models[i])[0]
        b = contact_numpy.search_states(tables, states[i], models[i], newton_iterations=NEWTON_CHECK_ITERATIONS)[0]
        for side in (0, 1):
            if len(a[side]) != len(b[side]):
                worst["count_mismatches"] += 1
                continue
            for p, q in zip(a[side], b[side]):
                worst["contacts"] += 1
                worst["delta_m"] = max(worst["delta_m"], abs(p["delta"] - q["delta"]))
                worst["x_wheel_m"] = max(worst["x_wheel_m"], abs(p["x_wheel"] - q["x_wheel"]))
                if q["normal_force"] > 0:
                    rel = abs(p["normal_force"] - q["normal_force"]) / q["normal_force"]
                    worst["normal_force_rel"] = max(worst["normal_force_rel"], rel)
    worst["poses"] = int(idx.size)
    return worst


def k_convergence(states, models, steps_mm, n_poses: int = 2000) -> dict:
    """Model 4's K against the wheel step: the relative difference of K (first contact of each wheel)
    at each step from K at the finest, on up to ``n_poses`` Model-4 poses. K depends on the step
    through the patch-averaged curvature (kernels/contact_numpy.py, step 8), whose cell-constant
    wheel curvature meets the R450 / 1:40 tangent point (x = 4.25 mm, docs/physics.md §1.2) at a
    phase that changes with the step: O(h), not monotone."""
    from kernels.contact_tables import C

    idx = np.nonzero(models == 4)[0]
    idx = idx[np.linspace(0, idx.size - 1, min(n_poses, idx.size)).astype(int)] if idx.size else idx
    sols = {h: solve(contact_tables(h), states[idx], models[idx]) for h in steps_mm}
    finest = sols[min(steps_mm)]
    held = (finest["counts"] > 0)
    out = {}
    for h, sol in sols.items():
        ok = held & (sol["counts"] > 0)
        k, k0 = sol["contacts"][:, :, 0, C["k"]][ok], finest["contacts"][:, :, 0, C["k"]][ok]
        out[f"{h:g}"] = distribution(k / k0 - 1.0)
    return out


def replay(histories, cases, step_mm: float, reference_mm: float, check_mm: float, k_steps_mm=()) -> dict:
    """The replay measure and the reference's convergence checks (module docstring)."""
    states, models = recorded_poses(histories, cases)
    ref_tables = contact_tables(reference_mm)
    t0 = time.time()
    ref = solve(ref_tables, states, models)
    ref_s = time.time() - t0
    t0 = time.time()
    today = solve(contact_tables(step_mm), states, models)
    today_s = time.time() - t0
    t0 = time.time()
    fast = solve(contact_tables(step_mm, coarse_zones=True), states, models)
    fast_s = time.time() - t0
    finer = solve(contact_tables(check_mm), states, models)
    plain = solve(contact_tables(reference_mm, fast_scan=False), states, models)
    same_bits = all(np.array_equal(ref[k], plain[k]) for k in ref)
    differ = np.zeros(len(states), bool)
    for k in today:
        a, b = today[k].reshape(len(states), -1), fast[k].reshape(len(states), -1)
        differ |= ~np.all((a == b) | (np.isnan(a) & np.isnan(b)), axis=1)
    return {"poses": int(len(states)), "wheels": int(2 * len(states)),
            "solve_s": {"today": today_s, "fast": fast_s, "reference": ref_s},
            "today_vs_reference": contact_errors(ref, today),
            "fast_vs_reference": contact_errors(ref, fast),
            "fast_poses_differing_from_scan": int(differ.sum()),
            "reference_vs_finer": contact_errors(finer, ref),
            "reference_fast_equals_plain_scan": bool(same_bits),
            "newton": newton_check(ref_tables, states, models),
            "model4_k_vs_finest_step": k_convergence(states, models, k_steps_mm) if k_steps_mm else {}}


def maxima_errors(ref_table, test_table) -> dict:
    """Per case and maximum: the relative error (absolute for lift, mm) of ``test`` against ``ref``,
    and its distribution over the cases."""
    r = ref_table.set_index("case_id")
    t = test_table.set_index("case_id").loc[r.index]
    out = {}
    for name in MAXIMA:
        rv, tv = r[name].to_numpy(float), t[name].to_numpy(float)
        err = tv - rv if name == "max_wheel_lift_mm" else (tv - rv) / rv
        out[name] = {"kind": "abs_mm" if name == "max_wheel_lift_mm" else "rel", **distribution(err),
                     "per_case": [float(e) for e in err], "reference": [float(v) for v in rv],
                     "today": [float(v) for v in tv]}
    out["max_contacts_differ"] = int((r["max_contacts"].to_numpy() != t["max_contacts"].to_numpy()).sum())
    return out


def _fmt(d: dict, scale: float = 1.0) -> str:
    if not d or d.get("n", 0) == 0:
        return "(none)"
    return "  ".join(f"{d[k] * scale:9.3g}" for k in ("median", "p90", "p99", "max")) + f"   n={d['n']}"


def _rows(e: dict):
    """(label, distribution) rows of one contact_errors() result."""
    for zone, q in e["zones"].items():
        for name, d in q.items():
            yield f"{zone:6s} {name}", d
    yield "wheel  Q_kN", e["wheel_Q_kN"]
    yield "wheel  P_kN", e["wheel_P_kN"]


def print_side_by_side(title: str, left: tuple, right: tuple) -> None:
    """Two error tables (label, contact_errors() result) of the same rows, side by side."""
    head = f"{'median':>9s}  {'p90':>9s}  {'p99':>9s}  {'max':>9s}"
    print(f"-- {title}")
    print(f"{'':34s}{left[0]:^42s}   | {right[0]:^42s}")
    print(f"{'':34s}{head}   | {head}")
    for (label, dl), (_l, dr) in zip(_rows(left[1]), _rows(right[1])):
        print(f"  {label:32s}{_fmt(dl):42s}   | {_fmt(dr)}")
    print(f"  {'wheels, another number of contacts':32s}{left[1]['count_mismatches']:>9d} of {left[1]['wheels']:<28d}"
          f"   | {right[1]['count_mismatches']:>9d} of {right[1]['wheels']}")


def print_replay(rep: dict) -> None:
    """The replay table: today's scan and the fast search against the reference, side by side, and
    the reference against the finer step."""
    print(f"replay: {rep['poses']} recorded poses of the leading wheelset ({rep['wheels']} wheels); solve "
          f"{rep['solve_s']['today']:.2f} s today (scan), {rep['solve_s']['fast']:.2f} s fast, "
          f"{rep['solve_s']['reference']:.2f} s reference")
    print_side_by_side("error against the reference", ("scan (0.5 mm)", rep["today_vs_reference"]),
                       ("fast (0.5 mm, coarse zones)", rep["fast_vs_reference"]))
    print(f"  poses where fast and scan differ in any bit: {rep['fast_poses_differing_from_scan']} of {rep['poses']}")
    e = rep["reference_vs_finer"]
    print(f"-- reference vs half its step: wheels with another number of contacts {e['count_mismatches']} of "
          f"{e['wheels']}")
    for label, d in _rows(e):
        print(f"  {label:32s}{_fmt(d)}")
    n = rep["newton"]
    print(f"reference fast scan = plain scan (bits): {rep['reference_fast_equals_plain_scan']}; Newton "
          f"{NEWTON_CHECK_ITERATIONS} against the kernels' iterations on {n['poses']} poses ({n['contacts']} "
          f"contacts): max |d delta| {n['delta_m']:.2e} m, |d x| {n['x_wheel_m']:.2e} m, F_N rel "
          f"{n['normal_force_rel']:.2e}, count mismatches {n['count_mismatches']}")
    if rep["model4_k_vs_finest_step"]:
        print("Model 4 K, relative difference from the finest step (patch-averaged curvature):")
        for h, d in rep["model4_k_vs_finest_step"].items():
            print(f"  step {h:>8s} mm {'':18s}{_fmt(d)}")


def print_dynamic(dyn: dict) -> None:
    w = dyn["wall_s"]
    name = dyn["default_search"]
    print(f"dynamic: {dyn['cases']} cases run with today's step, scan ({w['today']:.0f} s) and the default "
          f"{name} search ({w['default']:.0f} s), and the reference step ({w['reference']:.0f} s); case maxima, "
          "error against the reference")
    head = f"{'median':>9s}  {'p90':>9s}  {'p99':>9s}  {'max':>9s}"
    print(f"{'':34s}{'scan':^42s}   | {name:^42s}")
    print(f"{'':34s}{head}   | {head}")
    for q in MAXIMA:
        d, f = dyn["maxima"][q], dyn["maxima_default"][q]
        print(f"  {q:18s} {d['kind']:13s}{_fmt(d):42s}   | {_fmt(f)}")
    print(f"  cases whose largest number of contacts differs: {dyn['maxima']['max_contacts_differ']} (scan), "
          f"{dyn['maxima_default']['max_contacts_differ']} ({name})")
    print(f"  cases whose maxima differ in any bit between scan and {name}: {dyn['cases_differing_from_scan']} "
          f"of {dyn['cases']}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=6.0)
    ap.add_argument("--samples", type=int, default=2, help="irregularity samples 0 .. N-1 (case b: 4)")
    ap.add_argument("--step-mm", type=float, default=0.5, help="today's wheel step (SimulationSettings)")
    ap.add_argument("--reference-step-mm", type=float, default=0.05)
    ap.add_argument("--check-step-mm", type=float, default=None, help="default: half the reference step")
    ap.add_argument("--decimation", type=int, default=10, help="steps between recorded poses")
    ap.add_argument("--k-steps-mm", default="0.5,0.2,0.1,0.05,0.025,0.0125,0.00625",
                    help="wheel steps of the Model 4 K study (comma list; empty: none)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--no-dynamic", action="store_true", help="replay only (one run, today's step)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    check = args.check_step_mm if args.check_step_mm is not None else 0.5 * args.reference_step_mm

    from fragility.campaign.simulation import init_backend

    init_backend("cpu", args.threads)
    cases = case_b(args.duration_s, args.samples)
    table, histories, wall_today = run_dynamic(cases, args.step_mm, args.decimation, args.threads, "warm")
    out = {"date": time.strftime("%Y-%m-%d %H:%M:%S"), "duration_s": args.duration_s, "samples": args.samples,
           "step_mm": args.step_mm, "reference_step_mm": args.reference_step_mm, "check_step_mm": check,
           "decimation": args.decimation,
           "replay": replay(histories, cases, args.step_mm, args.reference_step_mm, check,
                            [float(v) for v in args.k_steps_mm.split(",") if v.strip()])}
    if not args.no_dynamic:
        from fragility.campaign.settings import DEFAULT_CONTACT_SEARCH

        new_table, _h, wall_new = run_dynamic(cases, args.step_mm, args.decimation, args.threads,
                                              DEFAULT_CONTACT_SEARCH)
        ref_table, _h, wall_ref = run_dynamic(cases, args.reference_step_mm, args.decimation, args.threads)
        num = [c for c in table.columns if c.startswith("max_")]
        differ = (new_table.set_index("case_id")[num] != table.set_index("case_id")[num]).any(axis=1)
        out["dynamic"] = {"cases": int(len(cases)), "default_search": DEFAULT_CONTACT_SEARCH,
                          "wall_s": {"today": wall_today, "default": wall_new, "reference": wall_ref},
                          "maxima": maxima_errors(ref_table, table),
                          "maxima_default": maxima_errors(ref_table, new_table),
                          "cases_differing_from_scan": int(differ.sum())}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"contact search accuracy, validation case b shortened: El Centro NS 0.3 g, 300 km/h, Models 1-4, "
          f"samples 0..{args.samples - 1}, {args.duration_s:g} s; today {args.step_mm:g} mm, reference "
          f"{args.reference_step_mm:g} mm, check {check:g} mm")
    print_replay(out["replay"])
    if "dynamic" in out:
        print_dynamic(out["dynamic"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
