"""Two-zone approach windows (kernels.contact_zones): a closed form on a synthetic gap, and the
windows of the LMA/CHN60 pair against the Taichi segment search (a second implementation of the
zones, seed Eq. 5)."""

import numpy as np
import pytest

from kernels import contact, contact_numpy, contact_zones, wheelset_statics
from kernels.contact_tables import S, zero_states

#: the flange-root / throat pose of tests/test_contact_search.py (two zones at 0.05 mm approach)
TWO_POINT = {"y": 10.8e-3, "roll": -3.0e-3}


def test_windows_of_two_separated_dips_match_their_depths():
    """ΔZ = −exp(−((x+0.5)/0.05)²) − 0.6 exp(−((x−0.4)/0.05)²): the shallow dip lies 0.4 above the deep
    one and is its own zone until the approach reaches the hump between them, ΔZ ≈ 0, i.e. 1.0 above
    the deepest point (the Gaussian tails there are below 1e-30)."""
    x = np.linspace(-1.0, 1.0, 2001)
    gap = -np.exp(-((x + 0.5) / 0.05) ** 2) - 0.6 * np.exp(-((x - 0.4) / 0.05) ** 2)
    w = contact_zones.approach_windows(gap)
    assert w.shape == (1, 2)
    assert w[0, 0] == pytest.approx(0.4, abs=1e-12)
    assert w[0, 1] == pytest.approx(1.0, abs=1e-12)
    assert [contact_zones.zone_count(gap, a) for a in (0.3, 0.5, 1.2)] == [1, 2, 1]
    assert contact_zones.distance_to_two_zones(gap, 0.3) == pytest.approx(0.1, abs=1e-12)
    assert contact_zones.distance_to_two_zones(gap, 0.7) == 0.0
    assert contact_zones.distance_to_two_zones(gap, 1.5) == pytest.approx(0.5, abs=1e-12)
    # one dip only: no window anywhere
    assert contact_zones.distance_to_two_zones(-np.exp(-(x / 0.1) ** 2), 0.2) == np.inf


def test_ripple_below_the_saddle_tolerance_is_not_a_zone():
    """A 0.1 µm ripple on a smooth bowl (below MIN_SADDLE_M = 1 µm) makes no window."""
    x = np.linspace(-0.02, 0.02, 401)
    gap = 2.0 * x**2 + 1e-7 * np.sin(x / 4e-4)
    assert len(contact_zones.approach_windows(gap)) == 0


def _pose(tables, approach):
    st = zero_states(1)
    st[0, S["y"]], st[0, S["roll"]] = TWO_POINT["y"], TWO_POINT["roll"]
    zl, zr = wheelset_statics.touch_height(tables, TWO_POINT["y"], TWO_POINT["roll"])
    st[0, S["z"]] = max(zl, zr) - approach
    return st


def test_window_edges_agree_with_the_taichi_segment_search(tables, taichi_ready):
    """The left wheel's window at the two-point pose, computed in NumPy from ΔZ, brackets exactly the
    approaches at which the Taichi kernel's segment search (Model 2) returns two contacts: one just
    below the window, two inside it, one again once the zones have merged above it."""
    _, gap0 = contact_numpy.vertical_gaps(tables, _pose(tables, 0.0)[0], 0)
    w = contact_zones.approach_windows(gap0)
    assert len(w) >= 1
    lo, hi = w[0]
    assert 10e-6 < lo < hi < 1e-4 and hi - lo > 2e-6
    for approach, expected in ((lo - 1e-6, 1), (0.5 * (lo + hi), 2), (hi + 1e-6, 1)):
        st = _pose(tables, approach)
        _, gap = contact_numpy.vertical_gaps(tables, st[0], 0)
        now = -gap[np.isfinite(gap)].min()
        assert contact_zones.zone_count(gap, now) == expected
        assert (contact_zones.distance_to_two_zones(gap, now) == 0.0) == (expected == 2)
        assert contact.solve_static(tables, st, 2)["counts"][0, 0] == expected


def test_the_centred_tread_contact_is_far_from_two_zones(tables):
    """Centred wheelset under its static load (about 0.07 mm approach): the next zone of the pair (the
    flange root, ~9 mm of lateral clearance away) is more than 1 mm of approach away."""
    st = wheelset_statics.solve_load(tables, 2, 0.0, 70e3)
    _, gap = contact_numpy.vertical_gaps(tables, st, 0)
    now = -gap[np.isfinite(gap)].min()
    assert 3e-5 < now < 1.5e-4
    assert contact_zones.zone_count(gap, now) == 1
    assert contact_zones.distance_to_two_zones(gap, now) > 1e-3


def test_flange_instants_are_replayed_from_the_recorded_pose(tables):
    """fragility.validation.flange_replay reads the leading wheelset's pose channels of a history
    (kernels.batch.HIST_CHANNELS) back into a contact state: a recorded instant at the two-point pose
    inside its window holds two zones, one below the window none (it is skipped: no flange force
    recorded), one above it a single joined zone whose hump lies below the approach."""
    import pandas as pd

    from fragility.campaign.simulation import POSE_FIELDS
    from fragility.validation import flange_replay

    _, gap0 = contact_numpy.vertical_gaps(tables, _pose(tables, 0.0)[0], 0)
    lo, hi = contact_zones.approach_windows(gap0)[0]
    rows = []
    for t, approach, fn in ((0.1, 0.5 * (lo + hi), 5e4), (0.2, hi + 2e-5, 6e4), (0.3, lo - 1e-6, 0.0)):
        st = _pose(tables, approach)[0]
        row = {"t": t, "fn_z2_w1l": fn, "fn_z2_w1r": 0.0}
        row.update({f"ws1_{field}": st[S[field]] for field in POSE_FIELDS})
        rows.append(row)
    table = pd.DataFrame({"case_id": [7], "model": [2], "irregularity_seed": [0]})
    m = flange_replay.flange_instant_margins(tables, {7: pd.DataFrame(rows)}, table)
    assert list(m["t_s"]) == [0.1, 0.2] and set(m["wheel"]) == {"w1l"}
    inside, above = m.iloc[0], m.iloc[1]
    assert inside["zones"] == 2 and inside["to_two_zones_mm"] == 0.0 and not inside["joined"]
    assert above["zones"] == 1 and above["joined"] and above["saddle_mm"] < above["approach_mm"]
    assert above["to_two_zones_mm"] == pytest.approx(above["approach_mm"] - above["saddle_mm"], rel=1e-9)
