"""Model 5 (Kik–Piotrowski) in the batch kernel: the Taichi strips against the NumPy reference,
the simulator and a campaign with Models 4 and 5, the Δ45 comparison (docs/physics.md §13).

The reference is :mod:`kernels.kik_piotrowski` (NumPy, 0.05 mm wheel samples, 0.1 mm strips,
12 Gauss points), itself checked against closed forms in tests/test_kik_piotrowski.py; the batch
kernel runs on its own 0.2 mm wheel samples (parabolic g between them, strips of at most 0.2 mm).
"""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("taichi")

from _model5_states import placed_states  # noqa: E402
from kernels import contact, kik_piotrowski as kp, profiles  # noqa: E402
from kernels.contact_tables import Assembly, C, build_tables  # noqa: E402

#: static states of the left wheel (y m, roll rad, depth below first touch m): tread centred, tread
#: 3 mm, tread 6 mm rolled, throat and root as one zone (9.1 mm), flange flank at 9.5 and 10 mm
STATES = {"tread 0": (0.0, 0.0, 0.083e-3), "tread 3": (3e-3, 0.0, 0.1e-3), "tread 6": (6e-3, 2e-3, 0.1e-3),
          "throat+root 9.1": (9.1e-3, 5e-4, 0.1e-3), "flange 9.5": (9.5e-3, 4e-3, 0.15e-3),
          "flange 10": (10e-3, 5.24e-3, 0.2e-3)}


@pytest.fixture(scope="module")
def both():
    """NumPy Model 5 on its fine tables and the Taichi Model 5 (and Model 4) on the kernels' tables."""
    fine = build_tables(profiles.lma_wheel(), profiles.chn60_rail(), Assembly(), wheel_step_mm=kp.WHEEL_STEP_MM)
    coarse = build_tables(profiles.lma_wheel(), profiles.chn60_rail(), Assembly())
    states = placed_states(fine, STATES)
    ref = [kp.wheel_patches(fine, st, 0) for st in states]
    return ref, contact.solve_static(coarse, states, 5), contact.solve_static(coarse, states, 4)


@pytest.mark.parametrize("i, name", list(enumerate(STATES)))
def test_taichi_model5_matches_the_numpy_reference(both, i, name):
    """Per state one zone, one patch: F_N within 1 % of kernels.kik_piotrowski (measured: tread
    < 0.01 %, the merged throat/root patch -0.06 %, the 1.6 mm flange patches +0.2 / +0.3 %), the
    contact angle within 0.05 deg, the lateral width within 2 %; the approach is Model 4's (the same
    zone's deepest normal penetration, seed Eq. 3)."""
    ref, m5, m4 = both
    (p,) = ref[i]
    assert int(m5["counts"][i, 0]) == 1
    c = m5["contacts"][i, 0, 0]
    assert c[C["delta"]] == m4["contacts"][i, 0, 0, C["delta"]]
    # at 10 mm the kernels' normal search finds a 0.5 % smaller approach than the NumPy twin's
    # (their penetrations differ on the flank, docs/physics.md §13); elsewhere within 0.01 %
    assert c[C["delta"]] == pytest.approx(p["delta"], rel=0.01)
    assert c[C["normal_force"]] == pytest.approx(p["normal_force"], rel=0.01), name
    assert math.degrees(c[C["contact_angle"]]) == pytest.approx(math.degrees(p["contact_angle"]), abs=0.05)
    width = p["s"][-1] - p["s"][0] + p["ds"]
    assert 2.0 * c[C["semi_axis_lateral"]] == pytest.approx(width, rel=0.02)
    assert c[C["k"]] == pytest.approx(c[C["normal_force"]] / c[C["delta"]] ** 1.5, rel=1e-12)
    assert c[C["pos_y"]] == pytest.approx(p["ref_y"], abs=0.1e-3)


def test_model5_differs_from_hertz_where_the_patch_is_conformal(both):
    """Where throat and root penetrate as one zone (y = 9.1 mm) Hertz (Model 4, its B held by
    PATCH_B_FLOOR) carries 28 % less than KP's strips on the same approach; on the centred tread
    the two agree within 10 % (KP with eps = 0.55 against Hertz, tests/test_kik_piotrowski.py)."""
    _, m5, m4 = both
    ratio = m5["contacts"][:, 0, 0, C["normal_force"]] / m4["contacts"][:, 0, 0, C["normal_force"]]
    assert 1.0 < ratio[0] < 1.10
    assert ratio[3] > 1.25


