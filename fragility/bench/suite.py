"""``fragility bench``: throughput, scaling, start-up and memory of the batch simulator.

Every measurement runs in its own process (:mod:`fragility.bench.worker`), because Taichi fixes
backend and thread count at start-up and because the start-up is itself measured:

1. **cold** — a process whose Taichi offline cache (``TI_OFFLINE_CACHE_FILE_PATH``) and static
   state cache (:mod:`fragility.campaign.static_cache`) are empty: the time from process start to the end
   of a first short batch (Models 1-4) is ``compile_cold_s``;
2. **most threads** — a second process on the now filled cache: its start-up is
   ``start_warm_s``; then the full model (31-DOF CRH2, CRTS II track, Model 4, dt = 1e-4 s,
   El Centro NS at 0.3 g, 300 km/h) at every batch size, and the peak RSS after each;
3. **one core** (and any other core count asked for) — the same batches, and the contact
   search of many random wheelset states in Taichi against the NumPy twin.

"N threads" means N cores: every process starts Taichi with the same thread pool (the largest
count asked for) and the process is pinned to N CPUs. Taichi's offline-cache key holds the
pool size, so this compiles once and every measurement runs the same machine code.

Rates are steady state: case-steps between the end of a batch's first kernel launch and the
end of its last, over the time between them (``end_to_end_case_steps_per_s`` beside it holds
host set-up too). Parallel efficiency = rate(N threads) / (N rate(1 thread)). With ``quick`` the
cold process is skipped and the user's own cache is used. The machines this runs on may be
shared: compare the figures of one run with each other, not across runs.
"""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from fragility.errors import UserInputError

#: the performance targets (on a 2-core machine; README, Performance)
TARGET_SIM_S_PER_WALL_S = 11.0       # at 512 cases: a 512-case x 20 s campaign in 15 minutes
TARGET_EFFICIENCY = 0.9              # for batches of 64 or more
TARGET_EFFICIENCY_FROM_BATCH = 64
TARGET_RSS_MB = 4096.0               # at 512 cases
TARGET_BATCH = 512
TARGET_COLD_S = 60.0
TARGET_WARM_S = 5.0

FULL_SIZES = (1, 8, 64, 256, 512)
QUICK_SIZES = (1, 8)
FULL_DURATION_S = 0.02
QUICK_DURATION_S = 0.005
FULL_CONTACT_STATES = 2000
QUICK_CONTACT_STATES = 100
#: a worker that takes longer than this is stuck
WORKER_TIMEOUT_S = 3600.0


@dataclass(frozen=True)
class BenchConfig:
    sizes: tuple[int, ...] = FULL_SIZES
    duration_s: float = FULL_DURATION_S
    threads: tuple[int, ...] = (1, 2)
    arch: str = "cpu"
    contact_states: int = FULL_CONTACT_STATES
    cold: bool = True
    quick: bool = False
    seed: int = 20261213
    dt_s: float = field(default=1e-4, init=False)

    def check(self) -> None:
        if not self.sizes or any(n < 1 for n in self.sizes):
            raise UserInputError("batch sizes must be positive integers")
        if not (0 < self.duration_s <= 10.0):
            raise UserInputError(f"--duration-s must lie in (0, 10] s, got {self.duration_s:g}")
        if self.duration_s < 2 * self.dt_s:
            raise UserInputError(f"--duration-s must be at least two time steps ({2 * self.dt_s:g} s)")
        if not self.threads or any(t < 1 for t in self.threads):
            raise UserInputError("thread counts must be positive integers")
        if self.contact_states < 0:
            raise UserInputError("--contact-states must not be negative")
        usable = usable_cpus()
        if self.arch == "cpu" and max(self.threads) > usable:
            raise UserInputError(f"--threads: at most {usable} here (the CPUs this process may use)")
        if self.arch not in ("cpu", "cuda"):
            raise UserInputError(f"unknown arch {self.arch!r} (choose cpu or cuda)")


def make_config(sizes=None, duration_s=None, threads=None, arch="cpu", contact_states=None, quick=False) -> BenchConfig:
    """The bench configuration: explicit values, else the quick or the full defaults."""
    cfg = BenchConfig(
        sizes=tuple(sizes) if sizes else (QUICK_SIZES if quick else FULL_SIZES),
        duration_s=duration_s if duration_s is not None else (QUICK_DURATION_S if quick else FULL_DURATION_S),
        threads=tuple(sorted(set(threads))) if threads else (1, 2),
        arch=arch,
        contact_states=contact_states if contact_states is not None else
        (QUICK_CONTACT_STATES if quick else FULL_CONTACT_STATES),
        cold=not quick, quick=quick)
    cfg.check()
    return cfg


