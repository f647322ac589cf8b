"""Fast tests of Model 5 in ``fragility validate`` (no simulation): ``--models`` parsing and the plan,
the Models 1–4 against Model 5 rows (fragility.validation.model5_rows) on a small synthetic results
table whose relative differences are known exactly, and that the seed rows do not see Model 5."""

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from fragility.errors import UserInputError
from fragility.validation import metrics, model5_rows, quantities
from fragility.validation.comparison import to_frame
from fragility.validation.runs import ELCENTRO, ValidationPlan, ValidationRuns, case_table, parse_models

#: each model's values are these multiples of Model 3's (Model 5 = 1.25): (M_k − M_5)/M_5 = f_k/1.25 − 1
FACTOR = {1: 1.5, 2: 1.5, 3: 1.0, 4: 0.9, 5: 1.25}
K_TREAD, FN_FLANGE_N, DELTA_FLANGE_M = 1.0e11, 80e3, 0.1e-3


def _history(model: int, seed: int) -> pd.DataFrame:
    """Ten recorded instants; every wheel's tread carries load, WS1 left touches the flange at 3 of them."""
    n, f = 10, FACTOR[model] * (1.0 + 0.5 * seed)
    cols = {"t": np.arange(n) * 1e-3}
    for w in metrics.WHEELS:
        cols[f"fn_z1_{w}"] = np.full(n, 60e3)
        cols[f"k_z1_{w}"] = np.full(n, K_TREAD * FACTOR[model])
        cols[f"delta_z1_{w}"] = np.full(n, 0.08e-3)
        flange = np.zeros(n)
        if w == "w1l":
            flange[4:7] = (0.5, 1.0, 0.5)
        cols[f"fn_z2_{w}"] = FN_FLANGE_N * f * flange
        cols[f"delta_z2_{w}"] = DELTA_FLANGE_M * f * flange
        cols[f"k_z2_{w}"] = np.where(flange > 0, 9e10 * FACTOR[model], 0.0)
    return pd.DataFrame(cols)


def _runs(models=(1, 2, 3, 4, 5), seeds=(0, 1, 2), derailed=()) -> ValidationRuns:
    """Synthetic cases a (seed 0) and b (``seeds``); ``derailed``: (model, seed) pairs of case b that derail."""
    rows, histories = [], {}
    for group, group_seeds in (("a", (0,)), ("b", seeds)):
        for seed in group_seeds:
            for m in models:
                cid = len(rows)
                f = FACTOR[m] * (1.0 + 0.5 * seed)
                row = {"case_id": cid, "group": group, "model": m, "irregularity_seed": seed, "record": ELCENTRO,
                       "speed_kmh": 300.0, "derailed": (m, seed) in derailed and group == "b", "diverged": False,
                       "max_qp": 0.4 * f, "max_dpp": 0.5 * f, "max_sum_q_kN": 40.0 * f, "max_contacts": 1,
                       "max_fz_kN": 80.0 * f, "max_fy_kN": 20.0 * f}
                row.update({c: 10.0 * f for c in metrics.wheel_force_columns()})
                rows.append(row)
                histories[cid] = _history(m, seed)
    table = pd.DataFrame(rows)
    return ValidationRuns(cases=table, table=table, histories=histories)


def _by(rows, case, quantity_start):
    return {r.model: r for r in rows if r.case == case and r.quantity.startswith(quantity_start)}


@pytest.mark.parametrize("text, models", [("1,2,3,4,5", (1, 2, 3, 4, 5)), ("4, 2", (2, 4)), ("1,2,3,4", (1, 2, 3, 4)),
                                          ("5,1,5", (1, 5))])
def test_parse_models_sorts_and_deduplicates(text, models):
    assert parse_models(text) == models


@pytest.mark.parametrize("text, message", [("6", "unknown contact model '6'"), ("1,x", "unknown contact model 'x'"),
                                           ("5", "at least one of the seed's Models 1-4"), ("", "at least one")])
