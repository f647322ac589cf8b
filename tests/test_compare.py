"""Models 1-4 comparison on a hand-made results table (seed §4.2 relative differences)."""

import numpy as np
import pandas as pd
import pytest

from fragility.stats import compare as cmp
from fragility.campaign import schema as rs
from fragility import tables
from fragility.stats.curves import fit_curves

# Q/P maxima of four paired cases (rec00 @ 0.2 g, rec00 @ 0.4 g, rec01 @ 0.2 g, rec01 @ 0.4 g)
QP = {1: [0.5, 0.9, 0.63, 1.2], 2: [0.4, 0.75, 0.5, 1.0], 3: [0.4, 0.5, 0.6, 0.7], 4: [0.4, 0.5, 0.6, 0.7]}


def hand_table() -> pd.DataFrame:
    t = rs.synthetic_results({m: 0.3 for m in QP}, {m: 0.4 for m in QP}, n_records=2, n_irregularity=1,
                             im_levels=(0.2, 0.4), seed=0)
    t = t.sort_values(["model", "record", "im"]).reset_index(drop=True)
    t["max_qp"] = np.concatenate([QP[m] for m in sorted(QP)])
    return t


def test_relative_differences_equal_hand_values():
    """Delta12 = (R1 - R2)/R2 = [0.25, 0.2, 0.26, 0.2]: median 0.225, q25 0.2, q75 0.2525 (linear), min 0.2, max 0.26."""
    rel = cmp.relative_differences(hand_table(), columns=("max_qp",))
    r12 = rel[rel["pair"] == "1-2"].iloc[0]
    assert r12["delta"] == "Delta12" and r12["n_pairs"] == 4
    np.testing.assert_allclose([r12["median"], r12["q25"], r12["q75"], r12["min"], r12["max"], r12["mean"]],
                               [0.225, 0.2, 0.2525, 0.2, 0.26, 0.2275], atol=1e-12)
    # Wilcoxon signed-rank, n = 4, all R1 - R2 > 0, no ties: exact two-sided p = 2/2^4
    assert r12["wilcoxon_stat"] == 0.0 and r12["wilcoxon_p"] == pytest.approx(0.125)
    # Delta23 = [0, 0.5, -1/6, 3/7] -> median (0 + 3/7)/2; the zero difference is dropped from the
    # Wilcoxon test: ranks 1(-), 2(+), 3(+) -> W- = 1, exact p = 4/8
    r23 = rel[rel["pair"] == "2-3"].iloc[0]
    np.testing.assert_allclose([r23["median"], r23["min"], r23["max"]], [3 / 14, -1 / 6, 0.5], atol=1e-12)
    assert r23["wilcoxon_stat"] == 1.0 and r23["wilcoxon_p"] == pytest.approx(0.5)
    # Delta34: identical models -> all zeros, no test
    r34 = rel[rel["pair"] == "3-4"].iloc[0]
    assert r34["median"] == 0 and r34["max"] == 0 and np.isnan(r34["wilcoxon_p"])


def test_relative_differences_cover_every_wheel_and_wheelset():
    """The default columns are every maximum: 6 overall + 5 x 8 per wheel + 4 per wheelset, for each of 3 pairs."""
    rel = cmp.relative_differences(hand_table())
    assert len(rel) == 3 * (6 + 40 + 4)
    assert {"max_fy_kN_w3r", "max_sum_q_kN_ws4", "max_lift_mm_w1l"} <= set(rel["index"])


def test_decision_disagreement_per_stripe_equals_hand_counts():
    """Q/P > 0.8 unsafe: at 0.4 g model 1 says unsafe twice, model 2 once -> a_only = 1 of 2, exact McNemar p = 1."""
    dis = cmp.decision_disagreement(hand_table(), limit_states=["qp"])
    row = dis[(dis["pair"] == "1-2") & (dis["im"] == 0.4)].iloc[0]
    assert (row["n_pairs"], row["n_a_unsafe"], row["n_b_unsafe"], row["n_a_only"], row["n_b_only"]) == (2, 2, 1, 1, 0)
    assert row["share_a_only"] == 0.5 and row["share_b_only"] == 0.0 and row["mcnemar_p"] == 1.0
    low = dis[(dis["pair"] == "1-2") & (dis["im"] == 0.2)].iloc[0]
    assert low["n_a_only"] == low["n_b_only"] == 0 and low["mcnemar_p"] == 1.0
    assert len(dis) == 3 * 2  # 3 pairs x 2 stripes