# ---------------------------------------------------------------------------------------------
# the machine
# ---------------------------------------------------------------------------------------------

def usable_cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - non-Linux
        return os.cpu_count() or 1


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def gpu_names() -> list[str]:
    """GPU names from nvidia-smi, where it exists (no Taichi needed)."""
    exe = shutil.which("nvidia-smi")
    if exe is None:
        return []
    try:
        out = subprocess.run([exe, "--query-gpu=name", "--format=csv,noheader"], capture_output=True, text=True,
                             timeout=20, check=True).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [line.strip() for line in out.splitlines() if line.strip()]


def machine_info() -> dict:
    from importlib import metadata

    usable = usable_cpus()
    try:
        taichi_version = metadata.version("taichi")
    except metadata.PackageNotFoundError:  # pragma: no cover
        taichi_version = None
    return {"cpu_model": cpu_model(), "logical_cpus": os.cpu_count(), "usable_cpus": usable,
            "gpus": gpu_names(), "platform": platform.platform(), "python": platform.python_version(),
            "taichi": taichi_version}


# ---------------------------------------------------------------------------------------------
# workers
# ---------------------------------------------------------------------------------------------

def run_worker(spec: dict, cache_dir: str | None, what: str) -> dict:
    """Run one :mod:`fragility.bench.worker` process and return its JSON (bad input re-raised)."""
    env = dict(os.environ)
    # the worker imports this very package, also where it runs from a clone without installing
    package_root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
    if cache_dir is not None:
        # cold means cold for both caches: Taichi's compiled kernels and our static states
        from fragility.campaign.static_cache import CACHE_ENV

        env["TI_OFFLINE_CACHE_FILE_PATH"] = cache_dir
        env[CACHE_ENV] = os.path.join(cache_dir, "fragility-static")
    spec = dict(spec, t_spawn=time.time())
    proc = subprocess.run([sys.executable, "-m", "fragility.bench.worker", json.dumps(spec)], check=False, env=env,
                          capture_output=True, text=True, timeout=WORKER_TIMEOUT_S)
    lines = proc.stdout.strip().splitlines()
    out = None
    if lines:
        try:
            out = json.loads(lines[-1])
        except json.JSONDecodeError:
            out = None
    if isinstance(out, dict) and "error" in out:
        raise UserInputError(out["error"])
    if proc.returncode != 0 or not isinstance(out, dict):
        tail = "\n".join(proc.stderr.strip().splitlines()[-20:])
        raise RuntimeError(f"bench worker ({what}) failed with exit code {proc.returncode}:\n{tail}")
    return out


def thread_label(threads: int | None, arch: str) -> str:
    return "gpu" if arch == "cuda" else f"{threads}t"


def run_bench(cfg: BenchConfig, log=None) -> dict:
    """Run every worker of the bench (module docstring) and summarise them (:func:`summarize`)."""
    log = log or (lambda msg: None)
    t0 = time.perf_counter()
    thread_counts = [None] if cfg.arch == "cuda" else sorted(cfg.threads, reverse=True)
    base = {"arch": cfg.arch, "duration_s": cfg.duration_s, "seed": cfg.seed}
    workers = {}
    tmp = tempfile.mkdtemp(prefix="fragility-bench-ticache-") if cfg.cold else None
    try:
        if cfg.arch != "cpu":
            run_worker(dict(base, probe=True), tmp, f"{cfg.arch} probe")    # no GPU: one error line, nothing else
        cold = None
        if cfg.cold:
            log("cold start (empty Taichi cache: compiles every kernel) ...")
            cold = run_worker(dict(base, threads=thread_counts[0], cpus=thread_counts[0]), tmp, "cold start")["start"]
        for k, threads in enumerate(thread_counts):
            label = thread_label(threads, cfg.arch)
            last = k == len(thread_counts) - 1
            log(f"{label}: batches {', '.join(map(str, cfg.sizes))} x {cfg.duration_s:g} s"
                + (f", contact search on {cfg.contact_states} states" if last and cfg.contact_states else "")
                + " ...")
            spec = dict(base, threads=thread_counts[0], cpus=threads, sizes=list(cfg.sizes),
                        contact_states=cfg.contact_states if last else 0,
                        memory_batches=sorted({min(cfg.sizes), max(cfg.sizes)}) if k == 0 else [])
            workers[threads] = run_worker(spec, tmp, label)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
    return summarize(cfg, cold, workers, machine_info(), time.perf_counter() - t0)


