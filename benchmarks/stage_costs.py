"""Where the time of one case-step goes: the full model against the same batch with stages switched off.

    python benchmarks/stage_costs.py [--cases 16] [--duration-s 0.1] [--repeats 3] [--json]

One process, one Taichi thread, pinned to one CPU. The batch is the bench's full-model case
(Model 4, El Centro NS at 0.3 g, 300 km/h, dt = 1e-4 s, fragility/bench/worker.py). Each stage
set is timed as the CPU time of a ``duration_s`` batch minus that of a 2-step batch (start-up and
the static solve cancel), divided by the extra case-steps; the smallest of ``repeats`` runs is
kept. Stages are switched off through the kernel's ``profile_skip`` constant
(kernels.layout.SKIP_CONTACT / SKIP_TRACK / SKIP_SUSPENSION): with the contact off the wheelsets
fall freely, so the rows below the first are timings of the remaining stages, not simulations.

The row "full model, Model 5" is the same batch with every case under Model 5 (Kik-Piotrowski
strips on each zone, docs/physics.md §13) instead of Model 4, default search: Model 5's cost per
case-step next to Model 4's in one run (``model5_over_model4``).

The full model is timed under each contact search (fragility.campaign.settings.CONTACT_SEARCHES:
tracked, the default, which finds a provably concave warm window's one zone from the last step's
choice (kernels.contact.zone_track); fast, which ranks zone interiors at block ends and finds each
zone's deepest sample by a climb and a branch and bound; warm; scan; plain: tracked, warm, scan
and plain give the same contacts to the bit, fast gave them too on every pose
benchmarks/contact_accuracy.py replays), each row
with the wheel samples its searches evaluated per wheel and step (``samples_per_search``, the
search's work counted, which the machine's load does not move);
``full_over_contact_off`` is each one's case-step over that of the model with its contact off
(issue 19's target: at most 2.0). The stage rows run the default search.

It also prints the per-core budget of the issue-9 throughput target (11 simulated case-seconds
per wall second on 2 cores): 2 / (11 / dt) s per case-step on each core.
"""

import argparse
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

TARGET_SIM_S_PER_WALL_S = 11.0
CORES = 2


def _cpu_s() -> float:
    """The process's CPU time (s), all threads: clock_gettime's resolution (os.times counts 10 ms
    ticks, 5 % of a cheap row's 0.2 s)."""
    return time.process_time()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=16)
    ap.add_argument("--duration-s", type=float, default=0.1)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})

    from fragility.bench.worker import BENCH_MODEL, BENCH_PGA_G, BENCH_RECORD, bench_cases
    from fragility.records.io import load_record
    from fragility.campaign.settings import CONTACT_SEARCHES, DEFAULT_CONTACT_SEARCH
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from kernels.layout import SKIP_CONTACT, SKIP_SUSPENSION, SKIP_TRACK

    searches = {name: SimulationSettings(threads=1, **flags) for name, flags in CONTACT_SEARCHES.items()}
    default = DEFAULT_CONTACT_SEARCH
    dt = searches[default].dt_s
    scale = BENCH_PGA_G / load_record(BENCH_RECORD).pga_g
    stages = ((f"full model ({default} search)", 0, default), ("contact off", SKIP_CONTACT, default),
              ("contact, suspension off", SKIP_CONTACT | SKIP_SUSPENSION, default),
              ("contact, suspension, track off", SKIP_CONTACT | SKIP_SUSPENSION | SKIP_TRACK, default))
    stages += tuple((f"full model, {name} search", 0, name) for name in searches if name != default)
    stages += (("full model, Model 5", 0, default, 5),)

    def cpu_of(n, duration, skip, settings, model):
        c0 = _cpu_s()
        res = run_cases(bench_cases(n, duration, scale, model), settings, sim_overrides={"profile_skip": skip})
        steps = float(res.table["t_stop_s"].sum()) / dt
        samples = sum(res.samples_per_search.values()) / max(len(res.samples_per_search), 1)
        return _cpu_s() - c0, steps, samples

    for settings in searches.values():
        run_cases(bench_cases(4, 2 * dt, scale), settings)      # compile or load, static solve
    run_cases(bench_cases(4, 2 * dt, scale, 5), searches[default])  # Model 5's static solve
    rows = []
    for name, skip, search, *model in stages:
        model = model[0] if model else BENCH_MODEL
        best = float("inf")
        for _ in range(args.repeats):
            c_short, s_short, _n = cpu_of(args.cases, 2 * dt, skip, searches[search], model)
            c_long, s_long, samples = cpu_of(args.cases, args.duration_s, skip, searches[search], model)
            best = min(best, (c_long - c_short) / (s_long - s_short))
        rows.append({"stages": name, "model": model, "profile_skip": skip, "contact_search": search,
                     "us_per_case_step": best * 1e6, "samples_per_search": samples})
    full = rows[0]["us_per_case_step"]
    off = rows[1]["us_per_case_step"]
    budget_us = CORES / (TARGET_SIM_S_PER_WALL_S / dt) * 1e6
    out = {"rows": rows, "contact_us": full - off,
           "full_over_contact_off": {r["contact_search"]: r["us_per_case_step"] / off for r in rows
                                     if r["profile_skip"] == 0 and r["model"] == BENCH_MODEL},
           "model5_over_model4": rows[-1]["us_per_case_step"] / full,
           "suspension_us": rows[1]["us_per_case_step"] - rows[2]["us_per_case_step"],
           "track_us": rows[2]["us_per_case_step"] - rows[3]["us_per_case_step"],
           "rest_us": rows[3]["us_per_case_step"], "target_budget_us_per_core": budget_us,
           "cases": args.cases, "duration_s": args.duration_s, "time": time.strftime("%Y-%m-%d %H:%M:%S")}
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"one core, {args.cases} cases x {args.duration_s:g} s (Model 4, El Centro {BENCH_PGA_G:g} g, 300 km/h)")
    for r in rows:
        work = f"   {r['samples_per_search']:6.1f} wheel samples per search" if r["profile_skip"] == 0 else ""
        print(f"  {r['stages']:32s} {r['us_per_case_step']:7.1f} us per case-step{work}")
    ratios = ", ".join(f"{k} {v:.2f}x" for k, v in out["full_over_contact_off"].items())
    print(f"  full model over contact off, by contact search: {ratios} (target <= 2.0x)")
    print(f"  Model 5 over Model 4 (full model, {default} search): {out['model5_over_model4']:.2f}x")
    print(f"  -> contact {out['contact_us']:.1f} us ({out['contact_us'] / full:.0%}), suspension "
          f"{out['suspension_us']:.1f} us, track {out['track_us']:.1f} us, integrator and the rest "
          f"{out['rest_us']:.1f} us")
    print(f"target 11 sim s / wall s on {CORES} cores: {budget_us:.1f} us per case-step per core; "
          f"the full model needs {full / budget_us:.1f}x that, the model without its contact "
          f"{rows[1]['us_per_case_step'] / budget_us:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
