"""Fast tests of the validation plumbing: the sine excitation, the comparison table, the case plan
and the bad-input path of ``fragility validate`` (no simulation)."""

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import cumulative_trapezoid

from fragility.errors import UserInputError
from fragility.records.sine import (
    sine_acceleration_mps2,
    sine_displacement_m,
    sine_record,
)
from fragility.units import G_MPS2
from fragility.validation import metrics
from fragility.validation.comparison import (
    compare,
    missing_explanations,
    relative_difference,
    to_frame,
    to_markdown,
)
from fragility.validation.runs import ELCENTRO, ValidationPlan, case_table


def _integrate_twice(acc, dt):
    vel = cumulative_trapezoid(acc, dx=dt, initial=0.0)
    return vel, cumulative_trapezoid(vel, dx=dt, initial=0.0)


@pytest.mark.parametrize("freq_hz, amplitude_m", [(0.5, 0.320), (0.8, 0.105), (1.5, 0.100)])
def test_sine_record_integrates_back_to_five_cycles_of_the_amplitude(freq_hz, amplitude_m):
    """Seed §5 cases: the record's double integral from rest peaks at the amplitude, has five positive
    and five negative peaks, and ends at rest (no drift), closed form d = A w sin(2πft)."""
    rec = sine_record(freq_hz, amplitude_m, dt_s=0.001, tail_s=1.0)
    vel, disp = _integrate_twice(rec.acc_mps2, rec.dt_s)
    assert np.abs(disp).max() == pytest.approx(amplitude_m, rel=1e-3)
    assert np.abs(disp - sine_displacement_m(rec.time_s, freq_hz, amplitude_m)).max() < 1e-3 * amplitude_m
    inner = disp[1:-1]
    maxima = (inner > disp[:-2]) & (inner > disp[2:]) & (inner > 0.05 * amplitude_m)
    minima = (inner < disp[:-2]) & (inner < disp[2:]) & (inner < -0.05 * amplitude_m)
    assert maxima.sum() == 5 and minima.sum() == 5
    assert abs(vel[-1]) < 1e-3 * 2 * math.pi * freq_hz * amplitude_m and abs(disp[-1]) < 1e-3 * amplitude_m


def test_sine_start_is_smooth_and_peak_acceleration_near_nominal():
    """Zero acceleration at t = 0, rising continuously (no jolt); with the one-period ramp the peak stays
    within 5 % of ω²A (docs/physics.md §10: 0.322 g for 0.5 Hz / 320 mm)."""
    t = np.linspace(0.0, 10.0, 100001)
    acc = sine_acceleration_mps2(t, 0.5, 0.320)
    nominal = (2 * math.pi * 0.5) ** 2 * 0.320
    assert acc[0] == 0.0 and abs(acc[1]) < 1e-3 * nominal
    assert nominal / G_MPS2 == pytest.approx(0.322, abs=1e-3)
    assert nominal <= np.abs(acc).max() <= 1.05 * nominal


def test_sine_rejects_bad_parameters():
    with pytest.raises(UserInputError):
        sine_record(-1.0, 0.1)
    with pytest.raises(UserInputError):
        sine_record(1.0, 0.1, cycles=1.0, ramp_cycles=1.0)


def test_relative_difference_and_explanations():
    assert relative_difference(1.2, 1.0) == pytest.approx(0.2)
    assert relative_difference(-0.3, -0.2) == pytest.approx(-0.5)
    assert relative_difference(1.0, 0.0) is None and relative_difference(None, 1.0) is None
    assert relative_difference("2 vs 1", "a statement") is None
    small = compare("g", "small", 1.1, 1.0, why_gap="never shown")
    large = compare("g", "large", 2.0, 1.0, why_gap="a reason")
    assert not small.large_gap and "within" in small.explanation
    assert large.large_gap and large.explanation == "a reason"
    bare = compare("g", "bare", 2.0, 1.0)
    assert missing_explanations([small, large, bare]) == [bare]
    frame = to_frame([small, large])
    assert list(frame["relative_difference"].round(6)) == [0.1, 1.0]
    md = to_markdown([small, large])
    assert "+100.0% **>20%**" in md and "+10.0%" in md


