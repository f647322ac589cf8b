"""The ``fragility curves`` and ``fragility compare`` commands (docs/design.md §5)."""

import json
import subprocess
import sys

import pytest

from fragility import cli
from fragility.campaign import schema as rs


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    root = tmp_path_factory.mktemp("results")
    # IDA-like, as a campaign is: a group's demand noise is the same at every stripe (group_corr = 1),
    # so its capacity is exactly lognormal and `auto` takes the capacity method
    table = rs.synthetic_results({1: 0.3, 2: 0.35, 3: 0.5, 4: 1e6}, {m: 0.4 for m in range(1, 5)}, group_corr=1.0,
                                 seed=7)
    rs.write_results_dir(root, table)
    return root


def _run(*argv):
    return subprocess.run([sys.executable, "-m", "fragility", *argv], capture_output=True, text=True, timeout=120)


def test_curves_json_on_a_parquet_store(store, tmp_path):
    """`python -m fragility curves DIR --json`: one curve per model x limit state x speed; model 4 not identifiable."""
    proc = _run("curves", str(store), "--json", "--bootstrap", "50", "--export-dir", str(tmp_path / "exp"))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    curves = out["curves"]
    assert len(curves) == 4 * 5  # 4 models x (qp, dpp, sum_q, lift, any) x 1 speed
    qp = {c["model"]: c for c in curves if c["limit_state"] == "qp"}
    assert qp[4]["identifiable"] is False and qp[4]["theta"] is None and qp[4]["reason"]
    for m, theta in ((1, 0.3), (2, 0.35), (3, 0.5)):
        c = qp[m]
        assert c["identifiable"] and c["speed_kmh"] == 300.0
        assert abs(c["theta"] - theta) < 3 * c["theta_se"]
        assert c["ci"]["level"] == 0.9 and c["ci"]["theta_bootstrap"][0] < c["theta"] < c["ci"]["theta_bootstrap"][1]
        assert c["n_cases"] == 120 and sum(s["n"] for s in c["stripes"]) == 120
    assert (tmp_path / "exp" / "nrml_fragility_qp_pga_g.xml").is_file()


def test_curves_counts_csv(tmp_path, capsys):
    """`fragility curves --counts FILE.csv --json` fits one curve without model or speed."""
    path = tmp_path / "counts.csv"
    path.write_text("im,n,k\n0.1,20,0\n0.2,20,2\n0.3,25,9\n0.45,20,12\n0.6,20,17\n0.9,10,10\n")
    assert cli.main(["curves", "--counts", str(path), "--json", "--bootstrap", "100"]) == 0
    out = json.loads(capsys.readouterr().out)
    (curve,) = out["curves"]
    assert "model" not in curve and "speed_kmh" not in curve
    assert curve["identifiable"] and 0.25 < curve["theta"] < 0.45 and curve["n_cases"] == 115
    assert curve["ci"]["n_bootstrap_ok"] == 100