def test_elliptic_k_minus_e_by_agm_against_scipy():
    """K(k) - E(k) from the AGM (kernels.kik_piotrowski_ti.k_minus_e) against SciPy's ellipkm1 /
    ellipe for complementary moduli from 1e-8 to 1 (Abramowitz & Stegun 17.6): 1e-9 down to k' = 1e-5,
    5e-7 at 1e-8."""
    import taichi as ti
    from scipy.special import ellipe, ellipkm1

    from kernels import kik_piotrowski_ti, runtime

    runtime.init()
    kp_c = np.array([1e-8, 1e-5, 1e-3, 0.05, 0.3, 0.7, 0.999999])
    out = np.zeros_like(kp_c)

    @ti.kernel
    def agm(x: ti.types.ndarray(), y: ti.types.ndarray()):
        for i in range(x.shape[0]):
            y[i] = kik_piotrowski_ti.k_minus_e(x[i])

    agm(kp_c, out)
    m1 = kp_c ** 2
    exact = ellipkm1(m1) - ellipe(1.0 - m1)
    # the strips' Gauss points keep k' above about 1e-4 (u >= 0.013 L on a 0.1 mm half-strip, a ~ 5 mm)
    np.testing.assert_allclose(out[1:], exact[1:], rtol=1e-9)
    assert out[0] == pytest.approx(exact[0], rel=1e-6)


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fragility", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=600, env={**os.environ})


def test_simulate_model_5_loads_the_wheels(tmp_path):
    """`fragility simulate --model 4 5` (El Centro 0.3 g, 0.1 s, 300 km/h): Model 5 carries the
    car (largest Fz about the static wheel load of 70 kN; tests/test_simulator.py's bounds), neither
    derails nor diverges, and its maxima lie within 5 % of Model 4's on the tread; the tracked (the
    default) and the plain contact search give the same maxima to the bit (docs/design.md, the contact searches:
    Model 5's zones are Model 4's)."""
    outs = {}
    for search in ("tracked", "plain"):
        p = run_cli("simulate", "--model", "4", "5", "--record", "elcentro_1940_ns", "--pga-g", "0.3", "--duration-s",
                    "0.1", "--contact-search", search, "--out", tmp_path / search, "--json")
        assert p.returncode == 0, p.stderr
        outs[search] = json.loads(p.stdout)["cases"]
    assert outs["tracked"] == outs["plain"]
    cases = {c["model"]: c for c in outs["tracked"]}
    m4, m5 = cases[4], cases[5]
    assert not (m5["derailed"] or m5["diverged"])
    assert 60.0 < m5["max_fz_kN"] < 90.0 and m5["max_contacts"] >= 1
    assert m5["max_fz_kN"] == pytest.approx(m4["max_fz_kN"], rel=0.05)
    assert (tmp_path / "tracked" / "timeseries.parquet").exists()


def test_model5_through_flange_contact_warm_search_is_exact(tmp_path):
    """Under the 1.5 Hz, 0.36 g lateral sine of tests/test_simulator.py (flange contact, Q/P above
    1.2) Model 5 runs stably beside Model 4 (Q/P within 10 % of it), and the warm search gives its
    run to the last bit of the plain scan (the searches treat Model 5 as Model 4)."""
    from fragility.campaign.simulation import SimulationSettings, run_cases

    t = np.arange(0, 1.0, 0.005)
    path = tmp_path / "sine3g.txt"
    path.write_text("# units: g\n" + "\n".join(f"{a:.4f} {3.0 * np.sin(2 * np.pi * 1.5 * a):.6f}" for a in t))
    import pandas as pd

    cases = pd.DataFrame({"case_id": [0, 1], "model": [4, 5], "record": [str(path)] * 2, "scale_factor": [0.12] * 2,
                          "irregularity_seed": [3, 3], "speed_kmh": [300.0] * 2, "duration_s": [0.6] * 2})
    warm = run_cases(cases, SimulationSettings()).table
    plain = run_cases(cases, SimulationSettings(fast_contact_scan=False)).table
    cols = [c for c in warm.columns if c.startswith("max_")] + ["t_stop_s"]
    np.testing.assert_array_equal(warm[cols].to_numpy(), plain[cols].to_numpy())
    assert not warm["diverged"].any() and warm["max_qp"].min() > 1.2
    assert warm["max_qp"].iloc[1] == pytest.approx(warm["max_qp"].iloc[0], rel=0.10)


CAMPAIGN = """\
name = "m45"
master_seed = 7
models = [4, 5]
duration_s = 0.1
dt_s = 1.0e-4
batch_size = 8

[vehicle]
speeds_kmh = [300.0]

[track]
realizations = 2

[ground_motions]
records = ["elcentro_1940_ns"]

[intensity]
measure = "pga_g"
levels = [0.3]
"""