def test_delta_ranges_pair_models_by_sample():
    """Δab = (R_a − R_b)/R_b over the wheel-force maxima, paired by irregularity sample (seed §4.2.1)."""
    rows = []
    for seed, scale in ((0, 1.0), (1, 2.0)):
        for m, factor in ((1, 1.1), (2, 1.0), (3, 0.5), (4, 0.4)):
            row = {"model": m, "irregularity_seed": seed, "record": ELCENTRO, "speed_kmh": 300.0, "diverged": False}
            row.update({c: 10.0 * scale * factor for c in metrics.wheel_force_columns()})
            rows.append(row)
    got = metrics.delta_ranges(pd.DataFrame(rows))
    assert got["Delta12"] == pytest.approx((0.1, 0.1))
    assert got["Delta23"] == pytest.approx((1.0, 1.0))
    assert got["Delta34"] == pytest.approx((0.25, 0.25))


def test_default_plan_fits_the_time_budget_and_covers_the_three_cases():
    """≈ 1 simulated case-second per wall second on 2 cores: keep the validation well under 20 min."""
    plan = ValidationPlan()
    assert plan.case_seconds < 400
    cases = case_table(plan, {c: f"/tmp/{c[0]}.AT2" for c in plan.sine_cases})
    counts = cases["group"].value_counts().to_dict()
    assert counts == {"a": 5, "b": 5 * len(plan.seismic_seeds), "c": 3}   # Models 1–4 and Model 5 in a and b
    b = cases[cases["group"] == "b"]
    from fragility.records.io import load_record

    assert b["scale_factor"].iloc[0] * load_record(ELCENTRO).pga_g == pytest.approx(0.3)
    assert set(cases.loc[cases["group"] == "c", "model"]) == {4}
    assert (cases.loc[cases["group"] == "c", "irregularity_seed"] == -1).all()


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fragility", "validate", *args], capture_output=True, text=True, check=False,
                          cwd=cwd, timeout=120)


@pytest.mark.parametrize("args, message", [
    (["--samples", "0"], "--samples"),
    (["--seismic-duration-s", "-1"], "--seismic-duration-s"),
    (["--threads", "0"], "--threads"),
])
def test_cli_bad_input_is_one_line_exit_2(tmp_path, args, message):
    out = tmp_path / "v"
    res = _cli("--out", str(out), *args, cwd=tmp_path)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and message in res.stderr and res.stdout == ""
    assert not out.exists()


def test_cli_refuses_an_out_that_is_not_a_report(tmp_path):
    """A file, or a folder holding something else, is never overwritten (nothing half-written)."""
    a_file = tmp_path / "f.txt"
    a_file.write_text("keep")
    res = _cli("--out", str(a_file), "--json", cwd=tmp_path)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1 and res.stdout == ""
    folder = tmp_path / "other"
    folder.mkdir()
    (folder / "data.csv").write_text("x")
    res = _cli("--out", str(folder), cwd=tmp_path)
    assert res.returncode == 2 and "not a validation report" in res.stderr
    assert sorted(p.name for p in folder.iterdir()) == ["data.csv"] and a_file.read_text() == "keep"
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())


def test_validate_help_lists_the_flags():
    res = subprocess.run([sys.executable, "-m", "fragility", "validate", "--help"], capture_output=True, text=True, check=False,
                         timeout=60)
    assert res.returncode == 0 and "--json" in res.stdout and "--out" in res.stdout


def test_flange_state_figure_says_why_it_is_empty_when_case_b_never_reaches_the_flange():
    """A short run whose leading wheelset stays on its tread has no flange-region force to replay
    (seed Fig. 15): the figure says so in both panels instead of drawing two blank axes."""
    import pandas as pd

    from fragility.validation.figures import flange_state_figure
    from fragility.validation.runs import ValidationRuns

    table = pd.DataFrame({"case_id": [7], "group": ["b"], "model": [2], "irregularity_seed": [0]})
    tread_only = pd.DataFrame({"t": [0.0, 0.1], "fn_z2_w1l": [0.0, 0.0], "fn_z2_w1r": [0.0, 0.0]})
    fig = flange_state_figure(ValidationRuns(cases=table, table=table, histories={7: tread_only}), tables=None)
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert len(texts) == 2 and all("no flange-region (zone 2) contact" in t for t in texts)
