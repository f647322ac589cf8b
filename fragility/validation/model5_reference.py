"""How far each of Models 1–4 lies from Model 5 (Kik–Piotrowski, docs/physics.md §13) on the
seed's El Centro case (case b: El Centro NS at 0.3 g, 300 km/h), for each profile pair of
:mod:`fragility.validation.profile_pairs`.

Every pair x model x irregularity sample runs in one batch; per pair and Model k = 1–4 the table
gives the median over the samples of the relative difference (M_k − M_5) / M_5 of the case maxima
of Q/P, ΔP/P and ΣQ (TB 10761-2013, the fragility indices), and the largest flange-region normal
force (zone 2, over wheels and time) of Model k beside Model 5's. A case that derails under either
model of a pair of cases is left out of that comparison (its maxima are the derailment's).

Model 5 is the better contact law where Hertz does not hold (conformal flange patches, arc joints),
not a measurement: the table says how much the choice among the Hertzian models 1–4 moves the
answer against it, not which model is right.

Run as ``python -m fragility.validation.model5_reference [--seeds N] [--duration-s T] [--json]``;
the README's table of Models 1–4 against Model 5 comes from it.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd

from fragility.validation.profile_pairs import DEFAULT_PAIRS, case_b_cases
from fragility.validation.study_cli import pair_study_parser, print_study

MODELS = (1, 2, 3, 4, 5)
#: the case maxima compared, as result columns
INDICES = ("max_qp", "max_dpp", "max_sum_q_kN")


def flange_fn_kN(history: pd.DataFrame) -> float:
    """Largest flange-region (zone 2) normal force of one case, over wheels and time (kN)."""
    from fragility.validation.metrics import zone_columns

    return float(history[zone_columns("fn", 2)].to_numpy().max()) / 1e3


def run_table(pairs, seeds, duration_s: float) -> pd.DataFrame:
    """One row per case: pair, model, seed, derailed, the INDICES and the flange-region F_N."""
    from fragility.campaign.simulation import SimulationSettings, run_cases

    cases = case_b_cases(pairs, seeds, duration_s, models=MODELS)
    res = run_cases(cases, SimulationSettings(), history_case_ids=list(cases["case_id"]))
    table = cases.merge(res.table[["case_id", "derailed", *INDICES]], on="case_id")
    table["flange_fn_kN"] = [flange_fn_kN(res.histories[c]) for c in table["case_id"]]
    return table


def against_model5(table: pd.DataFrame) -> pd.DataFrame:
    """Per pair and Model k = 1-4: median relative differences to Model 5 and flange F_N maxima."""
    out = []
    for (w, r), sub in table.groupby(["wheel_profile", "rail_profile"], sort=False):
        ref = sub[sub["model"] == 5].set_index("irregularity_seed")
        for m in MODELS[:-1]:
            mine = sub[sub["model"] == m].set_index("irregularity_seed")
            both = mine.index[~mine["derailed"] & ~ref.loc[mine.index, "derailed"]]
            row = {"wheel": w, "rail": r, "model": m, "samples": len(both)}
            for q in INDICES:
                rel = (mine.loc[both, q] - ref.loc[both, q]) / ref.loc[both, q]
                row[f"{q}_vs_m5"] = float(np.median(rel)) if len(both) else float("nan")
            row["flange_fn_kN"] = float(mine.loc[both, "flange_fn_kN"].max()) if len(both) else float("nan")
            row["flange_fn_kN_m5"] = float(ref.loc[both, "flange_fn_kN"].max()) if len(both) else float("nan")
            out.append(row)
    return pd.DataFrame(out)


def markdown(rows: pd.DataFrame) -> str:
    """The README's table: one row per pair and model."""
    lines = ["| pair | model | Q/P vs M5 | ΔP/P vs M5 | ΣQ vs M5 | flange F_N, model / M5 (kN) | samples |",
             "|---|---|---|---|---|---|---|"]
    for r in rows.to_dict("records"):
        if r["samples"] == 0:            # every sample derailed under Model k or Model 5: nothing to compare
            cells = " | ".join(["—"] * (len(INDICES) + 1))
            count = f"0 (every sample derails under Model {r['model']} or 5)"
        else:
            cells = " | ".join([*(f"{100 * r[f'{q}_vs_m5']:+.1f} %" for q in INDICES),
                                f"{r['flange_fn_kN']:.1f} / {r['flange_fn_kN_m5']:.1f}"])
            count = str(r["samples"])
        lines.append(f"| {r['wheel']}/{r['rail']} | {r['model']} | {cells} | {count} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    args = pair_study_parser(__doc__.split("\n\n")[0]).parse_args(argv)
    if args.seeds < 1 or not args.duration_s > 0:
        print("model5_reference: --seeds must be at least 1 and --duration-s positive", file=sys.stderr)
        return 2
    t0 = time.time()
    rows = against_model5(run_table(DEFAULT_PAIRS, range(args.seeds), args.duration_s))
    return print_study(args.json, {"rows": rows.to_dict("records")}, markdown(rows),
                       f"{len(DEFAULT_PAIRS)} pairs x {len(MODELS)} models x {args.seeds} samples x "
                       f"{args.duration_s:g} s", t0)


if __name__ == "__main__":
    sys.exit(main())
