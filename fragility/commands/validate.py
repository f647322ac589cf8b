"""``fragility validate``: reproduce the seed's comparisons (§4, Table 3) and the Nishimura sine cases (§5).

    fragility validate [--out DIR] [--json] [--samples N] [--seismic-duration-s T] [--models 1,2,3,4,5] [--threads N]

Only the standard library is imported at module level; ``run`` imports the implementation
(:mod:`fragility.validation.report`).
"""

from __future__ import annotations

import argparse

HELP = ("validation against the seed paper: Models 1-4 (and Model 5, the non-Hertzian reference) under ordinary "
        "running and El Centro 0.3 g, Nishimura sine cases")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", default=None,
                        help="report folder (default reports/validation); replaced whole")
    parser.add_argument("--json", action="store_true", help="print one JSON object with every compared quantity")
    parser.add_argument("--samples", type=int, default=4, metavar="N",
                        help="irregularity samples of the El Centro case (default 4; seeds 0..N-1)")
    parser.add_argument("--seismic-duration-s", type=float, default=12.0, metavar="T",
                        help="simulated time of each El Centro case, s (default 12)")
    parser.add_argument("--models", default="1,2,3,4,5", metavar="1,2,3,4,5",
                        help="contact models of the ordinary-running and El Centro cases, comma-separated, at least "
                             "one of the seed's 1-4 (default 1,2,3,4,5; 1,2,3,4 reruns the seed's set alone; the "
                             "sine cases run Model 4)")
    parser.add_argument("--threads", type=int, default=None, metavar="N", help="Taichi CPU threads (default: all)")


def run(args) -> int:
    import math
    import sys

    from fragility.errors import UserInputError

    if args.samples < 1:
        raise UserInputError("--samples must be at least 1")
    if not (math.isfinite(args.seismic_duration_s) and args.seismic_duration_s > 0):
        raise UserInputError("--seismic-duration-s must be positive")
    if args.threads is not None and args.threads < 1:
        raise UserInputError("--threads must be at least 1")
    from fragility.jsonout import print_json
    from fragility.validation.report import validate
    from fragility.validation.runs import ValidationPlan, parse_models

    plan = ValidationPlan(seismic_seeds=tuple(range(args.samples)), seismic_duration_s=args.seismic_duration_s,
                          threads=args.threads, models=parse_models(args.models))

    def progress(fraction, simulated_s):
        sys.stderr.write(f"\rvalidate: {fraction:6.1%} ({simulated_s:.1f} s simulated)")
        sys.stderr.flush()

    summary = validate(args.out, plan, progress=progress)
    sys.stderr.write("\n")
    if args.json:
        print_json(summary)
    else:
        rows = summary["quantities"]
        n_large = sum(r["large_gap"] for r in rows)
        print(f"validation report: {summary['out']}/validation.md  ({len(rows)} quantities, {n_large} gaps > 20 %, "
              f"{summary['wall_s']:.0f} s)")
        for r in rows:
            rd = r["relative_difference"]
            gap = "" if rd is None else f"{rd:+.1%}"
            print(f"  {r['name'][:70]:<70} {str(r['computed'])[:24]:>24}  seed {str(r['seed'])[:24]:<24} {gap}")
        ref = summary["model5_reference"]["rows"]
        if ref:
            print("against Model 5 (the non-Hertzian reference, not a published value): (M_k - M_5)/M_5")
        for r in ref:
            rd = r["relative_difference"]
            gap = "-" if rd is None else f"{rd:+.1%}"
            print(f"  case {r['case']}: {r['quantity'][:56]:<56} Model {r['model']} {gap:>8}")
    return 0
