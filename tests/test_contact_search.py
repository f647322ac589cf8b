"""Contact search (seed Eqs. 1–5): Taichi against the NumPy twin, symmetry, multi-point contact,
and the vertical versus normal compression (Eqs. 3–4)."""

import math

import numpy as np
import pytest

from kernels import contact, contact_numpy, wheelset_statics
from kernels.contact_tables import C, S, zero_states

#: a state where the flange root (R14 on R13) and the throat (R90 on R80) of the left wheel
#: penetrate in two separate zones (found by scanning y, roll and approach)
TWO_POINT = dict(y=10.8e-3, roll=-3.0e-3, approach=5.0e-5)


def _random_states(tables, n, seed):
    rng = np.random.default_rng(seed)
    st = zero_states(n)
    st[:, S["y"]] = rng.uniform(-0.012, 0.012, n)
    st[:, S["roll"]] = rng.uniform(-3e-3, 3e-3, n)
    st[:, S["yaw"]] = rng.uniform(-1e-2, 1e-2, n)
    for k in ("l", "r"):
        st[:, S[f"rail_{k}_dy"]] = rng.uniform(-1e-3, 1e-3, n)
        st[:, S[f"rail_{k}_dz"]] = rng.uniform(-1e-3, 1e-3, n)
        st[:, S[f"rail_{k}_dgamma"]] = rng.uniform(-3e-3, 3e-3, n)
    # heights from 0.1 mm clear of the rails to 0.4 mm of approach, relative to first touch
    for i in range(n):
        zl, zr = wheelset_statics.touch_height(tables, st[i, S["y"]], st[i, S["roll"]], st[i, S["yaw"]])
        st[i, S["z"]] = max(zl, zr) + rng.uniform(-4e-4, 1e-4)
    return st, rng.integers(1, 5, n)


def test_taichi_and_numpy_searches_agree_on_random_states(tables, taichi_ready):
    """Two implementations of the same search (kernels/contact.py serial scan, kernels/contact_numpy.py
    array-first): identical contact counts; positions and penetrations within 1e-9 m; K and F_N within
    1e-6 relative, on 2000 random wheelset and rail states under random models."""
    st, models = _random_states(tables, 2000, seed=20261213)
    res = contact.solve_static(tables, st, models)
    n_contacts = 0
    for i in range(st.shape[0]):
        ref = contact_numpy.search_states(tables, st[i], models[i])[0]
        for side in (0, 1):
            assert res["counts"][i, side] == len(ref[side]), (i, side)
            for slot, c in enumerate(ref[side]):
                v = res["contacts"][i, side, slot]
                n_contacts += 1
                for key in ("x_wheel", "pos_y", "pos_z", "delta_vertical", "delta_normal", "delta", "x_rail"):
                    assert abs(v[C[key]] - c[key]) < 1e-9, (i, side, key)
                assert abs(v[C["contact_angle"]] - c["contact_angle"]) < 1e-9
                for key in ("k", "normal_force", "rolling_radius"):
                    assert v[C[key]] == pytest.approx(c[key], rel=1e-6, abs=1e-9)
    assert n_contacts > 1000          # most states are in contact: the comparison is not vacuous


def _mirror(st):
    m = st.copy()
    for key in ("y", "roll", "yaw", "vy", "vroll", "vyaw"):
        m[..., S[key]] = -st[..., S[key]]
    for q in ("dz", "dgamma", "vz"):
        m[..., S[f"rail_l_{q}"]], m[..., S[f"rail_r_{q}"]] = st[..., S[f"rail_r_{q}"]], st[..., S[f"rail_l_{q}"]]
    for q in ("dy", "vy"):
        m[..., S[f"rail_l_{q}"]], m[..., S[f"rail_r_{q}"]] = -st[..., S[f"rail_r_{q}"]], -st[..., S[f"rail_l_{q}"]]
    return m


