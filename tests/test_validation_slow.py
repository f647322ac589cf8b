"""Slow validation: the qualitative findings of the seed's §4.2 on case b (El Centro NS at PGA 0.3 g,
300 km/h, Models 1–4, irregularity samples 0–3 of TB/T 3352-2014, 12 s each; the same cases as
``fragility validate``), and Model 5 (Kik–Piotrowski, docs/physics.md §13) beside them on samples 0
and 1 only, since a Model 5 case-step costs about 2.3 of Model 4's (README, Performance): 216 simulated
case-seconds in all, 24 of them Model 5; 3–10 minutes on 2 cores.

Run with ``pytest -m slow tests/test_validation_slow.py``. Three findings in their dynamic form
(two-point contact, Model 2's flange force above Model 3's on every sample, |Δ34| well below |Δ23|
in the wheel-force maxima) are not produced by the present physics; they are strict xfails whose
reasons say why, so that a change that makes them hold shows up as an XPASS (and the marker must
go). Their mechanisms are asserted on the recorded flange poses replayed in the NumPy twin.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fragility.validation import metrics
from fragility.validation.runs import ValidationPlan, run_validation

sys.path.insert(0, str(Path(__file__).parent))
from _hertz_reference import hertz_stiffness  # noqa: E402

pytestmark = pytest.mark.slow
#: the irregularity samples Model 5 runs (the seed's Models 1–4 run all four)
MODEL5_SEEDS = (0, 1)


@pytest.fixture(scope="module")
def seismic():
    runs = run_validation(ValidationPlan(groups=("b",), model5_seeds=MODEL5_SEEDS))
    assert not runs.table["diverged"].any()
    return runs


def _seed_table(runs):
    """The cases of the seed's Models 1–4 (what the seed's findings are about)."""
    return runs.table[runs.table["model"] <= 4]


@pytest.fixture(scope="module")
def identical(seismic):
    """Every recorded flange pose replayed under Models 2-4 (fragility.validation.quantities)."""
    from fragility.campaign.params import load_model_params
    from fragility.validation.quantities import two_point_analysis

    return two_point_analysis(seismic, load_model_params("crh2", "crts2").vehicle)["identical_states"]


def _ids(runs, model):
    return list(runs.table.loc[runs.table["model"] == model, "case_id"])


def test_flange_contact_occurs_and_model1_stays_single_point(seismic):
    """Seed §4.2.1, Figs. 14–17: under El Centro at 0.3 g the wheels reach the flange region (region 2
    carries normal force) under every model, and Model 1 (single point, Table 1) never has more than
    one contact per wheel."""
    for m in (1, 2, 3, 4):
        assert metrics.flange_region_maxima(seismic.histories, _ids(seismic, m))["fn_kN"] > 10.0
    assert int(seismic.table.loc[seismic.table["model"] == 1, "max_contacts"].max()) == 1


@pytest.mark.xfail(strict=True, reason=(
    "not produced here: Model 4 never holds two contacts at once (max_contacts 1/2/2/1 under Models 1-4 on "
    "2026-12-22: Models 2 and 3 only on some wheel at some instant). In about half of the leading wheelset's "
    "flange-contact instants the R90 throat and the R14 root both penetrate, but the hump of the gap "
    "between them stands only ~10 um above the deepest point against 40-120 um of approach, so Delta Z < 0 runs "
    "through and seed Eq. 5 finds one zone ~16 mm wide (the LMA/CHN60 pair is conformal there; see "
    "test_flange_contacts_replayed_in_the_twin_hold_the_kernels_zone_count and the validation report's "
    "two-point section)"))
def test_multipoint_contact_appears_during_flange_contact(seismic):
    """Seed §4.2.1, Fig. 15 (t = 3.80 s): during flange contact Model 2 holds two contact points (tread and
    flange root) where Model 1 holds one; Models 2–4 share the segment search (Table 1, seed Eq. 5)."""
    t = seismic.table
    assert int(t.loc[t["model"] == 1, "max_contacts"].max()) == 1
    for m in (2, 3, 4):
        assert int(t.loc[t["model"] == m, "max_contacts"].max()) >= 2


def test_flange_contacts_replayed_in_the_twin_hold_the_kernels_zone_count(seismic):
    """Seed Eq. 5 (zones: maximal runs of ΔZ < 0), checked by a second implementation: every recorded
    flange-contact instant of the leading wheelset, replayed in the NumPy contact twin from its pose
    channels, holds as many zones as the Taichi kernel reported (max_contacts, Models 2–4); and where
    two-point contact is absent, the reason is the one the xfail above gives — in some instants both the
    throat and the root penetrate, joined through a hump lower than the approach."""
    from fragility.campaign.params import load_model_params
    from fragility.validation import flange_replay

    tables = flange_replay.replay_tables(load_model_params("crh2", "crts2").vehicle)
    t = _seed_table(seismic)
    m = flange_replay.flange_instant_margins(tables, seismic.histories, t)
    assert len(m) > 0
    for model in (2, 3, 4):
        sub = m[m["model"] == model]
        assert len(sub) > 0
        assert int(sub["zones"].max()) <= int(t.loc[t["model"] == model, "max_contacts"].max())
    if int(t.loc[t["model"] >= 2, "max_contacts"].max()) == 1:
        joined = m[m["joined"]]
        assert len(joined) > 0 and (joined["saddle_mm"] < joined["approach_mm"]).all()


def test_model2_compression_exceeds_model3_at_identical_flange_states(identical):
    """Seed §4.2.1, Fig. 16 and Eqs. 3–4: on the same wheel-rail pose Model 2's vertical-penetration
    compression δz / cos θ exceeds Model 3's normal penetration in the flange region (geometrically
    δz ≈ δn / cos θ, so δ2 / δ3 ≈ 1 / cos² θ), and with it the normal force. Every recorded flange pose
    of case b, replayed under both rules in the NumPy twin: Model 2's F_N is the larger on every one,
    and the median δ ratio lies within 10 % of 1/cos² θ at the median contact angle."""
    same = identical
    assert same["instants"] > 0
    assert same["share_fn2_above_fn3"] == 1.0 and same["fn2_over_fn3_range"][0] > 1.0
    expected = 1.0 / np.cos(np.radians(same["angle_deg_median"])) ** 2
    assert same["delta2_over_delta3_median"] == pytest.approx(expected, rel=0.1)


def test_stiffness_formula_matters_less_than_compression_rule_at_identical_flange_states(identical):
    """Seed §4.2.1, Figs. 16–18 and §6: the normal-contact stiffness formula (Model 3, empirical Eq. 7, against
    Model 4, Hertz Eq. 8) changes the flange-region normal force less than the compression rule does (Model 2,
    Eq. 4, against Model 3, Eq. 3). On every recorded flange pose of case b, replayed under Models 2, 3 and 4 in the
    NumPy twin, with the seed's Δ23 = F2/F3 − 1 and Δ34 = F3/F4 − 1: the largest |Δ34| is under half the largest
    |Δ23| (the seed's criterion of Fig. 18, here on the same pose rather than on dynamic maxima)."""
    same = identical
    assert same["instants"] > 0
    assert same["abs_delta34_max"] < 0.5 * same["abs_delta23_max"]


@pytest.mark.xfail(strict=True, reason=(
    "not produced here: the flange-region maxima of Models 2 and 3 differ by under 3 % (118.3 and 118.9 kN over "
    "four samples on 2026-12-22) and Model 3's is the larger on some samples. The flange is reached "
    "briefly, at the R90 throat and lower R14 root (10-35 deg), where the force is set by the wheelset's momentum "
    "rather than by the compression formula: Model 2's larger delta per unit of geometric penetration "
    "(1.15-2.1x at the recorded flange poses, test_model2_compression_exceeds_model3_at_identical_flange_states) "
    "just makes it penetrate less"))
def test_model2_flange_normal_force_exceeds_model3(seismic):
    """Seed §4.2.1, Fig. 16d: the vertical-penetration compression of Model 2 (δ = δz / cos θ, seed Eq. 4)
    overestimates the flange-region normal force against the normal penetration of Model 3 (Eq. 3):
    297.72 kN against 87.02 kN. Asserted on the largest flange-region F_N over wheels and samples, and
    sample by sample (never smaller)."""
    h = seismic.histories
    fn = {m: metrics.flange_region_maxima(h, _ids(seismic, m))["fn_kN"] for m in (2, 3)}
    assert fn[2] > fn[3]
    t = _seed_table(seismic)
    for seed in t["irregularity_seed"].unique():
        per = {m: metrics.flange_region_maxima(
            h, list(t.loc[(t["model"] == m) & (t["irregularity_seed"] == seed), "case_id"]))["fn_kN"] for m in (2, 3)}
        assert per[2] >= per[3] * (1 - 1e-9)


@pytest.mark.xfail(strict=True, reason=(
    "not produced here: Models 2 and 3 differ little because the flange is reached only briefly and at moderate "
    "angles, and Model 4's Hertz K on the conformal LMA tread (9.2e10-1.2e11 N/m^1.5 with the patch on the 1:40 line "
    "or the R450 arc) against Model 3's empirical 1.14e11 moves its peaks as much (the full validation of "
    "2026-12-22: largest |Delta34| 0.88 against largest |Delta23| 1.41, not under half)"))
def test_model3_and_model4_differ_much_less_than_model2_and_model3(seismic):
    """Seed §4.2.1, Fig. 18 and §6: the stiffness formula matters least (Δ34 from 6.04 to 23.55 %), the
    compression algorithm most (Δ23 from 48.97 to 339.50 %). Asserted on the maximum wheel forces Fz, Fy of
    all wheels and samples: the largest |Δ34| is under half the largest |Δ23|."""
    ranges = metrics.delta_ranges(_seed_table(seismic))
    largest = {k: max(abs(v) for v in ranges[k]) for k in ("Delta23", "Delta34")}
    assert np.isfinite(largest["Delta23"]) and largest["Delta34"] < 0.5 * largest["Delta23"]


def _kp_over_hertz_on_an_elliptic_gap(A: float, B: float, eps: float = 0.55, E: float = 2.06e11,
                                      nu: float = 0.3) -> float:
    """N_KP / N_Hertz at equal approach δ on the gap A x² + B y² (independent of δ: both scale as δ^1.5).
    KP's virtual region is the ellipse A x² + B y² < ε δ with a Hertzian pressure, so N_KP = (2/3) π E* δ a / K(e),
    a its major semi-axis (docs/physics.md §13; tests/test_kik_piotrowski.py); Hertz from Johnson (1985) §4.2
    (tests/_hertz_reference.py)."""
    from scipy.special import ellipk

    delta = 1e-4
    e_star = E / (2.0 * (1.0 - nu * nu))
    semi = sorted((math.sqrt(eps * delta / A), math.sqrt(eps * delta / B)))
    n_kp = 2.0 / 3.0 * math.pi * e_star * delta * semi[1] / ellipk(1.0 - (semi[0] / semi[1]) ** 2)
    return n_kp / (hertz_stiffness(A, B, E, nu)[0] * delta ** 1.5)


def test_model5_tread_stiffness_is_model4_hertz_times_the_kik_piotrowski_factor(seismic):
    """Model 5 on the tread under El Centro (zone 1 of every wheel, the median over the recorded instants in
    contact, samples 0 and 1): its equivalent stiffness F_N / δ^1.5 over Model 4's Hertz K on the same samples
    equals Kik–Piotrowski's closed-form factor on an elliptic gap, N_KP / N_Hertz at equal approach, for the tread's
    curvatures (1:40 line, transverse curvature 0, at the nominal rolling radius r: A = cos(atan(1/40)) / (2r);
    CHN60's R300 crown: B = 1/(2 × 0.3 m)): 1.048, close to sqrt(2 ε) = 1.049 of a sphere. The tread contact on
    this pair is Hertzian (an elliptic gap), so there the non-Hertzian model differs from Hertz only by KP's
    virtual penetration ε = 0.55. Tolerance 3 %: Model 4's K follows the patch-averaged curvature (1:40 line to
    R450 arc, README 'Patch-averaged curvatures'), Model 5 the strips of the real profiles."""
    from fragility.campaign.params import load_model_params

    t = seismic.table
    k = {m: np.median(metrics.active_stiffness(
        seismic.histories, list(t.loc[(t["model"] == m) & t["irregularity_seed"].isin(MODEL5_SEEDS), "case_id"]), 1))
        for m in (4, 5)}
    r = load_model_params("crh2", "crts2").vehicle["nominal_radius_m"]
    expected = _kp_over_hertz_on_an_elliptic_gap(math.cos(math.atan(1.0 / 40.0)) / (2.0 * r), 1.0 / (2.0 * 0.3))
    assert expected == pytest.approx(math.sqrt(2.0 * 0.55), rel=0.01)
    assert k[5] / k[4] == pytest.approx(expected, rel=0.03)
