"""The case table: common random numbers, seeds, scale factors, batches of whole groups."""

import numpy as np
import pandas as pd
import pytest

from fragility.campaign.cases import CASE_COLUMNS, build_case_table, irregularity_seeds, load_records
from fragility.campaign.config import parse_campaign_text
from fragility.records.spectra import calc_psa
from fragility.units import G_MPS2
from fragility.testing import fake_simulate_cases, small_campaign_text

KEY = ["record", "scale_factor", "irregularity_sample", "speed_kmh"]

MIXED = small_campaign_text(levels=(0.1, 0.2, 0.4)).replace("models = [1, 2, 3, 4]", "models = [1, 3, 4]") + """
[[ground_motions.synthetic]]
kind = "clough_penzien"
site = "firm"
count = 2
seed = 3
duration_s = 6.0
dt_s = 0.02
"""


@pytest.fixture(scope="module")
def mixed():
    campaign = parse_campaign_text(MIXED)
    records = load_records(campaign)
    return campaign, records, build_case_table(campaign, records)


def test_every_input_group_appears_once_under_each_model(mixed):
    campaign, records, cases = mixed
    assert list(cases.columns) == list(CASE_COLUMNS)
    assert len(cases) == campaign.n_cases == 3 * 3 * 2 * 2 * 3
    assert (cases.groupby(KEY + ["model"]).size() == 1).all()
    per_key = cases.groupby(KEY)["model"].apply(lambda m: tuple(sorted(m)))
    assert (per_key == (1, 3, 4)).all()
    assert len(per_key) == 3 * 3 * 2 * 2
    assert sorted(cases["record"].unique()) == sorted(r.name for r in records)
    assert cases["case_id"].tolist() == list(range(len(cases)))


def test_models_of_a_group_share_every_input(mixed):
    _, _, cases = mixed
    inputs = ["record", "im", "scale_factor", "irregularity_sample", "irregularity_seed", "speed_kmh", "duration_s",
              "batch_id", "record_spec"]
    assert (cases.groupby("group_id")[inputs].nunique() == 1).all().all()
    assert (cases.groupby("group_id").size() == 3).all()


def test_irregularity_seeds_come_from_the_master_seed(mixed):
    campaign, _, cases = mixed
    seeds = cases.groupby("irregularity_sample")["irregularity_seed"].unique()
    assert all(len(s) == 1 for s in seeds)  # one track per sample: all records, levels, speeds, models
    expected = irregularity_seeds(campaign.master_seed, campaign.track.realizations)
    assert [s[0] for s in seeds] == expected.tolist()
    assert len(set(expected)) == len(expected) and (expected >= 0).all()
    assert expected.tolist() != irregularity_seeds(campaign.master_seed + 1, 2).tolist()
    assert irregularity_seeds(7, 3)[:2].tolist() == irregularity_seeds(7, 2).tolist()  # prefix-stable
    assert cases["irregularity_seed"].dtype == np.int64


def test_scale_factors_reach_the_pga_levels(mixed):
    _, records, cases = mixed
    by_name = {r.name: r.record for r in records}
    reached = [row.scale_factor * by_name[row.record].pga_g for row in cases.itertuples()]
    np.testing.assert_allclose(reached, cases["im"], rtol=1e-12)
    np.testing.assert_allclose(cases["record_im"], [by_name[r].pga_g for r in cases["record"]], rtol=1e-12)


def test_scale_factors_reach_sa_levels():
    text = small_campaign_text(levels=(0.2, 0.5)).replace('measure = "pga_g"', 'measure = "sa_g"\nperiod_s = 0.8')
    campaign = parse_campaign_text(text)
    records = load_records(campaign)
    cases = build_case_table(campaign, records)
    rec = records[0].record
    for row in cases.drop_duplicates("im").itertuples():
        sa = calc_psa(rec.acc_mps2 * row.scale_factor, rec.dt_s, 0.8, 0.05) / G_MPS2
        assert sa == pytest.approx(row.im, rel=1e-9)
    assert (cases["im_name"] == "sa_g").all()


def test_batches_hold_whole_groups():
    text = small_campaign_text().replace("batch_size = 8", "batch_size = 10")  # 2 groups of 4 per batch
    cases = build_case_table(parse_campaign_text(text))
    assert (cases.groupby("group_id")["batch_id"].nunique() == 1).all()
    sizes = cases.groupby("batch_id").size()
    assert (sizes <= 10).all() and (sizes.iloc[:-1] == 8).all()
    assert sizes.index.tolist() == list(range(len(sizes)))
    assert cases["batch_id"].is_monotonic_increasing and cases["group_id"].is_monotonic_increasing


def test_case_table_and_synthetic_records_are_deterministic(mixed):
    campaign, records, cases = mixed
    again = load_records(parse_campaign_text(MIXED))
    for a, b in zip(records, again):
        assert a.name == b.name and a.spec == b.spec
        np.testing.assert_array_equal(a.record.acc_mps2, b.record.acc_mps2)
    pd.testing.assert_frame_equal(cases, build_case_table(campaign, again))
    synthetic = [r for r in records if r.kind == "synthetic"]
    assert [r.spec for r in synthetic] == ["records/cp_firm_seed3_00.AT2", "records/cp_firm_seed3_01.AT2"]
    assert not np.array_equal(synthetic[0].record.acc_mps2, synthetic[1].record.acc_mps2)


def test_fake_simulator_is_plausible_and_pure(mixed):
    _, _, cases = mixed
    out = fake_simulate_cases(cases)
    assert out["case_id"].tolist() == cases["case_id"].tolist()
    merged = cases.merge(out, on="case_id")
    medians = merged.groupby("im")["max_qp"].median()
    assert medians.is_monotonic_increasing
    assert not merged["derailed"].any()
    # the same case gives the same outputs whatever batch it is in
    alone = fake_simulate_cases(cases.iloc[[5]])
    pd.testing.assert_frame_equal(alone.reset_index(drop=True), out.iloc[[5]].reset_index(drop=True))
    absurd = cases.iloc[[0]].assign(scale_factor=100.0)
    assert bool(fake_simulate_cases(absurd)["derailed"].iloc[0])
