"""``fragility report``: figures, tables and index.html from a real (tiny) store and a synthetic one.

The real store is one short campaign (El Centro, 2 PGA stripes, 1 irregularity sample, Models 1-4,
0.2 s) run once per module by the real simulator; its report is built once too.
"""

import json
import os
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fragility.errors import UserInputError

TINY = """
name = "tiny"
models = [1, 2, 3, 4]
duration_s = 0.2
batch_size = 8
[track]
realizations = 1
[ground_motions]
records = ["elcentro_1940_ns"]
[intensity]
measure = "pga_g"
levels = [0.2, 0.4]
"""
LIMIT_STATES = ("qp", "dpp", "sum_q", "lift", "any")
#: figure name -> its size kind in fragility.report.plots.FIGURE_SIZES
FIGURES = {**{f"fragility_{ls}": "fragility" for ls in LIMIT_STATES},
           "model_differences": "deltas", "wheel_forces": "wheel_forces", "case_forces": "case_forces",
           "case_contact": "case_contact", "case_lift": "case_lift", "case_contact_snapshot": "case_snapshot",
           "records": "records", "irregularity": "irregularity"}
CASE_FIGURES = ("case_forces", "case_contact", "case_lift", "case_contact_snapshot")


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links = []

    def handle_starttag(self, tag, attrs):
        self.links += [v for k, v in attrs if k in ("href", "src") and v and not v.startswith("#")]


def links_of(index: Path) -> list[str]:
    parser = _Links()
    parser.feed(index.read_text(encoding="utf-8"))
    return parser.links


@pytest.fixture(scope="module")
def real_store(tmp_path_factory):
    from fragility.campaign.config import load_campaign
    from fragility.campaign.runner import run_campaign

    root = tmp_path_factory.mktemp("real")
    (root / "tiny.toml").write_text(TINY, encoding="utf-8")
    out = root / "store"
    summary = run_campaign(load_campaign(root / "tiny.toml"), out, show_progress=False)
    assert summary["status"] == "complete"
    return out


@pytest.fixture(scope="module")
def real_report(real_store):
    from fragility.report.builder import build_report

    out = real_store.parent / "report"
    return build_report(real_store, out=out, formats="png,pdf", n_bootstrap=50)


@pytest.fixture(scope="module")
def synthetic_store(tmp_path_factory):
    """A synthetic store (records not loadable) in which Model 4 exceeds no limit at all."""
    from fragility.campaign.schema import (
        SYNTHETIC_LIMITS,
        synthetic_results,
        write_results_dir,
    )

    table = synthetic_results({1: 0.3, 2: 0.35, 3: 0.4, 4: 0.45}, {m: 0.4 for m in (1, 2, 3, 4)},
                              n_records=3, n_irregularity=2, seed=3)
    m4 = table["model"] == 4
    for col, limit in SYNTHETIC_LIMITS.items():
        table.loc[m4, col] = np.minimum(table.loc[m4, col], 0.5 * limit)
    out = tmp_path_factory.mktemp("synthetic") / "store"
    write_results_dir(out, table, manifest={"campaign_name": "synthetic"})
    return out


# ---------------------------------------------------------------------------------------------
# the real store
# ---------------------------------------------------------------------------------------------

def test_every_figure_is_written_non_empty_at_its_pixel_size(real_report):
    from matplotlib.image import imread

    from fragility.report.plots import pixel_size

    out = real_report.out
    assert not [n for n in real_report.notes if not n.startswith("fragility:")]
    bounded = set(pd.read_csv(out / "fragility_bounds.csv")["limit_state"]) if (out / "fragility_bounds.csv").is_file() \
        else set()
    for name, kind in FIGURES.items():
        if name.startswith("fragility_") and name[len("fragility_"):] in bounded:
            # a limit state no model has an estimate for is a row of bounds, not an empty panel
            assert not (out / f"{name}.png").exists(), name
            continue
        png, pdf = out / f"{name}.png", out / f"{name}.pdf"
        assert png.is_file() and png.stat().st_size > 5000, name
        assert pdf.is_file() and pdf.stat().st_size > 1000, name
        image = imread(png)
        assert image.shape[:2] == pixel_size(kind), name
        assert image[..., :3].std() > 0.01, f"{name} is blank"