# ---------------------------------------------------------------------------------------------
# summary and targets
# ---------------------------------------------------------------------------------------------

def _target(name: str, value, limit: float, unit: str, at_most: bool, note: str = "") -> dict:
    ok = None if value is None else (value <= limit if at_most else value >= limit)
    return {"name": name, "value": value, "limit": limit, "unit": unit, "at_most": at_most, "pass": ok, "note": note}


def summarize(cfg: BenchConfig, cold: dict | None, workers: dict, machine: dict, wall_s: float) -> dict:
    """The bench JSON from the workers' outputs (``workers``: thread count -> worker JSON)."""
    counts = sorted(workers, key=lambda t: -1 if t is None else t)
    top = counts[-1]                                   # most threads (or the GPU)
    rows = []
    for i, n in enumerate(cfg.sizes):
        row = {"batch": n}
        for t in counts:
            r = workers[t]["rows"][i]
            lab = thread_label(t, cfg.arch)
            row[f"case_steps_per_s_{lab}"] = r["case_steps_per_s"]
            row[f"sim_s_per_wall_s_{lab}"] = r["sim_s_per_wall_s"]
            row[f"end_to_end_case_steps_per_s_{lab}"] = r["end_to_end_case_steps_per_s"]
            row[f"cpu_use_{lab}"] = r["cpu_use"]
        efficiency = None
        if cfg.arch == "cpu" and 1 in workers and top != 1:
            efficiency = workers[top]["rows"][i]["case_steps_per_s"] / (top * workers[1]["rows"][i]["case_steps_per_s"])
        row["parallel_efficiency"] = efficiency
        row["rss_mb"] = workers[top]["rows"][i]["rss_mb"]
        row["derailed"] = workers[top]["rows"][i]["derailed"]
        row["diverged"] = workers[top]["rows"][i]["diverged"]
        rows.append(row)
    big = rows[-1]
    lab = thread_label(top, cfg.arch)
    # memory: the process peak (ru_maxrss: Taichi, its compiler, Python) at the largest batch, plus
    # the batch's own arrays per case (tracemalloc slope, smallest to largest batch) up to 512 cases
    memory = workers[top].get("memory") or []
    per_case = None
    if len(memory) >= 2 and memory[-1]["batch"] > memory[0]["batch"]:
        per_case = max(0.0, (memory[-1]["arrays_mb"] - memory[0]["arrays_mb"])
                       / (memory[-1]["batch"] - memory[0]["batch"]))
    rss_at_target = big["rss_mb"] if big["batch"] >= TARGET_BATCH else (
        None if per_case is None else big["rss_mb"] + per_case * (TARGET_BATCH - big["batch"]))
    contact = next((w["contact"] for w in workers.values() if w.get("contact")), None)
    # warm start: the first process that certainly found a filled cache (one ran before it)
    run_order = [t for t in sorted(workers, key=lambda t: -1 if t is None else t, reverse=True)]
    warm_from = run_order[0] if cold or len(run_order) == 1 else run_order[1]
    warm = dict(workers[warm_from]["start"], threads=warm_from)
    warm_note = "" if cold or len(run_order) > 1 else "the cache may have been cold"
    effs = [r["parallel_efficiency"] for r in rows
            if r["batch"] >= TARGET_EFFICIENCY_FROM_BATCH and r["parallel_efficiency"] is not None]
    at_target = big["batch"] >= TARGET_BATCH
    out = {
        "arch": cfg.arch,
        "threads": top,
        "thread_counts": [t for t in counts if t is not None],
        "machine": machine,
        "quick": cfg.quick,
        "case": {"model": 4, "record": "elcentro_1940_ns", "pga_g": 0.3, "speed_kmh": 300.0,
                 "duration_s": cfg.duration_s, "dt_s": cfg.dt_s},
        "batch_size": big["batch"],
        "sim_s_per_wall_s": big[f"sim_s_per_wall_s_{lab}"],
        "case_steps_per_s": big[f"case_steps_per_s_{lab}"],
        "end_to_end_case_steps_per_s": big[f"end_to_end_case_steps_per_s_{lab}"],
        "parallel_efficiency": big["parallel_efficiency"],
        "parallel_efficiency_min_64": min(effs) if effs else None,
        "contact_speedup_vs_numpy": contact["speedup"] if contact else None,
        "contact": contact,
        "compile_cold_s": cold["start_s"] if cold else None,
        "start_warm_s": warm["start_s"],
        "start": {"cold": cold, "warm": warm,
                  "workers": {thread_label(t, cfg.arch): workers[t]["start"] for t in run_order},
                  "cache": "empty temporary folder, then filled" if cfg.cold
                  else "the user's Taichi offline cache, after a first process"},
        "peak_rss_mb": big["rss_mb"],
        "rss_mb_per_case": per_case,
        "memory": memory,
        "rss_mb_at_512": rss_at_target,
        "rows": rows,
        "wall_s": wall_s,
    }
    out["targets"] = [
        _target(f"sim s per wall s at {TARGET_BATCH} cases", out["sim_s_per_wall_s"] if at_target else None,
                TARGET_SIM_S_PER_WALL_S, "sim s / wall s", False, "" if at_target else f"largest batch {big['batch']}"),
        _target(f"parallel efficiency, batches >= {TARGET_EFFICIENCY_FROM_BATCH}", out["parallel_efficiency_min_64"],
                TARGET_EFFICIENCY, "", False),
        _target(f"peak memory at {TARGET_BATCH} cases", rss_at_target, TARGET_RSS_MB, "MB", True,
                "" if at_target or rss_at_target is None else "extrapolated"),
        _target("cold compile", out["compile_cold_s"], TARGET_COLD_S, "s", True, "" if cold else "skipped (--quick)"),
        _target("warm start", out["start_warm_s"], TARGET_WARM_S, "s", True, warm_note),
    ]
    return out


