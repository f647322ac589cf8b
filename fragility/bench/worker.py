"""One process of ``fragility bench``: start Taichi, time what it is asked to, print one JSON line.

Taichi fixes its backend and thread count when it starts, and the start-up itself is one of the
measurements, so :mod:`fragility.bench.suite` runs every configuration in a fresh interpreter:

    python -m fragility.bench.worker '{"arch": "cpu", "threads": 2, "t_spawn": ..., ...}'

The spec (JSON, every key optional but ``t_spawn``):

* ``arch``, ``threads`` — the Taichi backend and its CPU thread pool;
* ``cpus`` — run on this many of the CPUs this process may use (affinity), set before Taichi
  starts. Taichi's offline-cache key holds the thread-pool size, so the bench keeps ``threads``
  the same in every process (one compilation, the same machine code everywhere) and varies
  the cores with ``cpus``;
* ``t_spawn`` — the parent's ``time.time()`` just before it started this process: the start-up
  time runs from there to the end of the first (short) batch, so it holds the interpreter,
  the imports, ``ti.init``, kernel compilation or cache loading and the static solve;
* ``sizes``, ``duration_s`` — batches of the full model to time, each ``duration_s`` long;
* ``memory_batches`` — batch sizes whose host-side arrays are measured (tracemalloc);
* ``contact_states`` — random wheelset states for the contact search, Taichi against NumPy;
* ``seed`` — of those states;
* ``probe`` — only start Taichi on ``arch`` (is the backend there?) and return ``{}``.

Output: ``{"start": {...}, "rows": [...], "memory": [...], "contact": {...} | null}``, or ``{"error": "..."}``
with exit code 2 for bad input (a backend this machine lacks).
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time

#: the full-model case of the bench: Model 4, El Centro NS at 0.3 g, 300 km/h
BENCH_MODEL = 4
BENCH_RECORD = "elcentro_1940_ns"
BENCH_PGA_G = 0.3
BENCH_SPEED_KMH = 300.0
#: distinct irregularity samples across a batch (case i uses seed i % this)
BENCH_IRREGULARITY_SAMPLES = 16
#: the first batch, that ends the start-up: one case per contact model, a few steps
START_DURATION_S = 0.002
#: each timed batch runs in this many kernel launches; the rate is taken between the end of
#: the first launch and the end of the last (steady state: no host set-up, no first evaluation)
LAUNCHES_PER_BATCH = 5


def peak_rss_mb() -> float:
    """Peak resident set size of this process so far (ru_maxrss is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def cpu_s() -> float:
    """CPU time of this process so far, all threads, user + system."""
    t = os.times()
    return t.user + t.system


def bench_cases(n: int, duration_s: float, scale: float, model: int | None = BENCH_MODEL):
    """The case table of an ``n``-case bench batch (model None: Models 1-4 in turn)."""
    import pandas as pd

    return pd.DataFrame({
        "case_id": range(n),
        "model": [model or 1 + i % 4 for i in range(n)],
        "record": [BENCH_RECORD] * n,
        "scale_factor": [scale] * n,
        "irregularity_seed": [i % BENCH_IRREGULARITY_SAMPLES for i in range(n)],
        "speed_kmh": [BENCH_SPEED_KMH] * n,
        "duration_s": [duration_s] * n,
    })


def time_batch(n: int, duration_s: float, scale: float, settings) -> dict:
    """Simulate one bench batch; steady-state kernel rate and end-to-end rate (case-steps/s)."""
    from dataclasses import replace

    from fragility.campaign.simulation import run_cases

    n_steps = round(duration_s / settings.dt_s)
    settings = replace(settings, chunk_steps=max(1, n_steps // LAUNCHES_PER_BATCH))
    marks = []                              # (wall clock, fraction of steps done, CPU time) per launch
    t0 = time.perf_counter()
    res = run_cases(bench_cases(n, duration_s, scale), settings,
                    progress=lambda frac, _t: marks.append((time.perf_counter(), frac, cpu_s())))
    wall_s = time.perf_counter() - t0
    end_to_end = n * n_steps / wall_s
    steady, cpu_use = end_to_end, None
    if len(marks) >= 2 and marks[-1][0] > marks[0][0]:
        window_s = marks[-1][0] - marks[0][0]
        steady = n * n_steps * (marks[-1][1] - marks[0][1]) / window_s
        cpu_use = (marks[-1][2] - marks[0][2]) / window_s      # busy threads, on average
    table = res.table
    return {"batch": n, "taichi_threads": settings.threads, "steps_per_case": n_steps, "wall_s": wall_s,
            "case_steps_per_s": steady, "sim_s_per_wall_s": steady * settings.dt_s,
            "end_to_end_case_steps_per_s": end_to_end, "cpu_use": cpu_use, "rss_mb": peak_rss_mb(),
            "derailed": int(table["derailed"].sum()), "diverged": int(table["diverged"].sum())}


def batch_memory(n: int, scale: float, settings) -> dict:
    """Peak of the Python and NumPy memory of a batch of ``n`` cases (tracemalloc), on a two-step run.

    On the CPU backend the kernel works on these arrays in place, so this is the memory that grows
    with the batch; the process peak (ru_maxrss) is dominated by Taichi and its compiler, and
    the allocator reuses their freed pages, so RSS alone does not show the batch. An upper bound
    on what becomes resident (zeroed pages that are never written stay unmapped).
    """
    import tracemalloc

    from fragility.campaign.simulation import run_cases

    tracemalloc.start()
    try:
        run_cases(bench_cases(n, 2 * settings.dt_s, scale), settings)
        peak_B = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return {"batch": n, "duration_s": 2 * settings.dt_s, "arrays_mb": peak_B / 2**20,
            "mb_per_case": peak_B / 2**20 / n}


def random_states(tables, n: int, seed: int):
    """Wheelset and rail states spread over tread and flange contact (as tests/test_contact_search.py)."""
    import numpy as np

    from kernels import wheelset_statics
    from kernels.contact_tables import S, zero_states

    rng = np.random.default_rng(seed)
    st = zero_states(n)
    st[:, S["y"]] = rng.uniform(-0.012, 0.012, n)
    st[:, S["roll"]] = rng.uniform(-3e-3, 3e-3, n)
    st[:, S["yaw"]] = rng.uniform(-1e-2, 1e-2, n)
    st[:, S["speed"]] = BENCH_SPEED_KMH / 3.6
    for side in ("l", "r"):
        st[:, S[f"rail_{side}_dy"]] = rng.uniform(-1e-3, 1e-3, n)
        st[:, S[f"rail_{side}_dz"]] = rng.uniform(-1e-3, 1e-3, n)
        st[:, S[f"rail_{side}_dgamma"]] = rng.uniform(-3e-3, 3e-3, n)
    for i in range(n):          # from 0.1 mm clear of the rails to 0.4 mm of approach
        zl, zr = wheelset_statics.touch_height(tables, st[i, S["y"]], st[i, S["roll"]], st[i, S["yaw"]])
        st[i, S["z"]] = max(zl, zr) + rng.uniform(-4e-4, 1e-4)
    return st, rng.integers(1, 5, n)


def time_contact(tables, n: int, seed: int, min_time_s: float = 0.5) -> dict:
    """The same contact searches in Taichi (kernels.contact) and NumPy (kernels.contact_numpy)."""
    import numpy as np

    from kernels import contact, contact_numpy

    states, models = random_states(tables, n, seed)
    contact.solve_static(tables, states[:4], models[:4])          # compiled / loaded already; warm
    runs, t0 = 0, time.perf_counter()
    while True:
        res = contact.solve_static(tables, states, models)
        runs += 1
        taichi_s = (time.perf_counter() - t0) / runs
        if runs * taichi_s >= min_time_s:
            break
    t0 = time.perf_counter()
    ref = contact_numpy.search_states(tables, states, models)
    numpy_s = time.perf_counter() - t0
    ref_counts = np.array([[len(wheel) for wheel in state] for state in ref])
    return {"states": n, "taichi_s": taichi_s, "numpy_s": numpy_s, "speedup": numpy_s / taichi_s,
            "taichi_runs": runs, "contacts": int(ref_counts.sum()),
            "counts_agree": bool(np.array_equal(ref_counts, res["counts"]))}


def pin_cpus(n: int) -> list[int]:
    """Restrict this process to the first ``n`` CPUs it may use; returns them."""
    cpus = sorted(os.sched_getaffinity(0))[:n]
    os.sched_setaffinity(0, cpus)
    return cpus


def run(spec: dict) -> dict:
    from fragility.records.io import load_record
    from fragility.campaign.simulation import (
        SimulationSettings,
        _model_setup,
        init_backend,
        run_cases,
    )

    t_spawn = float(spec["t_spawn"])
    import_s = time.time() - t_spawn
    cpus = pin_cpus(int(spec["cpus"])) if spec.get("cpus") else None
    settings = SimulationSettings(arch=spec.get("arch", "cpu"), threads=spec.get("threads"))
    init_backend(settings.arch, settings.threads)
    if spec.get("probe"):
        return {}
    scale = BENCH_PGA_G / load_record(BENCH_RECORD).pga_g
    run_cases(bench_cases(4, START_DURATION_S, scale, model=None), settings)
    start = {"start_s": time.time() - t_spawn, "import_s": import_s, "rss_mb": peak_rss_mb(), "cpus": cpus}
    rows = [time_batch(int(n), float(spec["duration_s"]), scale, settings) for n in spec.get("sizes", ())]
    memory = [batch_memory(int(n), scale, settings) for n in spec.get("memory_batches", ())]
    contact = None
    if spec.get("contact_states"):
        tables = _model_setup(settings)["tables"]
        contact = dict(time_contact(tables, int(spec["contact_states"]), int(spec.get("seed", 0))),
                       taichi_threads=settings.threads, cpus=len(os.sched_getaffinity(0)))
    return {"start": start, "rows": rows, "memory": memory, "contact": contact}


def main(argv: list[str] | None = None) -> int:
    from fragility.errors import UserInputError

    argv = sys.argv[1:] if argv is None else argv
    try:
        out = run(json.loads(argv[0]))
    except UserInputError as exc:
        print(json.dumps({"error": str(exc)}))
        return 2
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
