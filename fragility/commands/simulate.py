"""``fragility simulate``: one case per contact model on the same record and track, with time histories."""

from fragility.campaign.settings import CONTACT_SEARCHES, DEFAULT_CONTACT_SEARCH
from fragility.commands._args import contact_model

HELP = "simulate one case per contact model (same record, irregularity sample and speed) with time histories"



def add_arguments(p) -> None:
    p.add_argument("--model", type=contact_model, nargs="+", default=[1, 2, 3, 4],
                   help="contact models 1-5 (default 1 2 3 4; 5: Kik-Piotrowski, docs/physics.md §13)")
    p.add_argument("--record", default=None, help="shipped record name or record file; none: ordinary running")
    p.add_argument("--pga-g", type=float, default=None, help="scale the record to this PGA, g (0: no ground motion)")
    p.add_argument("--speed-kmh", type=float, default=300.0)
    p.add_argument("--duration-s", type=float, default=2.0)
    p.add_argument("--seed", type=int, default=0, help="seed of the track irregularity sample")
    p.add_argument("--spectrum", default="chinese_ballastless",
                   help="irregularity spectrum: chinese_ballastless (TB/T 3352-2014, default), german_low, german_high")
    p.add_argument("--dt-s", type=float, default=1e-4, help="time step, s")
    p.add_argument("--decimation", type=int, default=10, help="keep every n-th step in the time histories")
    p.add_argument("--wheel-profile", default="lma", help="shipped wheel profile (lma, lmb, lmb10, xp55) or a file")
    p.add_argument("--rail-profile", default="chn60", help="shipped rail profile (chn60, 60n, 60d) or a file")
    p.add_argument("--arch", choices=("cpu", "cuda"), default="cpu", help="Taichi backend (default cpu)")
    p.add_argument("--contact-search", choices=tuple(CONTACT_SEARCHES), default=DEFAULT_CONTACT_SEARCH,
                   help=f"contact search: {', '.join(CONTACT_SEARCHES)} (default {DEFAULT_CONTACT_SEARCH}; "
                        "docs/design.md, the contact searches)")
    p.add_argument("--out", default="results/simulate", help="directory for timeseries.parquet")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def tangential_law(speed_mps: float) -> dict:
    """The tangential contact law of the simulator at this speed (docs/physics.md §7.5): linear
    creep with a relaxation length and Shen–Hedrick–Elkins saturation at every speed, the linear
    coefficients Kalker's on the Hertz ellipse of Models 1–4 and FASTSIM's on Model 5's strips
    (§13); at speed 0 a Coulomb-capped spring (``standstill``), the rolling spin terms faded out
    below spin_fade_below_mps."""
    from kernels.contact_tables import SPIN_FADE_SPEED_MPS

    return {"law": "kalker_relaxation_she", "standstill": speed_mps == 0.0,
            "spin_fade_below_mps": SPIN_FADE_SPEED_MPS,
            "linear_coefficients": {"models_1_4": "kalker_hertz_ellipse", "model_5": "fastsim_strips"}}


def run(args) -> int:
    import math
    import time
    from pathlib import Path

    from fragility.errors import UserInputError

    checks = [(args.speed_kmh >= 0 and math.isfinite(args.speed_kmh), "--speed-kmh must be zero or positive"),
              (args.duration_s > 0 and math.isfinite(args.duration_s), "--duration-s must be positive"),
              (args.dt_s > 0 and args.dt_s <= 1e-3, "--dt-s must lie in (0, 1e-3]"),
              (args.seed >= 0, "--seed must be zero or positive"),
              (args.decimation >= 1, "--decimation must be at least 1"),
              (args.pga_g is None or (args.pga_g >= 0 and math.isfinite(args.pga_g)), "--pga-g must not be negative")]
    for ok, msg in checks:
        if not ok:
            raise UserInputError(msg)
    import pandas as pd

    from fragility.campaign.irregularity import SPECTRA
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from fragility.files import atomic_write
    from fragility.jsonout import print_json

    if args.spectrum not in SPECTRA:
        raise UserInputError(f"unknown irregularity spectrum {args.spectrum!r} (choose {', '.join(SPECTRA)})")
    from fragility.profiles.files import load_profile

    wheel_profile, rail_profile = args.wheel_profile, args.rail_profile
    load_profile(wheel_profile, kind="wheel")  # bad input: one line, before anything runs
    load_profile(rail_profile, kind="rail")
    record, scale = "none", 0.0
    if args.record is not None and args.pga_g != 0:
        from fragility.records.io import load_record

        rec = load_record(args.record)
        record = args.record if not Path(args.record).exists() else str(Path(args.record).resolve())
        scale = 1.0 if args.pga_g is None else args.pga_g / rec.pga_g
    models = list(dict.fromkeys(args.model))
    n = len(models)
    cases = pd.DataFrame({"case_id": range(n), "model": models, "record": [record] * n, "scale_factor": [scale] * n,
                          "irregularity_seed": [args.seed] * n, "speed_kmh": [args.speed_kmh] * n,
                          "duration_s": [args.duration_s] * n, "wheel_profile": [wheel_profile] * n,
                          "rail_profile": [rail_profile] * n})
    t0 = time.time()
    settings = SimulationSettings(dt_s=args.dt_s, irregularity_spectrum=args.spectrum, arch=args.arch,
                                  **CONTACT_SEARCHES[args.contact_search])
    res = run_cases(cases, settings, history_case_ids=list(range(n)), history_decimation=args.decimation)
    wall = time.time() - t0
    frames = [h.assign(model=m) for m, (cid, h) in zip(models, sorted(res.histories.items()))]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    target = out / "timeseries.parquet"
    timeseries = pd.concat(frames, ignore_index=True)
    atomic_write(target, lambda fh: timeseries.to_parquet(fh, index=False))
    keys = ("max_qp", "max_dpp", "max_sum_q_kN", "max_fy_kN", "max_fz_kN", "max_wheel_lift_mm", "max_contacts",
            "derailed", "diverged")
    rows = []
    for m, (_, row) in zip(models, res.table.iterrows()):
        rows.append({"model": m, **{k: (bool(row[k]) if k in ("derailed", "diverged") else
                                        int(row[k]) if k == "max_contacts" else float(row[k])) for k in keys}})
    summary = {"cases": rows, "wheel_profile": wheel_profile, "rail_profile": rail_profile, "wall_s": round(wall, 3),
               "contact_search": settings.contact_search, "timeseries": str(target),
               "tangential_law": tangential_law(args.speed_kmh / 3.6)}
    if args.json:
        print_json(summary)
    else:
        print(f"{'model':>5} {'Q/P':>6} {'dP/P':>6} {'sumQ kN':>8} {'Fy kN':>7} {'Fz kN':>7} {'lift mm':>8} contacts  flags")
        for r in rows:
            flags = ",".join(k for k in ("derailed", "diverged") if r[k]) or "-"
            print(f"{r['model']:>5} {r['max_qp']:6.3f} {r['max_dpp']:6.3f} {r['max_sum_q_kN']:8.2f} {r['max_fy_kN']:7.2f} "
                  f"{r['max_fz_kN']:7.2f} {r['max_wheel_lift_mm']:8.3f} {r['max_contacts']:>8}  {flags}")
        print(f"tangential law: {summary['tangential_law']['law']}")
        print(f"time histories: {target}  ({wall:.1f} s)")
    return 0