def test_left_and_right_are_mirror_images(tables, taichi_ready):
    """Mirroring the state in the track's vertical centre plane swaps the wheels: same normal forces,
    angles and longitudinal forces; lateral quantities change sign (geometric symmetry of the track)."""
    st, models = _random_states(tables, 200, seed=5)
    st[:, S["speed"]] = 83.3
    st[:, S["vy"]] = np.random.default_rng(6).uniform(-0.2, 0.2, 200)
    a = contact.solve_static(tables, st, models)
    b = contact.solve_static(tables, _mirror(st), models)
    assert np.array_equal(a["counts"], b["counts"][:, ::-1])
    same = ("normal_force", "contact_angle", "delta", "k", "fx", "force_x", "force_z", "pos_z", "x_wheel", "creep_x")
    flipped = ("pos_y", "force_y", "fy", "mz", "creep_y", "creep_spin")
    for i in range(200):
        for side in (0, 1):
            for slot in range(a["counts"][i, side]):
                u = a["contacts"][i, side, slot]
                v = b["contacts"][i, 1 - side, slot]
                for key in same:
                    assert u[C[key]] == pytest.approx(v[C[key]], rel=1e-7, abs=1e-9), key
                for key in flipped:
                    assert u[C[key]] == pytest.approx(-v[C[key]], rel=1e-7, abs=1e-9), key
    assert np.allclose(a["totals"][:, 2, 1], -b["totals"][:, 2, 1], rtol=1e-7, atol=1e-6)


def _two_point_state(tables):
    st = zero_states(1)
    st[0, S["y"]], st[0, S["roll"]] = TWO_POINT["y"], TWO_POINT["roll"]
    zl, zr = wheelset_statics.touch_height(tables, TWO_POINT["y"], TWO_POINT["roll"])
    st[0, S["z"]] = max(zl, zr) - TWO_POINT["approach"]
    return st


def test_two_point_contact_in_the_flange(tables, taichi_ready):
    """Tread-side (R90 throat) and flange-root (R14) zones penetrate at once: Models 2–4 return a contact
    in each zone (segment search, seed Eq. 5 and Fig. 3), Model 1 only the deeper one (seed §2.1)."""
    st = _two_point_state(tables)
    for model in (1, 2, 3, 4):
        res = contact.solve_static(tables, st, model)
        n = res["counts"][0, 0]
        zones = sorted(int(res["contacts"][0, 0, k, C["zone"]]) for k in range(n))
        if model == 1:
            assert n == 1 and zones == [1]
        else:
            assert n == 2 and zones == [0, 1]
            segs = {tables.wheel_segment_names[int(res["contacts"][0, 0, k, C["wheel_segment"]])] for k in range(n)}
            assert segs == {"R14 flange root", "R90 throat"}


def test_vertical_and_normal_compression(tables, taichi_ready):
    """Tread (contact angle ~1.4°): Eq. (4) delta_z / cos(theta) and Eq. (3) normal penetration agree within
    5 %. Flange root (~32°): delta_z ≈ delta_n / cos(theta) geometrically, so Eq. (4) overestimates the
    normal compression by about 1 / cos^2(theta) (within 5 %), the seed's Model 2 vs 3 finding (§4.2.1)."""
    st = wheelset_statics.solve_load(tables, 4, 0.0, 68.6e3)
    c = contact.solve_static(tables, st[None], 2)["contacts"][0, 0, 0]
    eq4 = c[C["delta_vertical"]] / math.cos(c[C["contact_angle"]])
    assert eq4 == pytest.approx(c[C["delta_normal"]], rel=0.05)
    res = contact.solve_static(tables, _two_point_state(tables), 2)
    flange = [res["contacts"][0, 0, k] for k in range(2) if res["contacts"][0, 0, k, C["zone"]] == 1][0]
    th = flange[C["contact_angle"]]
    assert math.degrees(th) > 25.0
    assert flange[C["delta"]] / flange[C["delta_normal"]] == pytest.approx(1.0 / math.cos(th) ** 2, rel=0.05)
    assert flange[C["delta"]] > 1.25 * flange[C["delta_normal"]]


