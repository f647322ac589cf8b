"""Throughput of the batch simulator: case-steps per second and simulated seconds per wall second.

Runs batch sizes 1, 8, 64, 256 (El Centro NS at 0.3 g, 300 km/h, Models 1-4 in turn, dt = 1e-4 s)
once with 1 Taichi thread and once with 2, each in its own process (Taichi fixes its thread count
at start-up), and prints one table plus the parallel efficiency rate(2 threads) / (2 rate(1)).
Timings exclude compilation and the static solve (a warm-up batch runs first). These machines
are shared: compare the ratios of one run, not absolute numbers across runs.

    python benchmarks/batch_throughput.py [--duration-s 0.1] [--sizes 1,8,64,256] [--json]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time


def _worker(threads: int, sizes: list[int], duration_s: float) -> dict:
    import pandas as pd

    from fragility.simulation import SimulationSettings, run_cases

    settings = SimulationSettings(threads=threads)

    def cases(n):
        return pd.DataFrame({"case_id": range(n), "model": [1 + i % 4 for i in range(n)],
                             "record": ["elcentro_1940_ns"] * n, "scale_factor": [0.3 / 0.31882] * n,
                             "irregularity_seed": [i // 4 for i in range(n)], "speed_kmh": [300.0] * n,
                             "duration_s": [duration_s] * n})

    run_cases(cases(4).assign(duration_s=0.001), settings)       # compile and static states
    out = {}
    for n in sizes:
        t0 = time.perf_counter()
        run_cases(cases(n), settings)
        wall = time.perf_counter() - t0
        steps = n * duration_s / settings.dt_s
        out[n] = {"wall_s": wall, "case_steps_per_s": steps / wall, "sim_s_per_wall_s": n * duration_s / wall}
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration-s", type=float, default=0.1)
    ap.add_argument("--sizes", default="1,8,64,256")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--worker-threads", type=int, default=None, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    sizes = [int(s) for s in args.sizes.split(",")]
    if args.worker_threads:
        print(json.dumps(_worker(args.worker_threads, sizes, args.duration_s)))
        return 0
    results = {}
    for threads in (1, 2):
        p = subprocess.run([sys.executable, __file__, "--worker-threads", str(threads), "--sizes", args.sizes,
                            "--duration-s", str(args.duration_s)], capture_output=True, text=True, check=True)
        results[threads] = {int(k): v for k, v in json.loads(p.stdout.strip().splitlines()[-1]).items()}
    rows = []
    for n in sizes:
        r1, r2 = results[1][n], results[2][n]
        rows.append({"batch": n, "case_steps_per_s_1t": r1["case_steps_per_s"], "case_steps_per_s_2t": r2["case_steps_per_s"],
                     "sim_s_per_wall_s_2t": r2["sim_s_per_wall_s"],
                     "parallel_efficiency": r2["case_steps_per_s"] / (2 * r1["case_steps_per_s"])})
    if args.json:
        print(json.dumps({"rows": rows}))
        return 0
    print(f"{'batch':>6} {'case-steps/s 1t':>16} {'case-steps/s 2t':>16} {'sim s / wall s 2t':>18} {'efficiency':>11}")
    for r in rows:
        print(f"{r['batch']:>6} {r['case_steps_per_s_1t']:16.0f} {r['case_steps_per_s_2t']:16.0f} "
              f"{r['sim_s_per_wall_s_2t']:18.3f} {r['parallel_efficiency']:11.2f}")
    big = rows[-1]
    print(f"64 cases x 10 s at dt = 1e-4 would take {64 * 1e5 / next(r for r in rows if r['batch'] == 64)['case_steps_per_s_2t'] / 60:.1f} min"
          if any(r["batch"] == 64 for r in rows) else "")
    return 0


if __name__ == "__main__":
    sys.exit(main())
