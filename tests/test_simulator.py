"""The batch simulator: static equilibrium, rest, batch invariance, flags, window truncation."""

import numpy as np
import pandas as pd
import pytest

from fragility.campaign.params import load_model_params, load_simulation_criteria
from fragility.campaign.settings import CONTACT_SEARCHES
from fragility.campaign.simulation import SimulationSettings, run_cases
from fragility.units import G_MPS2

ELCENTRO_PGA_G = 0.31882


def _cases(n, **kw):
    base = dict(case_id=range(n), model=[1 + i % 4 for i in range(n)], record=["none"] * n, scale_factor=[0.0] * n,
                irregularity_seed=[-1] * n, speed_kmh=[0.0] * n, duration_s=[0.05] * n)
    base.update(kw)
    return pd.DataFrame(base)


def test_static_equilibrium_carries_the_car_weight():
    """At rest every wheel carries m_total g / 8 (m_total from the vehicle data file: car body, two
    bogies, four wheelsets) within 0.5 %, under every contact model."""
    params = load_model_params()
    v = params.vehicle
    expected = (v["car_mass_kg"] + 2 * v["bogie_mass_kg"] + 4 * v["wheelset_mass_kg"]) * G_MPS2 / 8 / 1e3
    res = run_cases(_cases(4, duration_s=[0.01] * 4))
    fz = res.table[[c for c in res.table.columns if c.startswith("max_fz_kN_w")]].to_numpy()
    assert np.allclose(fz, expected, rtol=5e-3)
    assert (res.table["max_dpp"].abs() < 1e-6).all()


def test_state_stays_at_equilibrium_at_rest():
    """No speed, no irregularity, no ground motion: after 1 s no vehicle DOF has drifted by 1e-9 m
    (or rad) from the static state (Newton's first law; the static solve is consistent with the
    kernel's forces, the track stiffness being probed from them)."""
    from kernels import batch
    from kernels.contact_tables import build_tables
    from kernels.layout import VEHICLE_END

    params = load_model_params()
    tables = build_tables(wheel_step_mm=0.5)
    cases = {"model": np.array([4]), "speed_mps": np.zeros(1), "duration_s": np.ones(1), "record": np.array([-1])}
    res = batch.run_batch(tables, params.vp, params.tp, cases, [], np.zeros((1, 4, 100)), 0.25,
                          criteria=load_simulation_criteria())
    assert res["status"][0] == batch.STATUS_DONE
    assert np.max(np.abs(res["final_state"][0, :VEHICLE_END])) < 1e-9