def test_parse_models_refuses_unknown_models_and_model5_alone(text, message):
    with pytest.raises(UserInputError, match=message):
        parse_models(text)


def test_plan_runs_model5_beside_the_seed_models_and_on_fewer_samples_when_asked():
    """Default: every model in cases a and b (5 + 5 per sample), case c Model 4 only; ``model5_seeds``
    puts Model 5 on a subset of the samples, and the plan's cost counts each case."""
    sine = {c: f"/tmp/{c[0]}.AT2" for c in ValidationPlan().sine_cases}
    cases = case_table(ValidationPlan(seismic_seeds=(0, 1)), sine)
    assert sorted(cases.loc[cases["group"] == "a", "model"]) == [1, 2, 3, 4, 5]
    assert cases.loc[cases["group"] == "b"].groupby("irregularity_seed")["model"].apply(sorted).tolist() == \
        [[1, 2, 3, 4, 5]] * 2
    assert set(cases.loc[cases["group"] == "c", "model"]) == {4}
    few = ValidationPlan(groups=("b",), seismic_seeds=(0, 1, 2, 3), model5_seeds=(0,))
    b = case_table(few, {})
    assert list(b.loc[b["model"] == 5, "irregularity_seed"]) == [0] and len(b) == 4 * 4 + 1
    assert few.case_seconds == pytest.approx(17 * few.seismic_duration_s)
    seed_only = case_table(ValidationPlan(models=(1, 2, 3, 4)), sine)
    assert 5 not in set(seed_only["model"])


@pytest.mark.parametrize("kwargs", [{"models": (5,)}, {"models": (1, 6)}, {"model5_seeds": (7,)}, {"model5_seeds": ()}])
def test_plan_refuses_models_without_a_seed_model_and_foreign_model5_samples(kwargs):
    with pytest.raises(UserInputError):
        ValidationPlan(**kwargs).validate()


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fragility", "validate", *args], capture_output=True, text=True,
                          check=False, cwd=cwd, timeout=120)


@pytest.mark.parametrize("models", ["6", "5", "1,2,x"])
def test_cli_unknown_models_are_one_line_exit_2_and_nothing_written(tmp_path, models):
    out = tmp_path / "v"
    res = _cli("--out", str(out), "--models", models, cwd=tmp_path)
    assert res.returncode == 2 and res.stdout == ""
    assert len(res.stderr.strip().splitlines()) == 1 and "--models" in res.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_validate_help_lists_the_models_option():
    res = subprocess.run([sys.executable, "-m", "fragility", "validate", "--help"], capture_output=True, text=True,
                         check=False, timeout=60)
    assert res.returncode == 0 and "--models" in res.stdout and "1,2,3,4,5" in res.stdout


def test_model5_rows_give_the_relative_differences_of_known_multiples():
    """(M_k − M_5)/M_5 = f_k / f_5 − 1 for every quantity (medians and maxima scale with f_k): tread K in
    case a, Table 3 indices, flange-region F_N, δ and K, and tread K in case b."""
    rows = model5_rows.reference_rows(_runs())
    expected = {m: FACTOR[m] / FACTOR[5] - 1.0 for m in (1, 2, 3, 4)}
    for case, start in (("a", "K tread"), ("b", "max Q/P"), ("b", "max ΔP/P"), ("b", "max ΣQ"),
                        ("b", "max F_N flange"), ("b", "max δ flange"), ("b", "K flange"), ("b", "K tread")):
        got = _by(rows, case, start)
        assert sorted(got) == [1, 2, 3, 4], (case, start)
        for m, r in got.items():
            assert r.relative_difference == pytest.approx(expected[m], rel=1e-12), (case, start, m)
    fn = _by(rows, "b", "max F_N flange")
    assert fn[4].model5 == pytest.approx(FN_FLANGE_N * 1.25 * 2.0 / 1e3)   # sample 2: (1 + 0.5·2) × f_5
    assert all(r.samples == 3 for r in rows if r.case == "b")


