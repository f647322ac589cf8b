"""Which wheel/rail profile pairs make the contact model matter: a static contact map and the
El Centro case of the validation (case b) per pair.

For each pair (default: LMA and LMB on CHN60 and 60N):

* **static** (a rigid wheelset swept laterally, :mod:`fragility.profiles.geometry`): the lateral
  shifts at which a wheel has two contact zones (a second point within 0.01 mm of its rail), the
  contact jumps and the equivalent conicity at 3 mm (EN 15302:2008+A1:2010, harmonic
  linearisation);
* **dynamic** (seed §4.2: El Centro NS at 0.3 g, 300 km/h, Models 1–4, the same irregularity
  samples for every pair and model): the ranges of Δ12, Δ23 and Δ34, the relative differences
  of the wheel-force maxima between neighbouring models (seed §4.2.1, Fig. 18;
  :func:`fragility.validation.metrics.delta_ranges`), and the largest number of simultaneous
  contact patches on one wheel per model (two-point contact in the dynamics: 2 or more).

Run as ``python -m fragility.validation.profile_pairs [--seeds N] [--duration-s T] [--json]``;
the README's table of profile pairs comes from it.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import pandas as pd

from fragility.validation.study_cli import pair_study_parser, print_study

DEFAULT_PAIRS = (("lma", "chn60"), ("lma", "60n"), ("lmb", "chn60"), ("lmb", "60n"))
MODELS = (1, 2, 3, 4)


def two_zone_ranges(y_mm: np.ndarray, zones: np.ndarray) -> list[tuple[float, float]]:
    """The intervals of y (mm) over which ``zones`` (per y, the larger of the two wheels) is >= 2."""
    ranges, start = [], None
    for y, z in zip(y_mm, zones):
        if z >= 2 and start is None:
            start = y
        if z < 2 and start is not None:
            ranges.append((float(start), float(prev)))
            start = None
        prev = y
    if start is not None:
        ranges.append((float(start), float(y_mm[-1])))
    return ranges


def static_map(wheel: str, rail: str, step_mm: float = 0.1) -> dict:
    """Two-zone ranges, jumps and conicity of one pair (rigid sweep over ±15 mm)."""
    from fragility.profiles.geometry import GeometryRequest, compute_geometry

    geo = compute_geometry(GeometryRequest(wheel_profile=wheel, rail_profile=rail, step_mm=step_mm))
    rows = pd.DataFrame(geo["rows"])
    zones = np.maximum(rows["zones_left"].to_numpy(int), rows["zones_right"].to_numpy(int))
    return {"two_zone_ranges_mm": two_zone_ranges(rows["y_mm"].to_numpy(float), zones),
            "jumps_y_mm": sorted({round(float(j["y_at_mm"]), 2) for j in geo["jumps"]}),
            "equivalent_conicity_3mm": float(geo["equivalent_conicity_3mm"])}


def case_b_cases(pairs, seeds, duration_s: float, pga_g: float = 0.3, speed_kmh: float = 300.0,
                 models=MODELS) -> pd.DataFrame:
    """The case table: every pair x model x irregularity seed on El Centro NS at ``pga_g``."""
    from fragility.records.io import load_record

    scale = pga_g / load_record("elcentro_1940_ns").pga_g
    rows = [{"model": m, "record": "elcentro_1940_ns", "scale_factor": scale, "irregularity_seed": int(s),
             "speed_kmh": speed_kmh, "duration_s": duration_s, "wheel_profile": w, "rail_profile": r}
            for w, r in pairs for s in seeds for m in models]
    return pd.DataFrame(rows).reset_index(names="case_id")


def dynamic_summary(pairs, seeds, duration_s: float) -> pd.DataFrame:
    """Per pair: Δ12, Δ23, Δ34 ranges and each model's largest number of contact patches."""
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from fragility.validation.metrics import delta_ranges

    cases = case_b_cases(pairs, seeds, duration_s)
    peaks = run_cases(cases, SimulationSettings()).table
    table = cases.merge(peaks, on="case_id")
    out = []
    for (w, r), sub in table.groupby(["wheel_profile", "rail_profile"], sort=False):
        row = {"wheel": w, "rail": r, "n_cases_per_model": len(seeds)}
        row.update({f"derailed_m{m}": int(sub.loc[sub["model"] == m, "derailed"].sum()) for m in MODELS})
        for name, (lo, hi) in delta_ranges(sub).items():
            row[name] = (lo, hi)
        row.update({f"max_contacts_m{m}": int(sub.loc[sub["model"] == m, "max_contacts"].max()) for m in MODELS})
        out.append(row)
    return pd.DataFrame(out)


def _fmt_range(lo_hi) -> str:
    """A Δ range in per cent; "—" where no pair of cases survived (a model derailed in every sample)."""
    if lo_hi is None or not all(np.isfinite(lo_hi)):
        return "—"
    lo, hi = lo_hi
    return f"{100 * lo:+.1f} … {100 * hi:+.1f} %"


def markdown(static: dict, dynamic: pd.DataFrame) -> str:
    """The table of the README: one row per pair."""
    lines = ["| pair | two zones (static, y mm) | jumps (y mm) | γe(3 mm) | Δ12 | Δ23 | Δ34 | patches M1–M4 | derailed M1–M4 |",
             "|---|---|---|---|---|---|---|---|---|"]
    for row in dynamic.to_dict("records"):
        s = static[(row["wheel"], row["rail"])]
        zones = ", ".join(f"{a:+.1f}…{b:+.1f}" for a, b in s["two_zone_ranges_mm"]) or "none"
        jumps = ", ".join(f"{y:+.2f}" for y in s["jumps_y_mm"]) or "none"
        patches = "/".join(str(row[f"max_contacts_m{m}"]) for m in MODELS)
        derailed = "/".join(f"{row[f'derailed_m{m}']}" for m in MODELS) + f" of {row['n_cases_per_model']}"
        lines.append(f"| {row['wheel']}/{row['rail']} | {zones} | {jumps} | {s['equivalent_conicity_3mm']:.4f} | "
                     f"{_fmt_range(row.get('Delta12'))} | {_fmt_range(row.get('Delta23'))} | "
                     f"{_fmt_range(row.get('Delta34'))} | {patches} | {derailed} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = pair_study_parser(__doc__.split("\n\n")[0])
    p.add_argument("--out", default=None, help="also write the per-pair dynamic rows to this JSON file")
    args = p.parse_args(argv)
    t0 = time.time()
    static = {pair: static_map(*pair) for pair in DEFAULT_PAIRS}
    dynamic = dynamic_summary(DEFAULT_PAIRS, range(args.seeds), args.duration_s)
    if args.out:
        dynamic.to_json(args.out, orient="records", indent=1)
    return print_study(args.json, {"static": [{"wheel": w, "rail": r, **v} for (w, r), v in static.items()],
                                   "dynamic": dynamic.to_dict("records")}, markdown(static, dynamic),
                       f"{len(DEFAULT_PAIRS)} pairs x {len(MODELS)} models x {args.seeds} samples x "
                       f"{args.duration_s:g} s", t0)


if __name__ == "__main__":
    sys.exit(main())