def _fmt(value, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def format_report(res: dict) -> str:
    """The bench as text: the per-size table, contact search, start-up, memory, targets."""
    counts = res["thread_counts"] or [None]
    labels = [thread_label(t, res["arch"]) for t in counts]
    m = res["machine"]
    lines = [f"machine: {m['cpu_model']}, {m['usable_cpus']} of {m['logical_cpus']} CPUs usable"
             + (f", GPU {', '.join(m['gpus'])}" if m["gpus"] else "") + f"; arch {res['arch']}; Taichi {m['taichi']}",
             f"case: Model 4, El Centro NS 0.3 g, 300 km/h, dt 1e-4 s, {res['case']['duration_s']:g} s simulated per case",
             "",
             f"{'batch':>6}" + "".join(f" {'case-steps/s ' + lab:>17}" for lab in labels)
             + f" {'sim s/wall s ' + labels[-1]:>17} {'efficiency':>10} {'CPUs busy ' + labels[-1]:>14}"
             + f" {'peak RSS MB':>11}"]
    for r in res["rows"]:
        lines.append(f"{r['batch']:>6}" + "".join(f" {r['case_steps_per_s_' + lab]:17.0f}" for lab in labels)
                     + f" {r['sim_s_per_wall_s_' + labels[-1]]:17.3f} {_fmt(r['parallel_efficiency'], '10.2f')}"
                     + f" {_fmt(r['cpu_use_' + labels[-1]], '14.2f')} {r['rss_mb']:11.0f}")
    c = res["contact"]
    if c:
        lines.append(f"\ncontact search, {c['states']} random states ({thread_label(c['cpus'], res['arch'])}): Taichi {c['taichi_s'] * 1e3:.1f} ms, "
                     f"NumPy {c['numpy_s'] * 1e3:.0f} ms -> {c['speedup']:.0f}x"
                     + ("" if c["counts_agree"] else "  (contact counts DIFFER)"))
    warm = res["start"]["warm"]
    lines.append(f"start-up to the first batch: cold {_fmt(res['compile_cold_s'], '.1f')} s, "
                 f"warm {res['start_warm_s']:.1f} s ({thread_label(warm['threads'], res['arch'])}; "
                 f"{warm['import_s']:.1f} s of it Python imports; cache: {res['start']['cache']})")
    cold = res["start"]["cold"]
    lines.append(f"memory: process peak {res['peak_rss_mb']:.0f} MB at {res['batch_size']} cases (warm cache"
                 + (f"; {cold['rss_mb']:.0f} MB in the compiling process" if cold else "") + "); the batch's own "
                 f"arrays {_fmt(res['rss_mb_per_case'], '.3f')} MB per case")
    lines.append("")
    for t in res["targets"]:
        verdict = "n/a " if t["pass"] is None else ("PASS" if t["pass"] else "FAIL")
        rel = "<=" if t["at_most"] else ">="
        note = f"  ({t['note']})" if t["note"] else ""
        unit = f" {t['unit']}" if t["unit"] else ""
        lines.append(f"{verdict}  {t['name']}: {_fmt(t['value'], '.3g')} {rel} {t['limit']:g}{unit}{note}")
    lines.append(f"\nbench wall time {res['wall_s']:.0f} s" + ("  (--quick: indicative only)" if res["quick"] else ""))
    return "\n".join(lines)