def _seismic(n, seed0=3):
    return _cases(n, record=["elcentro_1940_ns"] * n, scale_factor=[0.3 / ELCENTRO_PGA_G] * n,
                  irregularity_seed=[seed0 + i // 4 for i in range(n)], speed_kmh=[300.0] * n, duration_s=[0.3] * n)


def test_pruned_and_warm_contact_searches_give_the_same_run():
    """The scan's pruning (block skipping, skipped normal solves; kernels.contact.segment_search) and the warm start (kernels.contact.warm_window: only the
    window near the last full scan's contacts, while the trace points have provably moved less
    than its margin) leave a seismic run of every model unchanged to the last bit: the maxima
    equal those of the sample-by-sample, fully converged scan; so does the fast search's coarse
    ranking of zone interiors (kernels.contact.zone_deepest) and the tracked search's concave
    windows (kernels.contact.zone_track). The warm window must actually carry most searches and the
    fast and tracked searches evaluate fewer samples, or the comparison would prove nothing about
    them."""
    cases = _seismic(4).assign(duration_s=0.3)
    runs = {name: run_cases(cases, SimulationSettings(**flags)) for name, flags in CONTACT_SEARCHES.items()}
    cols = [c for c in runs["plain"].table.columns if c.startswith("max_")]
    assert (runs["plain"].table["max_fz_kN"] > 0).all()
    for name in ("scan", "warm", "fast", "tracked"):
        np.testing.assert_array_equal(runs[name].table[cols].to_numpy(), runs["plain"].table[cols].to_numpy())
    assert min(runs["warm"].warm_search_fraction.values()) > 0.5
    assert max(runs["scan"].warm_search_fraction.values()) == 0.0
    # each search does less work than the one before it (wheel samples evaluated, counted by the
    # kernel): the fast search's coarse blocks and the tracked search's windows are in use, or
    # their equality would prove nothing
    work = {name: np.mean(list(r.samples_per_search.values())) for name, r in runs.items()}
    assert work["tracked"] < 0.7 * work["fast"] < 0.9 * work["warm"] < 0.9 * work["scan"] < 0.9 * work["plain"]


def test_batch_invariance():
    """A case's maxima do not depend on its batch companions or their order (1e-9 relative)."""
    cases = _seismic(8)
    together = run_cases(cases).table.set_index("case_id")
    reverse = run_cases(cases.iloc[::-1].reset_index(drop=True)).table.set_index("case_id")
    alone = run_cases(cases.iloc[[5]].reset_index(drop=True)).table.set_index("case_id")
    cols = [c for c in together.columns if c.startswith("max_")]
    assert np.allclose(together.loc[:, cols], reverse.loc[together.index, cols], rtol=1e-9, atol=1e-12)
    assert np.allclose(together.loc[[5], cols], alone.loc[[5], cols], rtol=1e-9, atol=1e-12)
    assert together["max_fz_kN"].gt(40).all()          # the cases are in contact and loaded


def test_absurd_shaking_derails_and_stops_alone(tmp_path):
    """A 3 g, 1.5 Hz lateral sine is flagged derailed and stops early; the ordinary cases of its batch
    run to the end, finite and unaffected (same maxima as without it)."""
    t = np.arange(0, 2.0, 0.005)
    path = tmp_path / "sine3g.txt"
    path.write_text("# units: g\n" + "\n".join(f"{a:.4f} {3.0 * np.sin(2 * np.pi * 1.5 * a):.6f}" for a in t))
    normal = _seismic(3)
    violent = normal.iloc[[0]].assign(case_id=99, record=str(path), scale_factor=1.0, duration_s=1.5)
    mixed = run_cases(pd.concat([normal, violent], ignore_index=True)).table.set_index("case_id")
    assert bool(mixed.loc[99, "derailed"]) and mixed.loc[99, "t_stop_s"] < 1.5
    # a wheel thrown beside its rail counts as lifted by the flange height (28 mm), not by a sentinel
    assert 20.0 < mixed.loc[99, "max_wheel_lift_mm"] < 100.0
    assert not mixed.loc[[0, 1, 2], "derailed"].any() and not mixed["diverged"].any()
    alone = run_cases(normal).table.set_index("case_id")
    cols = [c for c in alone.columns if c.startswith("max_")]
    assert np.allclose(mixed.loc[[0, 1, 2], cols], alone[cols], rtol=1e-9, atol=1e-12)
    assert np.isfinite(mixed.loc[[0, 1, 2], cols].to_numpy()).all()


def test_track_stiffness_is_symmetric_and_positive_definite():
    """The track's internal forces are those of springs and beams (a conservative elastic system):
    the stiffness probed from the kernel is symmetric, and positive definite once the clamped ends
    are removed."""
    from kernels import batch, statics
    from kernels.layout import FF_END, TP, rail_offset

    params = load_model_params()
    tp = params.tp.copy()
    tp[TP["n_nodes"]] = 12
    K = statics.track_stiffness(tp)
    assert np.allclose(K, K.T, rtol=1e-9, atol=1e-6 * np.abs(K).max())
    n = 12
    drop = set()
    for side in range(2):
        for j in (0, n - 1):
            o = rail_offset(n, side, j) - FF_END
            drop.update(range(o, o + 5))
    keep = [k for k in range(K.shape[0]) if k not in drop]
    assert np.linalg.eigvalsh(K[np.ix_(keep, keep)]).min() > 0
    assert batch.window_nodes(params.vp, params.tp) > n


def test_window_length_does_not_change_peak_forces():
    """Doubling the window margins behind and ahead of the car changes the peak wheel-rail forces of a
    seismic case by less than 2 % (the vehicle-induced track response is local)."""
    import fragility.campaign.simulation as sim
    from kernels.layout import TP

    cases = _seismic(1).assign(duration_s=0.5)
    short = run_cases(cases).table
    setup = sim._model_setup(SimulationSettings())
    tp0 = setup["params"].tp.copy()
    try:
        setup["params"].tp[TP["window_behind_m"]] *= 2
        setup["params"].tp[TP["window_ahead_m"]] *= 2
        setup["static"].clear()
        long = run_cases(cases).table
    finally:
        setup["params"].tp[:] = tp0
        setup["static"].clear()
    for col in ("max_fy_kN", "max_fz_kN", "max_sum_q_kN"):
        assert long[col][0] == pytest.approx(short[col][0], rel=0.02)


def _ordinary_running_front_left(duration_s, seed):
    """Models 1-4 on the same TB/T 3352 track sample at 300 km/h, no ground motion: per model the
    peak |Fy| and Fz of the leading left wheel after the irregularity fade-in, and Model 4's
    tread stiffness while the tread carries load."""
    cases = _cases(4, model=[1, 2, 3, 4], irregularity_seed=[seed] * 4, speed_kmh=[300.0] * 4,
                   duration_s=[duration_s] * 4)
    res = run_cases(cases, history_case_ids=range(4), history_decimation=5)
    out = []
    for m in range(4):
        h = res.histories[m]
        h = h[h["t"] > 0.4]
        out.append((h["fy_w1l"].abs().max(), h["fz_w1l"].max(), h["k_z1_w1l"][h["fn_z1_w1l"] > 0]))
    return out


def _assert_models_agree_and_model4_tread_k(rows):
    fy = np.array([r[0] for r in rows])
    fz = np.array([r[1] for r in rows])
    assert np.ptp(fy) / fy.mean() < 0.05
    assert np.ptp(fz) / fz.mean() < 0.05
    k4 = rows[3][2]
    # seed §4.1: Model 4's K on the tread stays near 9.2e10 N/m^1.5 (1:40 tread on the R300 crown,
    # the patch reaching onto R450: 9.2e10 here, kernels/contact.py); Models 1-3 use Eq. 7's 1.14e11
    assert k4.median() == pytest.approx(9.2e10, rel=0.05)
    assert k4.quantile(0.05) > 8.5e10 and k4.quantile(0.95) < 1.25e11
    for r in rows[:3]:
        assert r[2].median() == pytest.approx(1.14e11, rel=0.01)


def test_ordinary_running_models_agree_on_the_leading_wheel():
    """Seed §4.1 / Fig. 13: without ground motion the four contact models give the same wheel forces
    on the left wheel of the first wheelset (peaks within 5 %), and Model 4's tread K stays near 9.2e10."""
    _assert_models_agree_and_model4_tread_k(_ordinary_running_front_left(1.2, seed=1))


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_ordinary_running_models_agree_over_six_seconds(seed):
    """The same as the fast test over 6 s of running (500 m of track) on two track samples, where the
    leading wheel's contact crosses the 1:40 / R450 joint: with the curvatures at the contact point
    Model 4's K jumped there (9.07e10 -> 1.20e11) and its peaks rose 5-26 % above Models 1-3; with
    the patch-averaged curvatures (kernels.contact.patch_curvature) they agree."""
    _assert_models_agree_and_model4_tread_k(_ordinary_running_front_left(6.0, seed=seed))


def test_warm_contact_search_is_exact_through_flange_contact_and_lift(tmp_path):
    """Under a 1.5 Hz, 0.36 g lateral sine (33 mm: flange contact, Q/P near 1.5, and a wheel lifted
    over a millimetre) the warm start's fall-backs (a window with no contact, motion beyond its
    margin) keep every model's run equal to the last bit to that of the scan without it, and so
    do the fast search's coarse zones (ranked at block ends, kernels.contact.zone_deepest) and the
    tracked search's concave windows (kernels.contact.zone_track, the default search), and the
    scan's pruning against the sample-by-sample scan, but for the lift of a wheel off its rail
    (within 1e-12 mm, below). (Until 2026-12-22 the scan ranked with
    fewer Newton iterations than the plain scan; on this run, after a round-off change of the
    rail's Hermite evaluation, that flipped one choice between two samples whose measures lay
    within the fewer iterations' residual of each other: every search now ranks with the full
    iterations.)"""
    t = np.arange(0, 1.0, 0.005)
    path = tmp_path / "sine3g.txt"
    path.write_text("# units: g\n" + "\n".join(f"{a:.4f} {3.0 * np.sin(2 * np.pi * 1.5 * a):.6f}" for a in t))
    cases = _seismic(4).assign(record=str(path), scale_factor=0.12, duration_s=0.6)
    warm = run_cases(cases, SimulationSettings(**CONTACT_SEARCHES["warm"]))
    fast_run = run_cases(cases, SimulationSettings(**CONTACT_SEARCHES["fast"]))
    fast = fast_run.table
    tracked = run_cases(cases, SimulationSettings(**CONTACT_SEARCHES["tracked"]))
    scan = run_cases(cases, SimulationSettings(**CONTACT_SEARCHES["scan"])).table
    plain = run_cases(cases, SimulationSettings(fast_contact_scan=False)).table
    cols = [c for c in scan.columns if c.startswith("max_")] + ["t_stop_s"]
    assert warm.table["max_qp"].min() > 1.2 and warm.table["max_wheel_lift_mm"].max() > 1.0
    # the fast motion refreshes the window more often than El Centro does; still a large share warm
    assert min(warm.warm_search_fraction.values()) > 0.3
    np.testing.assert_array_equal(warm.table[cols].to_numpy(), scan[cols].to_numpy())
    np.testing.assert_array_equal(fast[cols].to_numpy(), scan[cols].to_numpy())
    np.testing.assert_array_equal(tracked.table[cols].to_numpy(), scan[cols].to_numpy())
    # the tracked search did work here too (some windows provably concave): fewer samples per search
    samples = {name: np.mean(list(run.samples_per_search.values())) for name, run in
               (("fast", fast_run), ("tracked", tracked))}
    assert samples["tracked"] < 0.9 * samples["fast"], samples
    # the lift of a wheel off its rail: the pruned scan takes it from every sample's gap
    # (kernels.contact.largest_vertical_penetration), the plain one from its scan, equal to round-off
    lift = [c for c in cols if "lift" in c]
    exact = [c for c in cols if c not in lift]
    np.testing.assert_array_equal(scan[exact].to_numpy(), plain[exact].to_numpy())
    np.testing.assert_allclose(scan[lift].to_numpy(), plain[lift].to_numpy(), rtol=0, atol=1e-12)