def test_compare_markdown(store, capsys):
    """`fragility compare DIR --format md` prints the three tables as Markdown."""
    assert cli.main(["compare", str(store), "--format", "md", "--bootstrap", "30"]) == 0
    text = capsys.readouterr().out
    for heading in ("## relative_differences", "## disagreement", "## median_differences"):
        assert heading in text
    assert "| 1-2  | Delta12 " in text
    assert cli.main(["compare", str(store), "--json", "--table", "disagreement"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"disagreement"} and all(0 <= r["mcnemar_p"] <= 1 for r in out["disagreement"])


@pytest.mark.parametrize("argv, content", [
    (["curves", "{missing}"], None),
    (["curves", "--counts", "{csv}"], "im,n,k\n0.1,-5,0\n"),
    (["curves", "--counts", "{csv}"], "im,n,k\n0.1,5,7\n"),
    (["curves", "--counts", "{csv}"], "im,n\n0.1,5\n"),
    (["curves", "--counts", "{csv}"], "im,n,k\n0.1,five,1\n"),
    (["curves", "{csv}"], "not a results directory"),
    (["compare", "{missing}"], None),
])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, content):
    """Bad input (missing dir, negative n, k > n, missing column, non-number, not a store) -> exit 2, one stderr line."""
    csv = tmp_path / "bad.csv"
    if content is not None:
        csv.write_text(content)
    argv = [a.format(missing=tmp_path / "absent", csv=csv) for a in argv]
    assert cli.main(argv + ["--json"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"fragility {argv[0]}: error:")
    assert captured.out == ""


def test_bad_input_in_a_subprocess_has_no_traceback(tmp_path):
    """`python -m fragility curves --counts` with k > n: exit code 2, exactly one stderr line, no traceback."""
    csv = tmp_path / "bad.csv"
    csv.write_text("im,n,k\n0.1,5,7\n0.2,5,1\n")
    proc = _run("curves", "--counts", str(csv), "--json")
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr and "k > n" in proc.stderr


def test_failed_export_leaves_nothing_half_written(store, tmp_path, capsys):
    """An export directory that cannot be created -> exit 2, nothing printed, no file written."""
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert cli.main(["curves", str(store), "--bootstrap", "0", "--export-dir", str(blocker / "sub")]) == 2
    assert capsys.readouterr().out == "" and blocker.read_text() == "x"


def test_every_curve_names_its_method_and_stripe_fit(store, capsys):
    """auto on an IDA-like store: capacity for models 1-3, a bound 'theta > top stripe' for model 4, and why."""
    assert cli.main(["curves", str(store), "--json", "--bootstrap", "0", "--limit-state", "qp"]) == 0
    out = json.loads(capsys.readouterr().out)
    qp = {c["model"]: c for c in out["curves"]}
    for m in (1, 2, 3):
        assert qp[m]["method"] == "capacity" and "IDA-style" in qp[m]["method_reason"]
        gaps = [abs(s["p_fit"] - s["k"] / s["n"]) for s in qp[m]["stripes"]]
        assert max(gaps) == pytest.approx(qp[m]["max_stripe_gap"], abs=1e-5) and max(gaps) < 0.4  # p_fit: 6 digits
        assert qp[m]["details"]["n_capacity_exact"] + qp[m]["details"]["n_censored_right"] \
            + qp[m]["details"]["n_censored_left"] + qp[m]["details"]["n_capacity_interval"] == 20
    assert qp[4]["method"] == "bound" and "theta > 0.8" in qp[4]["method_reason"]
    assert any("Model 4 bound" in note for note in out["notes"])


def test_a_named_method_the_data_cannot_support_is_a_flagged_fallback(tmp_path, capsys):
    """--method msa on stripes that separate: no MLE; the curve falls back (flagged) instead of a blank."""
    table = rs.synthetic_results({1: 0.3}, {1: 0.02}, n_records=4, n_irregularity=1, group_corr=1.0,
                                 model_corr=1.0, im_levels=(0.1, 0.2, 0.4, 0.5), seed=1)
    rs.write_results_dir(tmp_path / "sep", table)
    assert cli.main(["curves", str(tmp_path / "sep"), "--json", "--method", "msa", "--limit-state", "qp"]) == 0
    (curve,) = json.loads(capsys.readouterr().out)["curves"]
    assert curve["identifiable"] and curve["method"] != "msa"
    assert curve["method_reason"].startswith("msa could not be fitted (perfect separation")
    assert 0.2 <= curve["theta"] <= 0.4


@pytest.mark.parametrize("argv, message", [
    (["curves", "{store}", "--method", "bayes"], "invalid choice: 'bayes'"),
    (["curves", "--counts", "{csv}", "--method", "capacity"], "needs the case maxima of a results directory"),
])
def test_unknown_or_unsuitable_method_is_one_line_exit_2(store, tmp_path, argv, message):
    csv = tmp_path / "c.csv"
    csv.write_text("im,n,k\n0.1,5,0\n0.2,5,3\n0.3,5,5\n")
    proc = _run(*[a.format(store=store, csv=csv) for a in argv])
    assert proc.returncode == 2 and proc.stdout == "" and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and message in proc.stderr


def test_counts_that_separate_get_the_firth_estimate_and_their_bracket(tmp_path, capsys):
    csv = tmp_path / "sep.csv"
    csv.write_text("im,n,k\n0.15,5,0\n0.25,5,0\n0.35,5,5\n0.45,5,5\n")
    assert cli.main(["curves", "--counts", str(csv), "--json", "--bootstrap", "0"]) == 0
    (curve,) = json.loads(capsys.readouterr().out)["curves"]
    assert curve["method"] == "msa-firth" and "msa could not be fitted (perfect separation" in curve["method_reason"]
    assert 0.25 < curve["theta"] < 0.35
    assert curve["details"]["theta_bracket_lo"] == pytest.approx(0.25) and curve["details"]["theta_bracket_hi"] == pytest.approx(0.35)
