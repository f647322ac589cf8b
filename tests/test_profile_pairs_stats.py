"""Curves, comparison and report of results that hold several wheel/rail profile pairs.

Every input group (record, irregularity sample, speed, stripe) runs under every profile pair and
model with the same random numbers (docs/design.md §4), so pairs are compared case by case like
models, and the group bootstrap (Efron & Tibshirani 1993) draws the same resamples for every pair.
The two-pair tables here are two ``synthetic_results`` calls with the same seed (the same groups
and demand noise) and a different theta per pair; the second call's case and batch ids follow the
first's, as a campaign numbers its pairs.
"""

import json
from html.parser import HTMLParser

import numpy as np
import pandas as pd
import pytest

from fragility import cli
from fragility.campaign import schema as rs
from fragility.stats import compare as cmp
from fragility.stats.curves import fit_curves, profile_pairs

REFERENCE, OTHER = ("lma", "chn60"), ("lma", "60n")


def two_pairs(theta_ref: dict, theta_other: dict, **kw) -> pd.DataFrame:
    """One results table: ``theta_ref`` under lma/chn60, ``theta_other`` under lma/60n, paired cases."""
    beta = {m: 0.4 for m in theta_ref}
    first = rs.synthetic_results(theta_ref, beta, profile_pair=REFERENCE, **kw)
    second = rs.synthetic_results(theta_other, beta, profile_pair=OTHER, **kw)
    second = second.assign(case_id=second["case_id"] + len(first),
                           batch_id=second["batch_id"] + int(first["batch_id"].max()) + 1)
    return rs.validate_results(pd.concat([first, second], ignore_index=True))


def links_of(index) -> list[str]:
    """Every href/src of an HTML file (fragment links left out)."""
    links = []

    class Links(HTMLParser):
        def handle_starttag(self, tag, attrs):
            links.extend(v for k, v in attrs if k in ("href", "src") and v and not v.startswith("#"))

    Links().feed(index.read_text(encoding="utf-8"))
    return links


def in_pair(table: pd.DataFrame, pair) -> pd.DataFrame:
    return table[(table["wheel_profile"] == pair[0]) & (table["rail_profile"] == pair[1])]


# ---------------------------------------------------------------------------------------------
# curves
# ---------------------------------------------------------------------------------------------

def test_one_curve_per_pair_and_model_recovers_its_theta():
    """msa on independent cases (group_corr = 0: the binomial likelihood is exact), 420 cases a curve:
    every (pair, model) theta and beta lies within 3 standard errors (observed information) of the
    value that generated it — the usual 3-sigma band of a correctly specified MLE."""
    theta_ref, theta_other = {1: 0.3, 2: 0.4}, {1: 0.36, 2: 0.5}
    table = two_pairs(theta_ref, theta_other, n_records=10, n_irregularity=6,
                      im_levels=(0.1, 0.2, 0.3, 0.4, 0.6, 0.8, 1.0), seed=4)
    assert profile_pairs(table) == [REFERENCE, OTHER]
    curves = fit_curves(table, limit_states=["qp"], method="msa", n_bootstrap=0)
    assert len(curves.table) == 4 and curves.profile_pairs == [REFERENCE, OTHER]
    for pair, theta in ((REFERENCE, theta_ref), (OTHER, theta_other)):
        for model, true_theta in theta.items():
            row = in_pair(curves.table, pair).set_index("model").loc[model]
            assert row["identifiable"] and row["n_cases"] == 420
            assert abs(row["theta"] - true_theta) < 3 * row["theta_se"]
            assert abs(row["beta"] - 0.4) < 3 * row["beta_se"]
            assert ("pga_g", 300.0) + pair + ("qp", model) in curves.fits