def test_index_links_only_existing_files_and_shows_every_figure(real_report):
    out = real_report.out
    links = links_of(out / "index.html")
    assert links, "index.html links nothing"
    for link in links:
        assert "://" not in link, f"network asset {link}"
        assert (out / link).is_file(), f"index.html links a missing file {link}"
    for name in FIGURES:
        assert f"{name}.png" in links or (name.startswith("fragility_") and "fragility_bounds.csv" in links)
    for table in ("comparison.md", "comparison.tex", "comparison_relative_differences.csv", "max_indices.md",
                  "max_indices.csv", "max_indices.tex", "fragility_table.csv"):
        assert table in links and (out / table).stat().st_size > 0
    text = (out / "index.html").read_text(encoding="utf-8")
    assert "tiny" in text and "elcentro_1940_ns" in text  # campaign metadata from manifest.json
    assert sorted(p.name for p in out.iterdir()) == real_report.files  # nothing else, nothing missing


def test_case_figures_come_from_re_running_the_case(real_store, real_report):
    """The store keeps maxima only; the representative case is simulated again under every model."""
    from fragility.report.builder import representative_group, rerun_case
    from fragility.campaign.schema import read_manifest
    from fragility.campaign.store import load_results

    assert sorted(p.name for p in real_store.iterdir()) == ["batches", "cases.parquet",
                                                                                  "manifest.json"]
    results = load_results(real_store)
    group = representative_group(results)
    assert real_report.case_id == int(group["case_id"].iloc[0])
    assert sorted(group["model"]) == [1, 2, 3, 4] and group["im"].nunique() == 1
    _, hist = rerun_case(real_store, results, read_manifest(real_store), group)
    for row in group.itertuples():
        h = hist[row.model]
        assert h["t"].iloc[-1] == pytest.approx(row.duration_s, abs=1e-3)
        # the re-run reproduces the stored maxima (histories are sampled, the peaks are not)
        peak_fy = np.abs(h["fy_w1l"]).max() / 1e3
        assert 0.95 * row.max_fy_kN_w1l <= peak_fy <= 1.001 * row.max_fy_kN_w1l
        assert h["fz_w1l"].max() / 1e3 == pytest.approx(row.max_fz_kN_w1l, rel=0.01)


def test_maxima_table_matches_the_store(real_store, real_report):
    from fragility.campaign.store import load_results

    results = load_results(real_store)
    table = pd.read_csv(real_report.out / "max_indices.csv")
    assert list(table["index"]) == ["Q/P", "ΔP/P", "ΣQ", "wheel lift", "derailed cases"]
    assert list(table["limit"][:3]) == [0.8, 0.8, 55.0]
    running = results[~results["derailed"] & ~results["diverged"]]
    for m in (1, 2, 3, 4):
        assert table.loc[0, f"Model {m}"] == pytest.approx(running.loc[running["model"] == m, "max_qp"].max())
        assert table.loc[4, f"Model {m}"] == results.loc[results["model"] == m, "derailed"].sum()
    rel = pd.read_csv(real_report.out / "comparison_relative_differences.csv")
    assert set(rel["delta"]) == {"Delta12", "Delta23", "Delta34"}


def test_a_chosen_case_and_bad_options(real_store, tmp_path):
    from fragility.report.builder import build_report

    with pytest.raises(UserInputError, match="--case 999"):
        build_report(real_store, out=tmp_path / "r", case_id=999)
    with pytest.raises(UserInputError, match="--formats"):
        build_report(real_store, out=tmp_path / "r", formats="png,gif")
    assert not (tmp_path / "r").exists()
    rep = build_report(real_store, out=tmp_path / "r", case_id=6, n_bootstrap=0)
    assert rep.case_id == 6 and (tmp_path / "r" / "case_contact_snapshot.png").is_file()


# ---------------------------------------------------------------------------------------------
# a synthetic store: a model without exceedance, records that cannot be loaded
# ---------------------------------------------------------------------------------------------

