"""`fragility simulate`, run as a user would."""

import json
import subprocess
import sys

import pandas as pd


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fragility", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=900)


def test_simulate_json_and_time_histories(tmp_path):
    """Two models on El Centro at 0.3 g: one JSON row per model with the documented keys, both cases
    loaded (vertical peaks above the 61.7 kN static wheel load) and the time histories written."""
    p = run_cli("simulate", "--model", "1", "4", "--record", "elcentro_1940_ns", "--pga-g", "0.3",
                "--duration-s", "0.2", "--seed", "3", "--out", str(tmp_path / "sim"), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert [c["model"] for c in out["cases"]] == [1, 4]
    for c in out["cases"]:
        assert {"max_qp", "max_dpp", "max_sum_q_kN", "max_fy_kN", "max_fz_kN", "max_wheel_lift_mm",
                "max_contacts", "derailed", "diverged"} <= set(c)
        assert c["max_fz_kN"] > 61.7 and not c["diverged"]
    ts = pd.read_parquet(tmp_path / "sim" / "timeseries.parquet")
    assert set(ts["model"]) == {1, 4} and {"t", "fy_w1l", "fz_w1l", "k_z1_w1l", "lift_w1l"} <= set(ts.columns)
    assert ts.groupby("model")["t"].max().min() >= 0.19
    assert out["contact_search"] == "tracked"


def test_simulate_contact_search_option_gives_the_same_maxima(tmp_path):
    """--contact-search plain (every sample, full Newton solves) against the default tracked search:
    the JSON names each, and the maxima agree to the bit (docs/design.md, the contact searches)."""
    outs = {}
    for search in ("plain", "tracked"):
        p = run_cli("simulate", "--model", "4", "--record", "elcentro_1940_ns", "--pga-g", "0.3", "--duration-s",
                    "0.1", "--seed", "3", "--contact-search", search, "--out", str(tmp_path / search), "--json")
        assert p.returncode == 0, p.stderr
        outs[search] = json.loads(p.stdout)
        assert outs[search]["contact_search"] == search
    assert outs["plain"]["cases"] == outs["tracked"]["cases"]


def test_simulate_rejects_bad_input(tmp_path):
    for args in (("--model", "6"), ("--model", "x"), ("--pga-g", "-0.1", "--record", "elcentro_1940_ns"), ("--duration-s", "0"),
                 ("--contact-search", "fastest")):
        p = run_cli("simulate", *args, "--out", str(tmp_path / "x"), cwd=tmp_path)
        assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert not (tmp_path / "x").exists()


def test_simulate_at_speed_0_names_the_standstill_law(tmp_path):
    """`--speed-kmh 0` runs under the tangential law with a relaxation length, which holds a
    standing wheelset by friction, and says so, with the speed below which the spin terms fade
    (docs/physics.md §7.5)."""
    p = run_cli("simulate", "--model", "4", "--speed-kmh", "0", "--duration-s", "0.05",
                "--out", str(tmp_path / "sim"), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["tangential_law"] == {"law": "kalker_relaxation_she", "standstill": True, "spin_fade_below_mps": 10.0,
                                     "linear_coefficients": {"models_1_4": "kalker_hertz_ellipse",
                                                             "model_5": "fastsim_strips"}}
    assert not out["cases"][0]["diverged"]
