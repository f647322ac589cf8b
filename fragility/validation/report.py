"""``fragility validate``: run the validation cases, compare with the seed, write the report.

:func:`validate` checks its inputs, simulates (:mod:`fragility.validation.runs`), computes every
compared quantity (:mod:`fragility.validation.quantities`) and writes, into a temporary folder
moved into place at the end (nothing half-written on error):

* ``validation.md`` — each computed quantity beside the seed's, the gap, and why where it is > 20 %;
  then Models 1–4 against Model 5, the non-Hertzian reference (:mod:`fragility.validation.model5_rows`);
* ``validation.json`` — the same rows (``quantities``, ``model5_reference``) and the run's details;
* ``comparison.csv`` — the rows as a table (column ``reference``: seed paper or Model 5);
* ``fig_*.png`` — the figures of :mod:`fragility.validation.figures`.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path

from fragility.files import staged_folder
from fragility.errors import UserInputError
from fragility.validation.comparison import (
    GAP_THRESHOLD,
    missing_explanations,
    to_frame,
    to_markdown,
)
from fragility.validation import model5_rows
from fragility.validation.runs import ValidationPlan, run_validation

DEFAULT_OUT = Path("reports") / "validation"
VEHICLE, TRACK = "crh2", "crts2"
MARKER = "validation.json"


def check_out(out: Path) -> None:
    """Refuse an ``--out`` that is a file, or a non-empty folder that is not a validation report."""
    if out.exists():
        if not out.is_dir():
            raise UserInputError(f"--out {out}: exists and is not a directory")
        if any(out.iterdir()) and not (out / MARKER).is_file():
            raise UserInputError(f"--out {out}: the directory is not empty and is not a validation report; "
                                 "choose another --out")
    parent = out.resolve().parent
    if parent.exists() and not os.access(parent, os.W_OK):
        raise UserInputError(f"--out {out}: cannot write in {parent}")


def _limits() -> dict:
    from fragility.stats.limit_states import load_limits

    shipped = load_limits()
    return {shipped[k].column: float(shipped[k].limit) for k in ("qp", "dpp", "sum_q")}


def _jsonable(obj):
    from fragility.jsonout import to_jsonable

    return to_jsonable(obj)


def _markdown(result: dict, plan: ValidationPlan, files: list[str]) -> str:
    from fragility.tables import to_markdown as df_markdown

    rows = result["rows"]
    n_large = sum(r.large_gap for r in rows)
    groups = list(dict.fromkeys(r.group for r in rows))
    models = _models_text(plan)
    parts = [
        "# Validation against the seed paper (§4, §5, Table 3, Figs. 13–18) and Nishimura et al. 2009",
        "",
        (f"Cases: (a) ordinary running, {plan.speed_kmh:g} km/h, TB/T 3352-2014 irregularities, {models}, "
        f"{plan.ordinary_duration_s:g} s; (b) El Centro 1940 NS scaled to PGA {plan.pga_g:g} g, {plan.speed_kmh:g} km/h, "
        f"{models}, irregularity samples {', '.join(str(s) for s in plan.seismic_seeds)}, {plan.seismic_duration_s:g} s; "
        f"(c) five-cycle lateral sine excitation (one-period cosine ramps, fragility/records/sine.py), Model 4, "
        f"no irregularities, {plan.sine_speed_kmh:g} km/h (a shaking-table vehicle standing still: the standstill "
        f"tangential law, docs/physics.md §7.5). {plan.case_seconds:.0f} simulated case-seconds, dt = {plan.dt_s:g} s, "
        f"wall time {result['wall_s']:.0f} s."),
        "",
        (f"Gap = (computed − seed)/|seed|. {n_large} of {len(rows)} rows differ by more than {GAP_THRESHOLD:.0%}; "
         "each says why. Seed values that rest on the seed's curvature-sign slip are quoted as printed. The seed "
         "rows are Models 1–4 only; Model 5, which the seed does not have, has its own section below."),
        "",
    ]
    for g in groups:
        parts += [f"## {g}", "", to_markdown([r for r in rows if r.group == g]), ""]
    parts += ["## Table 3 indices per model (case b)", "", df_markdown(_flat(result["table3"]).round(4)), "",
              "## Flange-region maxima per sample (case b)", "",
              df_markdown(result["flange_per_sample_frame"].round(4)), ""]
    parts += _two_point_markdown(result["two_point"])
    parts += model5_rows.to_markdown(result["model5_rows"])
    parts += ["## Figures", ""]
    parts += [f"![{f}]({f})" for f in files if f.endswith(".png")]
    return "\n".join(parts) + "\n"


def _models_text(plan: ValidationPlan) -> str:
    """"Models 1–4 and Model 5 (the non-Hertzian reference)" or the subset run."""
    seed = [m for m in sorted(plan.models) if m != 5]
    text = ("Models 1–4" if seed == [1, 2, 3, 4] else
            ("Model " if len(seed) == 1 else "Models ") + ", ".join(map(str, seed)))
    if 5 not in plan.models:
        return text
    only = "" if plan.model5_seeds is None else f" on samples {', '.join(map(str, plan.model5_seeds))} of case b"
    return text + f" and Model 5 (the non-Hertzian reference{only})"


def _comparison_csv(result: dict):
    """The seed rows and the Model 5 rows in one table (``reference``: which value the gap is taken against)."""
    import pandas as pd

    seed = to_frame(result["rows"]).assign(reference="seed paper", model5=None)
    m5 = model5_rows.to_frame(result["model5_rows"])
    return pd.concat([seed, m5], ignore_index=True) if len(m5) else seed


def _two_point_json(two):
    if two is None:
        return None
    return {"summary": two["summary"], "per_model": two["per_model"].to_dict(orient="records"),
            "map": two["map"].to_dict(orient="records"), "identical_states": two["identical_states"]}


def _two_point_markdown(two) -> list[str]:
    from fragility.tables import to_markdown as df_markdown

    if two is None:
        return []
    zone_map = two["map"].assign(y_two_zones_mm=two["map"]["y_two_zones_mm"].map(
        lambda ys: ", ".join(f"{y:g}" for y in ys) if len(ys) else "none"))
    return ["## Two-point contact (case b): how close the flange contacts came", "",
            ("Every recorded instant where a wheel of the leading wheelset carries flange-region force, replayed "
             "in the NumPy contact twin (fragility/validation/flange_replay.py): the approach (deepest vertical "
             "penetration), the share of instants in which the tread-side and flange-root regions both penetrate "
             "but are joined into one zone (ΔZ < 0 between them: the hump of the gap lies below the approach), "
             "that hump's height above the deepest point, and the width of the zone on the wheel profile "
             "(medians)."), "",
            df_markdown(two["per_model"].round(4)), "",
            ("Where two separate zones can exist at all (zero yaw, rail not displaced; left wheel): lateral "
             "displacements at which the wheel holds at least two zones, per wheelset roll, rail roll and "
             "approach, on a 0.05 mm grid from 6 to 12.5 mm."), "",
            df_markdown(zone_map.round(4)), "",
            "## Models 2–4 on identical flange poses (case b)", "",
            ("The same recorded flange poses replayed under each model's rule in the NumPy twin (no dynamics "
             "in between): the flange-zone normal force of Model 2 (δ = δz / cos θ, seed Eq. 4) against Model 3 "
             "(δ = δn, Eq. 3), and the seed's Δ23 = F2/F3 − 1 and Δ34 = F3/F4 − 1 (Model 4: Hertz K, "
             "Eq. 8)."), "",
            df_markdown(_identical_frame(two["identical_states"])), ""]


def _identical_frame(same: dict):
    import pandas as pd

    def fmt(v):
        return " – ".join(f"{x:.3g}" for x in v) if isinstance(v, list) else f"{v:.4g}"

    return pd.DataFrame({"quantity": list(same), "value": [fmt(v) for v in same.values()]})


def _flat(table3):
    """Table 3 frame with one header row: ``model``, ``<statistic> <index>``."""
    flat = table3.copy()
    flat.columns = [f"{stat} {col}" for stat, col in flat.columns]
    return flat.reset_index()


def validate(out=None, plan: ValidationPlan | None = None, progress=None) -> dict:
    """Run the validation and write its report to ``out`` (default reports/validation); the JSON summary."""
    plan = plan if plan is not None else ValidationPlan()
    out = Path(out) if out is not None else DEFAULT_OUT
    check_out(out)
    plan.validate()
    t0 = time.time()
    runs = run_validation(plan, progress=progress)
    return write_report(runs, plan, out, t0)


def write_report(runs, plan: ValidationPlan, out: Path, t0: float) -> dict:
    """Compare ``runs`` with the seed and write the report folder ``out`` atomically; the JSON summary."""
    import pandas as pd

    from fragility.campaign.params import load_model_params
    from fragility.report.plots import save_figure
    from fragility.validation import figures
    from fragility.validation.flange_replay import replay_tables
    from fragility.validation.quantities import compared_quantities
    from fragility.validation.stiffness import stiffness_rows

    out = Path(out)
    limits = _limits()
    params = load_model_params(VEHICLE, TRACK)
    result = compared_quantities(runs, limits, params.vehicle, stiffness_rows(plan.models))
    result["wall_s"] = time.time() - t0
    result["flange_per_sample_frame"] = pd.DataFrame(result["flange_per_sample"])
    lacking = missing_explanations(result["rows"])
    if lacking:  # a programming error: every large gap is explained where the row is made
        raise RuntimeError("gaps without an explanation: " + ", ".join(r.name for r in lacking))
    with staged_folder(out) as tmp:
        files = []
        for stem, fig in (("fig_stiffness_tread", figures.stiffness_figure(runs)),
                          ("fig_flange_region", figures.flange_figure(runs)),
                          ("fig_table3", figures.table3_figure(runs, limits)),
                          ("fig_sine_cases", figures.sine_figure(runs)),
                          ("fig_flange_contact_state",
                           figures.flange_state_figure(runs, replay_tables(params.vehicle)))):
            files += [p.name for p in save_figure(fig, tmp / stem, ("png",))]
        _comparison_csv(result).to_csv(tmp / "comparison.csv", index=False)
        files.append("comparison.csv")
        cases = runs.table.assign(record=runs.table["record"].map(lambda r: Path(str(r)).name))
        summary = {
            "out": str(out), "wall_s": result["wall_s"], "simulation_wall_s": runs.wall_s,
            "case_seconds": plan.case_seconds, "plan": asdict(plan), "gap_threshold": GAP_THRESHOLD,
            "quantities": [r.to_dict() for r in result["rows"]],
            "model5_reference": {"note": model5_rows.NOTE, "formula": "(M_k - M_5) / M_5",
                                 "rows": [r.to_dict() for r in result["model5_rows"]]},
            "verdicts": result["verdicts"].to_dict(orient="records"),
            "delta_ranges": result["delta_ranges"], "sine_cases": result["sine_cases"],
            "flange_region_per_sample": result["flange_per_sample"],
            "two_point": _two_point_json(result["two_point"]),
            "cases": cases.to_dict(orient="records"),
            "files": sorted(files + ["validation.md", MARKER]),
        }
        (tmp / "validation.md").write_text(_markdown(result, plan, files), encoding="utf-8")
        (tmp / MARKER).write_text(json.dumps(_jsonable(summary), indent=2), encoding="utf-8")
    return summary