def test_campaign_with_models_4_and_5_compares_delta45(tmp_path):
    """A campaign with `models = [4, 5]` runs on the real simulator (2 irregularity samples x 2
    models), its store holds both models, its report shows both, and `fragility compare` gives
    Delta45 = (R4 - R5)/R5 (fragility.stats.compare.default_pairs) for every maximum, computed from
    the store."""
    (tmp_path / "m45.toml").write_text(CAMPAIGN)
    p = run_cli("run", "m45.toml", "--out", "store", "--json", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    summary = json.loads(p.stdout)
    assert summary["cases"] == 4 and summary["derailed"] == 0 and summary["diverged"] == 0
    # the report that `fragility run` writes shows Model 5 like the others (its curves, Delta45, the
    # representative case re-run under both models)
    html = (tmp_path / summary["report"]["out"] / "index.html").read_text(encoding="utf-8")
    assert "Δ45" in html and "Models 4, 5" in html
    p = run_cli("compare", tmp_path / "store", "--json", "--table", "relative")
    assert p.returncode == 0, p.stderr
    rows = json.loads(p.stdout)["relative_differences"]
    assert {r["delta"] for r in rows} == {"Delta45"} and all(r["n_pairs"] == 2 for r in rows)
    from fragility.campaign.store import load_results

    res = load_results(tmp_path / "store").sort_values(["model", "irregularity_sample"])
    r4, r5 = (res[res["model"] == m]["max_fz_kN"].to_numpy() for m in (4, 5))
    row = next(r for r in rows if r["index"] == "max_fz_kN")
    assert row["median"] == pytest.approx(np.median((r4 - r5) / r5))


def test_default_pairs_measure_every_model_against_model_5():
    """Neighbouring pairs, and where Model 5 was run each other model against it (issue 21)."""
    from fragility.stats.compare import default_pairs

    assert default_pairs([1, 2, 3, 4, 5]) == [(1, 2), (2, 3), (3, 4), (4, 5), (1, 5), (2, 5), (3, 5)]
    assert default_pairs([5, 4]) == [(4, 5)]
    assert default_pairs([1, 3, 5]) == [(1, 3), (3, 5), (1, 5)]
    assert default_pairs([1, 2, 3, 4]) == [(1, 2), (2, 3), (3, 4)]


@pytest.mark.parametrize("args", [
    ("simulate", "--model", "6"),
    ("simulate", "--model", "0"),
    ("limits", "--models", "4,6"),
    ("compare", "nowhere", "--pairs", "4-6"),
])
def test_unknown_model_numbers_are_one_line_exit_2(tmp_path, args):
    p = run_cli(*args, cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_models_against_model5_table_takes_medians_and_leaves_derailed_pairs_out():
    """fragility.validation.model5_reference: per pair and Model k the median over samples of
    (M_k - M_5) / M_5, computed by hand here; a sample where either model derailed is left out."""
    import pandas as pd

    from fragility.validation.model5_reference import against_model5

    rows = []
    for seed, (qp4, qp5, derailed4) in enumerate([(0.60, 0.50, False), (0.44, 0.40, False), (9.0, 0.5, True)]):
        for m, qp, der in ((4, qp4, derailed4), (5, qp5, False)):
            rows.append({"wheel_profile": "lma", "rail_profile": "chn60", "model": m, "irregularity_seed": seed,
                         "derailed": der, "max_qp": qp, "max_dpp": 0.5, "max_sum_q_kN": 50.0,
                         "flange_fn_kN": 10.0 * m + seed})
    out = against_model5(pd.DataFrame(rows))
    r = out[out["model"] == 4].iloc[0]
    assert r["samples"] == 2
    assert r["max_qp_vs_m5"] == pytest.approx(np.median([0.60 / 0.50 - 1, 0.44 / 0.40 - 1]))
    assert r["max_dpp_vs_m5"] == 0.0
    assert r["flange_fn_kN"] == 41.0 and r["flange_fn_kN_m5"] == 51.0


def test_models_against_model5_markdown_marks_a_pair_with_no_sample_left():
    """A model whose every sample derails (or Model 5's) has nothing to compare: the README table
    says so in words, with dashes, instead of printing nan."""
    import pandas as pd

    from fragility.validation.model5_reference import against_model5, markdown

    rows = [{"wheel_profile": "lma", "rail_profile": "60n", "model": m, "irregularity_seed": 0, "derailed": m == 1,
             "max_qp": 0.5, "max_dpp": 0.4, "max_sum_q_kN": 40.0, "flange_fn_kN": 5.0} for m in (1, 2, 3, 4, 5)]
    table = markdown(against_model5(pd.DataFrame(rows)))
    assert "nan" not in table
    assert "| lma/60n | 1 | — | — | — | — | 0 (every sample derails under Model 1 or 5) |" in table
    assert "| lma/60n | 4 | +0.0 % | +0.0 % | +0.0 % | 5.0 / 5.0 | 1 |" in table
