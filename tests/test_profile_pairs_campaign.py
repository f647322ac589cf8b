"""Wheel/rail profile pairs as a campaign factor: config, case table, store, simulation bridge.

The independent reference is the design of common random numbers (docs/design.md §4): every
input group runs under every pair with the same record, scale factor, irregularity seed and
speed, so the only input that differs between two pairs' cases is the pair itself.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fragility.campaign.cases import build_case_table
from fragility.campaign.config import parse_campaign_text
from fragility.campaign.runner import run_campaign
from fragility.campaign.store import load_results
from fragility.errors import UserInputError
from fragility.testing import fake_simulate_cases, small_campaign_text

ROOT = Path(__file__).resolve().parents[1]
FIXTURE_WHEEL = ROOT / "tests" / "data" / "profiles" / "mbench_structure_lma.prw"
TWO_PAIRS = '[[profiles]]\nwheel = "lma"\nrail = "chn60"\n[[profiles]]\nwheel = "lmb"\nrail = "60n"\n'
INPUTS = ["record", "im", "scale_factor", "irregularity_sample", "irregularity_seed", "speed_kmh", "model"]


def test_two_pairs_run_the_same_inputs_with_the_same_random_numbers(tmp_path):
    campaign = parse_campaign_text(small_campaign_text(extra=TWO_PAIRS))
    summary = run_campaign(campaign, tmp_path / "r", simulate=fake_simulate_cases, show_progress=False)
    results = load_results(tmp_path / "r", with_cases=True)
    assert summary["cases"] == 2 * parse_campaign_text(small_campaign_text()).n_cases == 96
    by_pair = {pair: rows.sort_values(["group_id", "model"]).reset_index(drop=True)
               for pair, rows in results.groupby(["wheel_profile", "rail_profile"])}
    assert sorted(by_pair) == [("lma", "chn60"), ("lmb", "60n")]
    first, second = by_pair[("lma", "chn60")], by_pair[("lmb", "60n")]
    pd.testing.assert_frame_equal(first[INPUTS], second[INPUTS])
    # a batch holds one pair (one set of contact tables per kernel)
    assert (results.groupby("batch_id")["rail_profile"].nunique() == 1).all()
    # the stand-in's demands differ between the pairs, so the pairs are not confused downstream
    assert not np.allclose(first["max_qp"], second["max_qp"])


def test_the_default_pair_spelled_out_is_the_same_campaign():
    """An explicit [[profiles]] lma/chn60 is the default campaign: same cases, same config hash
    (stores written before the factor existed resume)."""
    plain = parse_campaign_text(small_campaign_text())
    explicit = parse_campaign_text(small_campaign_text(extra='[[profiles]]\nwheel = "LMA"\nrail = "CHN60"\n'))
    assert explicit.config_hash == plain.config_hash
    pd.testing.assert_frame_equal(build_case_table(explicit), build_case_table(plain))


def test_a_profile_file_is_copied_into_the_store(tmp_path):
    shutil.copy(FIXTURE_WHEEL, tmp_path / "my_wheel.prw")
    extra = '[[profiles]]\nwheel = "my_wheel.prw"\nrail = "60n"\n'
    (tmp_path / "c.toml").write_text(small_campaign_text(extra=extra), encoding="utf-8")
    from fragility.campaign.config import load_campaign

    seen = []

    def simulate(cases, settings, progress):
        seen.extend(cases["wheel_profile"])
        return fake_simulate_cases(cases, settings, progress)

    run_campaign(load_campaign(tmp_path / "c.toml"), tmp_path / "r", simulate=simulate, show_progress=False)
    copy = tmp_path / "r" / "profiles" / "my_wheel.prw"
    assert copy.read_bytes() == FIXTURE_WHEEL.read_bytes()
    assert set(seen) == {str(copy.resolve())}  # the simulator loads the store's copy
    assert set(load_results(tmp_path / "r")["wheel_profile"]) == {"my_wheel.prw"}
    # the report re-runs a case on the store's copy, not on the name in the results
    from fragility.report.builder import case_profile_pair

    row = load_results(tmp_path / "r").iloc[0]
    assert case_profile_pair(tmp_path / "r", row) == (str(copy.resolve()), "60n")


@pytest.mark.parametrize("extra, message", [
    ('[[profiles]]\nwheel = "nope"\nrail = "chn60"\n', "profiles[0].wheel: neither a shipped wheel profile"),
    ('[[profiles]]\nwheel = "lma"\nrail = "lmb"\n', "profiles[0].rail: 'lmb' is a shipped wheel profile"),
    ('[[profiles]]\nwheel = "lma"\nrail = "60n"\n[[profiles]]\nwheel = "lma"\nrail = "60N"\n', "given twice"),
    ('[[profiles]]\nwheel = "lma"\nrial = "60n"\n', "profiles[0].rial: unknown key"),
])
def test_a_bad_profiles_table_is_one_line_and_exit_2(tmp_path, extra, message):
    campaign = tmp_path / "bad.toml"
    campaign.write_text(small_campaign_text(extra=extra), encoding="utf-8")
    env = {**os.environ, "FRAGILITY_SIMULATOR": "fragility.testing:fake_simulate_cases"}
    proc = subprocess.run([sys.executable, "-m", "fragility", "run", str(campaign), "--out", str(tmp_path / "r")],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2
    assert message in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "r").exists()  # nothing half-written
    with pytest.raises(UserInputError):
        parse_campaign_text(small_campaign_text(extra=extra), base_dir=tmp_path)


def test_a_batch_of_two_pairs_equals_each_pair_run_alone():
    """The bridge runs one kernel per pair: splitting a mixed batch changes no bit of either pair's
    results (the kernel's cases are independent)."""
    from fragility.campaign.simulation import SimulationSettings, run_cases

    base = {"model": [2, 2], "record": ["elcentro_1940_ns"] * 2, "scale_factor": [1.0, 1.0],
            "irregularity_seed": [3, 3], "speed_kmh": [300.0, 300.0], "duration_s": [0.03, 0.03],
            "wheel_profile": ["lma", "lma"]}
    mixed = pd.DataFrame({"case_id": [0, 1], **base, "rail_profile": ["chn60", "60n"]})
    settings = SimulationSettings()
    both = run_cases(mixed, settings).table.set_index("case_id")
    for case_id in (0, 1):
        alone = run_cases(mixed[mixed["case_id"] == case_id], settings).table.set_index("case_id")
        pd.testing.assert_series_equal(both.loc[case_id], alone.loc[case_id])
    assert both.loc[0, "max_fz_kN"] != both.loc[1, "max_fz_kN"]  # the rail profile changed the contact


def test_simulate_runs_on_another_rail_and_says_so(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "fragility", "simulate", "--wheel-profile", "lma", "--rail-profile",
                           "60n", "--model", "2", "--duration-s", "0.02", "--out", str(tmp_path), "--json"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert (out["wheel_profile"], out["rail_profile"]) == ("lma", "60n")
    assert out["cases"][0]["max_fz_kN"] > 0 and not out["cases"][0]["diverged"]