def test_a_second_pair_leaves_the_first_pairs_curves_bit_identical():
    """The reference pair's curves in a two-pair table equal those of its own table (the block's group
    list and bootstrap seed do not depend on the other pair); a table without profile columns is the
    default pair and gives the same numbers as with them."""
    kw = dict(n_records=5, n_irregularity=4, group_corr=1.0, seed=7)
    table = two_pairs({1: 0.3, 2: 0.35}, {1: 0.33, 2: 0.4}, **kw)
    alone = rs.synthetic_results({1: 0.3, 2: 0.35}, {1: 0.4, 2: 0.4}, **kw)
    both = fit_curves(table, n_bootstrap=30, random_state=2)
    own = fit_curves(alone, n_bootstrap=30, random_state=2)
    first = in_pair(both.table, REFERENCE).reset_index(drop=True)
    pd.testing.assert_frame_equal(first, own.table, check_exact=True)
    for key, est in own.fits.items():
        np.testing.assert_array_equal(both.fits[key].bootstrap_, est.bootstrap_)
    legacy = fit_curves(alone.drop(columns=list(rs.PROFILE_COLUMNS)), n_bootstrap=30, random_state=2)
    pd.testing.assert_frame_equal(legacy.table, own.table, check_exact=True)


def test_curves_json_rows_carry_the_pair(tmp_path, capsys):
    table = two_pairs({1: 0.3, 2: 0.35}, {1: 0.36, 2: 0.4}, n_records=4, n_irregularity=3, group_corr=1.0, seed=1)
    rs.write_results_dir(tmp_path / "store", table)
    assert cli.main(["curves", str(tmp_path / "store"), "--json", "--bootstrap", "0", "--limit-state", "qp"]) == 0
    curves = json.loads(capsys.readouterr().out)["curves"]
    assert sorted((c["wheel_profile"], c["rail_profile"], c["model"]) for c in curves) == \
        sorted(pair + (m,) for pair in (REFERENCE, OTHER) for m in (1, 2))


# ---------------------------------------------------------------------------------------------
# comparison
# ---------------------------------------------------------------------------------------------

def test_models_are_paired_within_each_pair():
    """Delta12 of each pair in a two-pair table equals Delta12 of that pair's own table."""
    table = two_pairs({1: 0.3, 2: 0.35}, {1: 0.36, 2: 0.5}, n_records=3, n_irregularity=2, seed=3)
    rel = cmp.relative_differences(table, [(1, 2)], columns=("max_qp", "max_dpp"))
    assert len(rel) == 2 * 2
    for pair in (REFERENCE, OTHER):
        got = in_pair(rel, pair).reset_index(drop=True)
        own = cmp.relative_differences(in_pair(table, pair), [(1, 2)], columns=("max_qp", "max_dpp"))
        pd.testing.assert_frame_equal(got, own, check_exact=True)
        assert (got["n_pairs"] == 3 * 2 * 6).all()
    dis = cmp.decision_disagreement(table, [(1, 2)], limit_states=["qp"])
    assert len(dis) == 2 * 6 and (dis["n_pairs"] == 3 * 2).all()


def test_a_pair_identical_to_the_reference_differs_by_exactly_zero():
    """Same theta, same seed: every paired case is the same, so every relative difference is 0 and every
    paired bootstrap replicate of delta theta and delta beta is 0 (interval [0, 0])."""
    table = two_pairs({1: 0.3, 2: 0.4}, {1: 0.3, 2: 0.4}, n_records=5, n_irregularity=4, group_corr=1.0, seed=5)
    curves = fit_curves(table, limit_states=["qp", "sum_q"], n_bootstrap=40, random_state=0)
    out = cmp.profile_pair_differences(table, curves)
    rel, med = out["pair_relative_differences"], out["pair_median_differences"]
    assert set(rel["profile_pair"]) == {"lma/60n"} and set(rel["reference_pair"]) == {"lma/chn60"}
    assert set(rel["model"]) == {1, 2} and (rel["n_pairs"] == 5 * 4 * 6).all()
    assert (rel[["median", "min", "max", "mean"]].to_numpy() == 0).all()
    assert len(med) == 2 * 2 and med["identifiable"].all()
    assert (med[["diff", "diff_lo", "diff_hi", "beta_diff", "beta_diff_lo", "beta_diff_hi"]].to_numpy() == 0).all()
    assert (med["n_bootstrap_ok"] == 40).all()