def test_model_without_exceedance_is_marked_not_identifiable(synthetic_store, tmp_path):
    from fragility.report.builder import build_report

    rep = build_report(synthetic_store, out=tmp_path / "rep", n_bootstrap=30)
    out = rep.out
    for ls in LIMIT_STATES:
        assert (out / f"fragility_{ls}.png").stat().st_size > 5000
    fits = pd.read_csv(out / "fragility_table.csv")
    m4 = fits[fits["model"] == 4]
    assert not m4["identifiable"].any() and m4["reason"].str.contains("no case exceeds").all()
    assert (m4["method"] == "bound").all() and m4["method_reason"].str.contains("theta > 0.8").all()
    assert fits[fits["model"] == 1]["identifiable"].all()
    text = (out / "index.html").read_text(encoding="utf-8")
    assert "No estimate for Model 4: no case exceeds the limit state; theta &gt; 0.8" in text
    # the cases cannot be re-run (their records are not shipped): said, not crashed
    assert any(n.startswith("case figures skipped") for n in rep.notes)
    assert "case figures skipped" in text
    for name in CASE_FIGURES + ("records",):
        assert not (out / f"{name}.png").exists()
    assert (out / "irregularity.png").is_file() and (out / "model_differences.png").is_file()
    for link in links_of(out / "index.html"):
        assert (out / link).is_file()


def test_fragility_plot_labels_each_curve_with_its_method_and_a_missing_fit_with_its_bound():
    from fragility.report.plots import new_figure, plot_fragility

    _fig, axes = new_figure("fragility")
    grid = np.array([0.1, 0.2])
    curves = [{"model": 2, "method": "bound", "im": grid, "p": np.array([np.nan, np.nan]), "lo": np.full(2, np.nan),
               "hi": np.full(2, np.nan), "stripe_im": grid, "stripe_frac": np.zeros(2), "identifiable": False,
               "bound": "no case exceeds the limit state; theta > 0.2", "theta": np.nan, "beta": np.nan,
               "ci_level": 0.9},
              {"model": 3, "method": "capacity", "im": grid, "p": np.array([0.2, 0.6]), "lo": np.array([0.1, 0.5]),
               "hi": np.array([0.3, 0.7]), "stripe_im": grid, "stripe_frac": np.array([0.25, 0.5]), "identifiable": True,
               "bound": None, "theta": 0.17, "beta": 0.3, "ci_level": 0.9}]
    plot_fragility(axes[0, 0], curves)
    labels = [t.get_text() for t in axes[0, 0].get_legend().get_texts()]
    assert "Model 2: no estimate, no case exceeds the limit state; theta > 0.2" in labels
    assert "Model 3 (capacity): θ = 0.17 g, β = 0.3" in labels
    assert axes[0, 0].get_xlabel() == "PGA (g)" and "(-)" in axes[0, 0].get_ylabel()


def test_a_failing_part_leaves_no_half_written_report(synthetic_store, tmp_path, monkeypatch):
    from fragility.report import builder as report

    out = tmp_path / "rep"
    first = report.build_report(synthetic_store, out=out, cases=False, n_bootstrap=0)
    before = sorted(p.name for p in out.iterdir())

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(report, "_maxima_section", boom)
    with pytest.raises(RuntimeError):
        report.build_report(synthetic_store, out=out, cases=False, n_bootstrap=0)
    assert sorted(p.name for p in out.iterdir()) == before == first.files  # the old report is intact
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]                # no temporary left behind


def test_after_run_skips_case_figures_for_a_stand_in_simulator(synthetic_store, tmp_path, monkeypatch):
    from fragility.report.builder import after_run

    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("FRAGILITY_SIMULATOR", "fragility.testing:fake_simulate_cases")
    extra = after_run(synthetic_store, as_json=True)
    assert "report" in extra and (tmp_path / "reports" / "store" / "index.html").is_file()
    assert any("not requested" in n for n in extra["report"]["notes"])


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------

def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fragility", "report", *map(str, args)], capture_output=True, check=False,
                          text=True, cwd=cwd, env=dict(os.environ), timeout=120)


def test_cli_json_lists_the_files_written(synthetic_store, tmp_path):
    out = tmp_path / "cli_report"
    proc = _cli(synthetic_store, "--json", "--out", out, "--bootstrap", "20")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["out"] == str(out) and "index.html" in data["files"]
    assert all((out / f).is_file() for f in data["files"])
    assert "fragility_qp.png" in data["figures"] and "max_indices.md" in data["tables"]
    assert any("case figures skipped" in n for n in data["notes"])


def test_cli_missing_dir_is_one_line_exit_2(tmp_path):
    proc = _cli(tmp_path / "nope", "--out", tmp_path / "r")
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "not found" in proc.stderr
    assert not (tmp_path / "r").exists()