def test_model5_rows_pair_samples_and_leave_derailed_ones_out():
    """A sample where Model 3 or Model 5 derails leaves that pair; Model 5 derailing on sample 2 drops it for all."""
    rows = model5_rows.reference_rows(_runs(derailed={(3, 0), (5, 2)}))
    qp = _by(rows, "b", "max Q/P")
    assert {m: r.samples for m, r in qp.items()} == {1: 2, 2: 2, 3: 1, 4: 2}
    assert qp[3].model5 == pytest.approx(0.4 * 1.25 * 1.5)     # Model 5 on sample 1 alone
    assert qp[1].model5 == pytest.approx(0.4 * 1.25 * 1.25)    # median of samples 0 and 1


def test_model5_rows_absent_without_model5_and_follow_the_models_run():
    assert model5_rows.reference_rows(_runs(models=(1, 2, 3, 4))) == []
    rows = model5_rows.reference_rows(_runs(models=(1, 4, 5)))
    assert {r.model for r in rows} == {1, 4}
    assert "not run" in "\n".join(model5_rows.to_markdown([]))


def test_model5_section_and_csv_rows_say_it_is_no_published_value():
    rows = model5_rows.reference_rows(_runs())
    md = "\n".join(model5_rows.to_markdown(rows))
    assert "not a published value" in md and "nan" not in md.lower()
    assert "(+20.0%)" in md and "(-28.0%)" in md      # Model 1: 1.5/1.25 − 1; Model 4: 0.9/1.25 − 1
    frame = model5_rows.to_frame(rows)
    assert list(frame.columns[:9]) == list(to_frame([]).columns)
    assert set(frame["reference"]) == {"Model 5"} and frame["seed"].isna().all()
    assert (frame["relative_difference"] - (frame["computed"] - frame["model5"]) / frame["model5"]).abs().max() < 1e-12


def test_model5_row_with_zero_reference_has_no_ratio():
    """No flange contact under Model 5 in a run: its flange F_N is 0, the ratio undefined (never ±inf or NaN)."""
    runs = _runs()
    for cid in runs.table.loc[runs.table["model"] == 5, "case_id"]:
        h = runs.histories[cid]
        h[[c for c in h.columns if "_z2_" in c]] = 0.0
    fn = _by(model5_rows.reference_rows(runs), "b", "max F_N flange")
    assert all(r.model5 == 0.0 and r.relative_difference is None for r in fn.values())
    kf = _by(model5_rows.reference_rows(runs), "b", "K flange")
    assert all(r.model5 is None and r.value is not None for r in kf.values())


def _seed_rows(runs):
    limits = {"max_qp": 0.8, "max_dpp": 0.8, "max_sum_q_kN": 55.0}
    seed = quantities.seed_view(runs)
    rows = (quantities.simulated_stiffness_rows(seed) + quantities.ordinary_rows(seed)
            + quantities.flange_region_rows(seed) + quantities.delta_range_rows(seed)[0]
            + quantities.table3_rows(seed, limits)[0] + quantities.findings_rows(seed))
    return [r.to_dict() for r in rows]


def test_seed_rows_are_the_same_with_model5_beside():
    """The seed comparisons see Models 1–4 only: adding Model 5's cases changes no seed row."""
    with5, without = _seed_rows(_runs()), _seed_rows(_runs(models=(1, 2, 3, 4)))
    assert with5 == without and len(with5) > 30
    assert not any("Model 5" in r["name"] for r in with5)


def test_seed_rows_of_a_subset_leave_the_missing_models_out():
    """``--models 1,4``: only rows about Models 1 and 4 (no Δ23, no Model 2/3 flange rows), no errors."""
    rows = _seed_rows(_runs(models=(1, 4, 5)))
    names = [r["name"] for r in rows]
    assert names and not any("Model 2" in n or "Model 3" in n or "Delta23" in n or "Delta12" in n for n in names)
    assert any(n.startswith("Q/P, Model 4") for n in names) and any("safety verdict, Model 1" == n for n in names)
    assert "spread of max Fz over Models 1, 4" in names
