"""``fragility bench``: the summary of worker outputs (keys, types, efficiency, targets), bad input,
and (slow) one tiny real run end to end. The bench is a measurement, not a timed test: nothing
here asserts a speed."""

import json
import math
import subprocess
import sys

import pytest

from fragility.bench.suite import BenchConfig, format_report, make_config, summarize
from fragility.jsonout import to_jsonable

HEADLINE = {"sim_s_per_wall_s": float, "case_steps_per_s": float, "parallel_efficiency": float,
            "contact_speedup_vs_numpy": float, "compile_cold_s": float, "start_warm_s": float, "peak_rss_mb": float,
            "threads": int, "arch": str, "machine": dict, "rows": list, "targets": list}


def fake_worker(threads: int, sizes, rate_1t: float = 5000.0, contact: bool = False) -> dict:
    """What fragility.bench.worker prints, with made-up numbers (90 % efficiency on 2 threads)."""
    rate = rate_1t * (1 if threads == 1 else 1.8)
    rows = [{"batch": n, "taichi_threads": 2, "steps_per_case": 200, "wall_s": n * 200 / rate,
             "case_steps_per_s": rate, "sim_s_per_wall_s": rate * 1e-4, "end_to_end_case_steps_per_s": 0.9 * rate,
             "cpu_use": float(threads), "rss_mb": 300.0 + 0.5 * n, "derailed": 0, "diverged": 0} for n in sizes]
    c = {"states": 100, "taichi_s": 0.003, "numpy_s": 0.3, "speedup": 100.0, "taichi_runs": 10, "contacts": 150,
         "counts_agree": True, "taichi_threads": 2, "cpus": threads} if contact else None
    memory = [{"batch": n, "duration_s": 2e-4, "arrays_mb": 10 + 0.25 * n, "mb_per_case": 10 / n + 0.25}
              for n in (sizes[0], sizes[-1])]
    return {"start": {"start_s": 4.0, "import_s": 1.0, "rss_mb": 300.0}, "rows": rows, "memory": memory, "contact": c}


def fake_summary(sizes=(1, 64, 512)) -> dict:
    cfg = BenchConfig(sizes=sizes, duration_s=0.02)
    workers = {2: fake_worker(2, sizes), 1: fake_worker(1, sizes, contact=True)}
    cold = {"start_s": 50.0, "import_s": 1.0, "rss_mb": 700.0}
    machine = {"cpu_model": "test CPU", "logical_cpus": 2, "usable_cpus": 2, "gpus": [], "platform": "x",
               "python": "3", "taichi": "1.7.4"}
    return summarize(cfg, cold, workers, machine, wall_s=1.0)


def test_summary_has_the_documented_keys_and_types():
    res = fake_summary()
    for key, kind in HEADLINE.items():
        assert isinstance(res[key], kind), key
    assert res["threads"] == 2 and res["batch_size"] == 512 and res["thread_counts"] == [1, 2]
    assert res["parallel_efficiency"] == pytest.approx(0.9)
    assert res["sim_s_per_wall_s"] == pytest.approx(0.9)
    assert res["rss_mb_per_case"] == pytest.approx(0.25) and res["peak_rss_mb"] == pytest.approx(556.0)
    assert [r["batch"] for r in res["rows"]] == [1, 64, 512]
    assert {"case_steps_per_s_1t", "case_steps_per_s_2t", "sim_s_per_wall_s_2t", "parallel_efficiency",
            "cpu_use_2t", "rss_mb"} <= set(res["rows"][0])
    verdicts = {t["name"]: t["pass"] for t in res["targets"]}
    assert verdicts == {"sim s per wall s at 512 cases": False, "parallel efficiency, batches >= 64": True,
                        "peak memory at 512 cases": True, "cold compile": True, "warm start": True}
    json.dumps(to_jsonable(res), allow_nan=False)
    text = format_report(res)
    assert "FAIL  sim s per wall s at 512 cases" in text and "PASS  warm start" in text


def test_small_runs_say_what_was_not_measured():
    res = fake_summary(sizes=(1, 8))
    verdicts = {t["name"]: t for t in res["targets"]}
    assert verdicts["sim s per wall s at 512 cases"]["pass"] is None
    assert verdicts["parallel efficiency, batches >= 64"]["pass"] is None
    assert verdicts["peak memory at 512 cases"]["note"] == "extrapolated"
    assert math.isclose(res["rss_mb_at_512"], 304.0 + 0.25 * 504)


def test_quick_defaults_and_explicit_values():
    q = make_config(quick=True)
    assert q.quick and not q.cold and q.sizes == (1, 8) and q.duration_s < 0.02
    full = make_config(sizes=(4, 16), duration_s=0.01, threads=(1, 1))
    assert full.cold and full.sizes == (4, 16) and full.threads == (1,)


@pytest.mark.parametrize("args", [("--sizes", "0"), ("--sizes", "a,b"), ("--duration-s", "-1"),
                                  ("--duration-s", "nan"), ("--threads", "0"), ("--contact-states", "-1"),
                                  ("--threads", "4096"), ("--arch", "tpu")])
def test_bad_input_is_one_line_exit_2(args, capsys):
    from fragility.cli import main

    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(["bench", *args]))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.slow
def test_quick_bench_end_to_end():
    """A tiny real run: worker processes, JSON on stdout with every headline key (cold compile skipped)."""
    p = subprocess.run([sys.executable, "-m", "fragility", "bench", "--quick", "--sizes", "1,2", "--duration-s",
                        "0.002", "--contact-states", "20", "--json"], check=False, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stderr[-3000:]
    res = json.loads(p.stdout)
    for key, kind in HEADLINE.items():
        assert res[key] is None if key == "compile_cold_s" else isinstance(res[key], (kind, int)), key
    assert res["contact"]["counts_agree"] and res["contact"]["states"] == 20
    assert [r["batch"] for r in res["rows"]] == [1, 2] and res["start_warm_s"] > 0


def test_gpu_summary_has_no_thread_scaling():
    sizes = (8, 512)
    cfg = BenchConfig(sizes=sizes, duration_s=0.02, arch="cuda")
    worker = fake_worker(2, sizes, contact=True)
    worker["contact"]["cpus"] = None
    res = summarize(cfg, None, {None: worker}, {"cpu_model": "x", "logical_cpus": 16, "usable_cpus": 16,
                                                 "gpus": ["GPU"], "platform": "x", "python": "3", "taichi": "1.7.4"}, 1.0)
    assert res["arch"] == "cuda" and res["threads"] is None and res["parallel_efficiency"] is None
    assert "case_steps_per_s_gpu" in res["rows"][0] and res["sim_s_per_wall_s"] == pytest.approx(0.9)
    assert "gpu" in format_report(res)


def test_stage_switches_of_benchmarks_stage_costs_remove_their_forces():
    """benchmarks/stage_costs.py times the step with stages off (kernels.batch profile_skip). With the
    contact off no wheel-rail force ever acts (every max Fz and Fy is 0), while the same batch with
    nothing switched off carries the static wheel load (Fz > 60 kN)."""
    from fragility.bench.worker import bench_cases
    from fragility.campaign.simulation import SimulationSettings, run_cases
    from kernels.batch import SKIP_CONTACT

    settings = SimulationSettings(threads=1)
    cases = bench_cases(2, 3e-4, 0.0)
    on = run_cases(cases, settings).table
    off = run_cases(cases, settings, sim_overrides={"profile_skip": SKIP_CONTACT}).table
    assert (on["max_fz_kN"] > 60.0).all()
    assert (off["max_fz_kN"] == 0.0).all() and (off["max_fy_kN"] == 0.0).all()