def test_exact_mcnemar_is_binomial():
    """Exact McNemar: 5 vs 0 discordant -> 2 * 0.5^5 = 0.0625; 3 vs 1 -> 10/16; none -> 1."""
    assert cmp.mcnemar_exact(5, 0) == pytest.approx(0.0625)
    assert cmp.mcnemar_exact(3, 1) == pytest.approx(0.625)
    assert cmp.mcnemar_exact(0, 0) == 1.0


def test_median_differences_use_paired_resamples():
    """Identical models 3 and 4 -> every paired replicate of theta3 - theta4 is 0, so the CI is [0, 0]; 1 vs 2 is not."""
    results = rs.synthetic_results({1: 0.25, 2: 0.4, 3: 0.4, 4: 0.4}, {m: 0.4 for m in range(1, 5)}, n_records=6,
                                   n_irregularity=4, seed=2)
    m3 = results[results["model"] == 3]
    results = pd.concat([results[results["model"] != 4],
                         m3.assign(model=4, case_id=m3["case_id"] + 10_000)], ignore_index=True)
    curves = fit_curves(results, limit_states=["qp"], n_bootstrap=100, random_state=0)
    med = cmp.median_differences(curves).set_index("pair")
    assert med.loc["3-4", "diff"] == 0 and med.loc["3-4", "diff_lo"] == 0 and med.loc["3-4", "diff_hi"] == 0
    assert med.loc["1-2", "diff_hi"] < 0  # theta1 = 0.25 < theta2 = 0.4, resolved by the paired bootstrap
    t = curves.table.set_index("model")
    assert med.loc["1-2", "diff"] == pytest.approx(t.loc[1, "theta"] - t.loc[2, "theta"])
    assert med.loc["1-2", "rel_diff"] == pytest.approx((t.loc[1, "theta"] - t.loc[2, "theta"]) / t.loc[2, "theta"])


def test_renderers_md_csv_latex():
    """Own renderers: a pipe table with a rule line, CSV round trip, LaTeX with escaped underscores."""
    df = pd.DataFrame({"index": ["max_qp", "a|b"], "median": [0.225, np.nan], "n": [4, 2]})
    md = tables.to_markdown(df).splitlines()
    assert md == ["| index  | median |   n |", "|--------|-------:|----:|", "| max_qp |  0.225 |   4 |",
                  r"| a\|b   |        |   2 |"]
    back = pd.read_csv(__import__("io").StringIO(tables.to_csv(df)))
    assert back["median"].iloc[0] == 0.225 and back["n"].tolist() == [4, 2]
    tex = tables.to_latex(df, caption="Delta_12 & more")
    assert r"max\_qp & 0.225 & 4 \\" in tex and r"\begin{tabular}{lrr}" in tex and r"Delta\_12 \& more" in tex
    assert "-- & 2" in tex


def test_derailed_pairs_leave_the_relative_differences_and_the_maxima():
    """A derailed case's maxima (a wheelset off the rail: lift 1e33 in the store) enter no Delta and no maximum;
    the pair is counted, and its exceedance still counts in the decision disagreement."""
    from fragility.report.builder import maxima_table

    results = rs.synthetic_results({1: 0.3, 2: 0.3}, {1: 0.4, 2: 0.4}, n_records=3, n_irregularity=2, seed=4)
    clean = cmp.relative_differences(results, [(1, 2)]).set_index("index")
    hit = results.index[(results["model"] == 1)][0]
    results.loc[hit, ["derailed", "max_qp", "max_wheel_lift_mm"]] = [True, 50.0, 1e33]
    rel = cmp.relative_differences(results, [(1, 2)]).set_index("index")
    assert rel.loc["max_qp", "n_derailed_pairs"] == 1
    assert rel.loc["max_qp", "n_pairs"] == clean.loc["max_qp", "n_pairs"] - 1
    assert rel.loc["max_wheel_lift_mm", "max"] < 1e3
    table = maxima_table(results, {}).set_index("index")
    assert table.loc["wheel lift", "Model 1"] < 1e3 and table.loc["Q/P", "Model 1"] < 50
    assert table.loc["derailed cases", "Model 1"] == 1 and table.loc["derailed cases", "Model 2"] == 0
    dis = cmp.decision_disagreement(results, [(1, 2)], limit_states=["qp"])
    assert dis["n_a_unsafe"].sum() >= 1 and dis["n_pairs"].sum() == len(results) // 2