def test_no_contact_when_lifted(tables, taichi_ready):
    """A wheelset 1 mm above first touch has no contact and carries nothing (wheel lift allowed, §6.3)."""
    zl, zr = wheelset_statics.touch_height(tables, 0.0)
    st = zero_states(1)
    st[0, S["z"]] = max(zl, zr) + 1e-3
    res = contact.solve_static(tables, st, 4)
    assert res["counts"].sum() == 0 and np.all(res["totals"] == 0.0)


@pytest.mark.parametrize("coarse_zones", [False, True])
@pytest.mark.parametrize("wheel_step_mm", [0.2, 0.5])
def test_block_skipping_scan_finds_the_same_contacts(wheel_step_mm, coarse_zones, taichi_ready):
    """The scan's pruning — block skipping (kernels.contact.scan_block_bound: max g <= max(g_a, g_b)
    + h TV(g')/4 on each block of wheel samples) and skipped normal solves
    (kernels.contact.normal_penetration_bound: lam_n <= gap / (u_z - S |u_x|)) — must not change a
    single bit of the result: the same contacts,
    forces and totals as the sample-by-sample scan (build_tables(fast_scan=False)) on 3000 random
    states spanning tread, flange-root and two-point contact, at the 0.2 mm test and 0.5 mm
    simulator wheel sampling. With coarse zones (blocks wholly inside a zone, min g >= min(g_a, g_b)
    - h TV(g')/4 > 0, ranked at their ends; each zone's deepest sample found by climbing and a
    branch and bound over its blocks, kernels.contact.zone_deepest) the same again: the bound
    leaves no block unranked that could hold the deepest sample, on conformal zones too."""
    from kernels.contact_tables import build_tables

    fast = build_tables(wheel_step_mm=wheel_step_mm, coarse_zones=coarse_zones)
    plain = build_tables(wheel_step_mm=wheel_step_mm, fast_scan=False)
    st, models = _random_states(plain, 3000, seed=7)
    two = _two_point_state(plain)
    st = np.vstack([st, np.repeat(two, 4, axis=0)])
    models = np.concatenate([models, [1, 2, 3, 4]])
    a = contact.solve_static(fast, st, models)
    b = contact.solve_static(plain, st, models)
    assert (b["counts"] >= 2).any() and (b["counts"] == 0).any()
    assert (b["contacts"][..., C["zone"]][b["counts"] > 0] == 1).any()     # flange contacts among them
    np.testing.assert_array_equal(a["counts"], b["counts"])
    np.testing.assert_array_equal(a["contacts"], b["contacts"])
    np.testing.assert_array_equal(a["totals"], b["totals"])


@pytest.mark.parametrize("pair", [("lmb", "chn60"), ("s1002", "uic60")])
def test_coarse_zones_find_the_same_contacts_on_other_profile_pairs(pair, taichi_ready):
    """The fast search's coarse zones (kernels.contact.zone_deepest) on two more pairs, LMB
    (S1002CN) on CHN60 — conformal flange contacts, the pair of the MN flange spikes of Models 1, 2
    and 4 (README, Models 1–4 against Model 5) — and S1002 on UIC60 (the Manchester benchmark's):
    the same contacts, forces and totals to the bit as the sample-by-sample scan on 1000 random
    states each. (The branch and bound's bound is the gap's, taken for the ranking measure:
    measured, not proven; on 3000 states of each of six pairs no bit differed, 2026-12-22.)"""
    from fragility.profiles.files import load_profile
    from kernels.contact_tables import build_tables

    wheel, rail = load_profile(pair[0], kind="wheel"), load_profile(pair[1], kind="rail")
    fast = build_tables(wheel, rail, wheel_step_mm=0.5, coarse_zones=True)
    plain = build_tables(wheel, rail, wheel_step_mm=0.5, fast_scan=False)
    st, models = _random_states(plain, 1000, seed=11)
    a = contact.solve_static(fast, st, models)
    b = contact.solve_static(plain, st, models)
    assert (b["counts"] > 0).sum() > 500
    np.testing.assert_array_equal(a["counts"], b["counts"])
    np.testing.assert_array_equal(a["contacts"], b["contacts"])
    np.testing.assert_array_equal(a["totals"], b["totals"])
