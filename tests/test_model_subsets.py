"""Campaigns that run any subset of Models 1-4: compare and report pair the models that were run.

The pairs are the neighbouring models in their order (seed §4.2 takes Delta12, Delta23, Delta34 for
Models 1-4; a [1, 4] campaign gets Delta14), and every Delta_ab in the tables is
(R_a - R_b) / R_b of the same paired cases, checked here against the store itself.
"""

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from fragility.stats import compare as cmp
from fragility.campaign import schema as rs

SUBSETS = {"one": (2,), "non_adjacent": (1, 4), "three": (1, 2, 4)}


def _store(root, models):
    table = rs.synthetic_results({m: 0.25 + 0.03 * m for m in models}, {m: 0.4 for m in models}, n_records=4,
                                 n_irregularity=2, group_corr=1.0, seed=5)
    out = root / "store"
    rs.write_results_dir(out, table, manifest={"campaign_name": "subset"})
    return out, table


def test_default_pairs_are_the_neighbouring_models_run():
    assert cmp.default_pairs([4, 1, 2, 3]) == [(1, 2), (2, 3), (3, 4)]
    assert cmp.default_pairs([4, 1]) == [(1, 4)]
    assert cmp.default_pairs([2]) == []


@pytest.mark.parametrize("shape", list(SUBSETS))
def test_report_on_every_subset_shape(shape, tmp_path):
    """One model: no comparison (said in a note); two non-adjacent or three models: Delta14 / Delta12, Delta24."""
    from fragility.report.builder import build_report

    models = SUBSETS[shape]
    store, table = _store(tmp_path, models)
    rep = build_report(store, out=tmp_path / "rep", cases=False, n_bootstrap=20)
    out = rep.out
    fits = pd.read_csv(out / "fragility_table.csv")
    assert sorted(fits["model"].unique()) == list(models)
    assert fits[fits["limit_state"] == "qp"]["identifiable"].all()
    if len(models) == 1:
        assert any("single contact model" in n for n in rep.notes)
        assert not (out / "comparison.md").exists()
        return
    pairs = list(zip(models[:-1], models[1:]))
    rel = pd.read_csv(out / "comparison_relative_differences.csv")
    assert sorted(set(rel["delta"])) == sorted(f"Delta{a}{b}" for a, b in pairs)
    a, b = pairs[-1]
    ra = table[table["model"] == a].sort_values(list(rs.PAIR_KEYS))["max_qp"].to_numpy()
    rb = table[table["model"] == b].sort_values(list(rs.PAIR_KEYS))["max_qp"].to_numpy()
    row = rel[(rel["delta"] == f"Delta{a}{b}") & (rel["index"] == "max_qp")].iloc[0]
    assert row["median"] == pytest.approx(np.median((ra - rb) / rb))
    med = pd.read_csv(out / "fragility_differences.csv")
    assert sorted(set(med["delta"])) == sorted(f"Delta{a}{b}" for a, b in pairs)
    qp = med[(med["limit_state"] == "qp") & (med["delta"] == f"Delta{a}{b}")].iloc[0]
    assert qp["method_a"] == qp["method_b"] == "capacity"
    assert qp["diff_lo"] <= qp["diff"] <= qp["diff_hi"] and qp["beta_diff_lo"] <= qp["beta_diff"] <= qp["beta_diff_hi"]
    text = (out / "index.html").read_text(encoding="utf-8")
    assert f"Δ{a}{b}" in text


def _compare(*args):
    return subprocess.run([sys.executable, "-m", "fragility", "compare", *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_compare_cli_on_models_1_and_4(tmp_path):
    """`fragility compare` of a [1, 4] store: Delta14 in every table; a pair naming an absent model is one line, exit 2."""
    store, _ = _store(tmp_path, (1, 4))
    proc = _compare(store, "--json", "--bootstrap", "30")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    for name in ("relative_differences", "disagreement", "median_differences"):
        assert data[name] and {r["pair"] for r in data[name]} == {"1-4"}, name
    assert {r["delta"] for r in data["median_differences"]} == {"Delta14"}
    bad = _compare(store, "--pairs", "1-2")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "Model 2 is not in the results (models run: 1, 4)" in bad.stderr
    one, _ = _store(tmp_path / "one", (3,))
    single = _compare(one)
    assert single.returncode == 2 and "single contact model" in single.stderr


def test_a_models_1_and_4_campaign_gets_a_full_report(tmp_path, monkeypatch):
    """`models = [1, 4]` through the runner (stand-in simulator), then the report: Delta14 everywhere, no error."""
    from fragility.campaign.config import load_campaign
    from fragility.report.builder import after_run
    from fragility.campaign.runner import run_campaign
    from fragility.testing import small_campaign_text

    monkeypatch.setenv("FRAGILITY_SIMULATOR", "fragility.testing:fake_simulate_cases")
    monkeypatch.chdir(tmp_path)
    text = small_campaign_text("m14", levels=(0.1, 0.3, 0.5)).replace("models = [1, 2, 3, 4]", "models = [1, 4]")
    (tmp_path / "m14.toml").write_text(text, encoding="utf-8")
    summary = run_campaign(load_campaign(tmp_path / "m14.toml"), tmp_path / "results", show_progress=False)
    assert summary["status"] == "complete" and summary["cases"] == 3 * 2 * 2 * 2
    extra = after_run(tmp_path / "results", as_json=True)
    assert "report_error" not in extra, extra
    out = tmp_path / "reports" / "results"
    rel = pd.read_csv(out / "comparison_relative_differences.csv")
    assert set(rel["delta"]) == {"Delta14"}
    assert set(pd.read_csv(out / "fragility_differences.csv")["delta"]) == {"Delta14"}