def test_cross_pair_delta_theta_of_0_30_against_0_36():
    """theta 0.36 under lma/60n against 0.30 under lma/chn60 (IDA-like groups, capacity fits): delta theta is
    +0.06 within 0.02 (a tenth of the spread of theta itself, the pairing removes the rest) and the paired
    bootstrap interval holds +0.06; the relative differences of Q/P are negative (a higher median, lower demand)."""
    table = two_pairs({1: 0.30}, {1: 0.36}, n_records=6, n_irregularity=4, group_corr=1.0, seed=11)
    curves = fit_curves(table, limit_states=["qp"], n_bootstrap=200, random_state=0)
    out = cmp.profile_pair_differences(table, curves)
    row = out["pair_median_differences"].iloc[0]
    assert row["method"] == row["reference_method"] == "capacity"
    assert row["diff"] == pytest.approx(0.06, abs=0.02)
    assert row["diff_lo"] < 0.06 < row["diff_hi"] and row["diff_lo"] > 0
    qp = out["pair_relative_differences"].set_index("index").loc["max_qp"]
    assert qp["max"] < 0


def test_compare_command_adds_the_profile_pair_tables(tmp_path, capsys):
    """`fragility compare --json` on two pairs: model tables per pair, and the cross-pair tables."""
    table = two_pairs({1: 0.3, 2: 0.35}, {1: 0.36, 2: 0.4}, n_records=4, n_irregularity=3, group_corr=1.0, seed=1)
    rs.write_results_dir(tmp_path / "store", table)
    assert cli.main(["compare", str(tmp_path / "store"), "--json", "--bootstrap", "20", "--limit-state", "qp"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"relative_differences", "disagreement", "median_differences", "pair_relative_differences",
                        "pair_median_differences"}
    assert {(r["wheel_profile"], r["rail_profile"]) for r in out["median_differences"]} == {REFERENCE, OTHER}
    assert {r["profile_pair"] for r in out["pair_median_differences"]} == {"lma/60n"}
    assert cli.main(["compare", str(tmp_path / "store"), "--json", "--table", "profile-pairs", "--bootstrap", "0"]) == 0
    assert set(json.loads(capsys.readouterr().out)) == {"pair_relative_differences", "pair_median_differences"}
    one = tmp_path / "one"
    rs.write_results_dir(one, in_pair(table, REFERENCE))
    assert cli.main(["compare", str(one), "--json", "--table", "profile-pairs"]) == 2
    assert "single wheel/rail profile pair" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------------------------

def test_report_draws_each_pair_and_a_profile_pairs_section(tmp_path):
    from fragility.report.builder import build_report

    table = two_pairs({1: 0.3, 2: 0.35}, {1: 0.36, 2: 0.4}, n_records=3, n_irregularity=2, seed=3)
    rs.write_results_dir(tmp_path / "store", table, manifest={"campaign_name": "two pairs"})
    rep = build_report(tmp_path / "store", out=tmp_path / "rep", cases=False, n_bootstrap=20)
    out = rep.out
    for ls in ("qp", "dpp", "sum_q", "lift", "any"):
        for slug in ("lma-chn60", "lma-60n"):
            assert (out / f"fragility_{ls}_{slug}.png").stat().st_size > 5000
        assert not (out / f"fragility_{ls}.png").exists()
    for name in ("profile_pairs.md", "profile_pairs_pair_relative_differences.csv",
                 "profile_pair_fragility_differences.csv", "profile_pair_differences.png", "profile_pair_medians.png"):
        assert (out / name).is_file(), name
    text = (out / "index.html").read_text(encoding="utf-8")
    assert ">Profile pairs</h2>" in text
    assert "lma/chn60, lma/60n (reference: the first)" in text
    links = links_of(out / "index.html")
    assert links and all((out / link).is_file() for link in links)
    fragility = pd.read_csv(out / "fragility_table.csv")
    assert set(fragility["profile_pair"]) == {"lma/chn60", "lma/60n"}
    maxima = pd.read_csv(out / "max_indices.csv")
    assert list(maxima["profile pair"].unique()) == ["lma/chn60", "lma/60n"]


def test_report_of_one_pair_has_no_profile_pairs_section(tmp_path):
    from fragility.report.builder import build_report

    table = rs.synthetic_results({1: 0.3, 2: 0.35}, {1: 0.4, 2: 0.4}, n_records=3, n_irregularity=2, seed=3)
    rs.write_results_dir(tmp_path / "store", table)
    rep = build_report(tmp_path / "store", out=tmp_path / "rep", cases=False, n_bootstrap=0)
    assert "Profile pairs" not in {item.section for item in rep.items}
    assert not list(rep.out.glob("profile_pair*")) and (rep.out / "fragility_qp.png").is_file()
    assert "profile pair" not in pd.read_csv(rep.out / "max_indices.csv").columns
