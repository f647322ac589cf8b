"""The tracked contact search (kernels.contact.zone_track) and its concavity certificate
(kernels.window_concavity, kernels.window_bounds).

Independent checks: the sparse tables against NumPy's maxima over every range; the rail channels
against the cubic Hermite evaluated densely; the certificate's bound against the second
differences of the local-vertical gap computed sample by sample on random poses (the bound must
never be below them, and must certify most tread windows, or it is vacuous); the tracked choice
against the sample-by-sample segment search over the same window. In the batch kernel the
tracked search gives the scan's runs to the bit through flange contact and lift
(tests/test_simulator.py, test_warm_contact_search_is_exact_through_flange_contact_and_lift).
"""

import numpy as np
import pytest
import taichi as ti

from kernels import window_bounds as wb
from kernels.contact import (TRACK_SWEEP, WARM_WINDOW, clearance_lower_bound, pose_change_bound, scan_constants,
                             scan_sample, segment_search, warm_record, zone_track)
from kernels.contact_tables import C, MAX_CONTACTS, N_CONTACT_FIELDS, N_WARM, PF, PI, build_tables
from kernels.window_concavity import block_rate, window_concavity, window_maxima

#: pose columns of the probe kernel: wheelset lateral, vertical, roll, yaw; rail lateral, vertical,
#: roll; wheel side (0 left, 1 right); contact model; the tracked search's start (offset from the
#: deepest gap, samples); then the motion (the same seven pose quantities) from the full scan's pose,
#: which sets the warm window and its certificate tables, to the pose the search runs at
POSE = ("y", "z", "roll", "yaw", "rail_dy", "rail_dz", "rail_dgamma")
POSE_COLUMNS = POSE + ("side", "model", "k0_offset") + tuple("m_" + q for q in POSE)
P = {name: i for i, name in enumerate(POSE_COLUMNS)}
#: probe results: bound, the least rates of the concave run's samples (vertical, normal), window
#: first and last sample, tracked found, tracked sample, samples it evaluated, zones the scan found,
#: the scan's sample, its samples, the concave run's first and last sample, the motion bound
#: (kernels.contact.pose_change_bound; the window is warm below WARM_WINDOW)
RESULTS = ("bound", "rate_v", "rate_n", "k_from", "k_last", "found", "k_tracked", "n_tracked", "n_zones",
           "k_scan", "n_scan", "run_from", "run_last", "motion")
R = {name: i for i, name in enumerate(RESULTS)}


@ti.func
def _pose(tf: ti.template(), poses: ti.template(), i, moved):
    """Pose i (moved = 1: plus its motion columns) and its frame: Yw, Zw, roll, yaw, rail dY, dZ,
    dgamma, l_x, l_y, l_z, cos and sin of the rail's cant plus roll."""
    q = ti.Vector([0.0] * 7)
    for c in ti.static(range(7)):
        q[c] = poses[i, c] + moved * poses[i, P["m_y"] + c]
    lx = -ti.cos(q[2]) * ti.sin(q[3])
    ly = ti.cos(q[2]) * ti.cos(q[3])
    lz = ti.sin(q[2])
    gam = tf[PF["cant"]] + q[6]
    return q, lx, ly, lz, ti.cos(gam), ti.sin(gam)


@ti.kernel
def _probe(tf: ti.types.ndarray(dtype=ti.f64, ndim=1), tin: ti.types.ndarray(dtype=ti.i32, ndim=1),
           poses: ti.types.ndarray(dtype=ti.f64, ndim=2), gap: ti.types.ndarray(dtype=ti.f64, ndim=2),
           res: ti.types.ndarray(dtype=ti.f64, ndim=2), out: ti.types.ndarray(dtype=ti.f64, ndim=4),
           warm: ti.types.ndarray(dtype=ti.f64, ndim=3)):
    """Per pose: the warm window at the full scan's pose (the samples that may lie closer than
    WARM_WINDOW to the rail, as a full scan records it) with its record and certificate tables;
    then at the moved pose every wheel sample's local-vertical gap, the motion bound, and where the
    window is still warm the certificate, the tracked search from the deepest gap's sample (offset)
    and the segment search of the window."""
    wx0, wdx, b0, r0, o_h, o_s, nr, rx0, rdx, o_rc, o_dz, ry0, rz0, it_v, it_n = scan_constants(tf, tin)
    for i in range(poses.shape[0]):
        side = ti.cast(poses[i, P["side"]], ti.i32)
        sigma = 1.0 - 2.0 * side
        model = ti.cast(poses[i, P["model"]], ti.i32)
        k_from = tin[PI["n_wheel"]]
        k_last = -1
        k_deep = 0
        for moved in range(2):
            q, lx, ly, lz, cg, sg = _pose(tf, poses, i, moved)
            D = 1.0 - lx * lx
            if moved == 0:
                for k in range(tin[PI["n_wheel"]]):
                    _t, _ry, _rz, px, pz, f0, _in = scan_sample(tf, k, sigma, q[0], q[1], lx, ly, lz, D, q[4], q[5],
                                                                cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0,
                                                                rdx, o_rc)
                    if f0 - pz > -WARM_WINDOW or clearance_lower_bound(tf, tin, pz - f0, px, px, nr, rx0, rdx,
                                                                       o_dz) < WARM_WINDOW:
                        k_from = ti.min(k_from, k)
                        k_last = ti.max(k_last, k)
                warm_record(warm, i, side, k_from, k_last, q[0], q[1], q[2], q[3], q[4], q[5], q[6])
                k_ref = (k_from + k_last) // 2
                _t, _ry, _rz, px_ref, _pz, _f0, _in = scan_sample(tf, k_ref, sigma, q[0], q[1], lx, ly, lz, D, q[4],
                                                                  q[5], cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0,
                                                                  nr, rx0, rdx, o_rc)
                window_maxima(tf, tin, warm, i, side, k_from, k_last, k_ref, px_ref, WARM_WINDOW, TRACK_SWEEP, sigma,
                              lx, ly, lz, cg, sg)
                res[i, R["k_from"]] = k_from
                res[i, R["k_last"]] = k_last
            else:
                for k in range(tin[PI["n_wheel"]]):
                    _t, _ry, _rz, px, pz, f0, _in = scan_sample(tf, k, sigma, q[0], q[1], lx, ly, lz, D, q[4], q[5],
                                                                cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0,
                                                                rdx, o_rc)
                    gap[i, k] = f0 - pz
                    if f0 - pz > gap[i, k_deep]:
                        k_deep = k
                dp = pose_change_bound(tf, tin, warm, i, side, q[0], q[1], q[2], q[3], q[4], q[5], q[6])
                res[i, R["motion"]] = dp
                if k_last >= k_from + 4 and dp < WARM_WINDOW:
                    k0 = ti.min(ti.max(k_deep + ti.cast(poses[i, P["k0_offset"]], ti.i32), k_from + 1), k_last - 1)
                    bound, run_from, run_last, terms = window_concavity(tf, tin, warm, i, side, k_from, k_last, k0,
                                                                        sigma, lx, ly, lz, cg, sg)
                    res[i, R["bound"]] = bound
                    rate_v = 1.0e30
                    rate_n = 1.0e30
                    for k in range(run_from, run_last + 1):
                        rate_v = ti.min(rate_v, block_rate(warm, i, side, k_from, k, 1, terms))
                        rate_n = ti.min(rate_n, block_rate(warm, i, side, k_from, k, 3, terms))
                    res[i, R["rate_v"]] = rate_v
                    res[i, R["rate_n"]] = rate_n
                    res[i, R["run_from"]] = run_from
                    res[i, R["run_last"]] = run_last
                    found, k_t, n_t, _sf, _sl, _pen = zone_track(tf, tin, warm, i, side, k0, k_from, k_last + 1,
                                                                 model, sigma, q[0], q[1], lx, ly, lz, D, q[4], q[5],
                                                                 cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0,
                                                                 rdx, o_rc, o_dz, it_v, it_n)
                    res[i, R["found"]] = found
                    res[i, R["k_tracked"]] = k_t
                    res[i, R["n_tracked"]] = n_t
                    n_z, _lam, _nl, _nh, n_s = segment_search(tf, tin, out, i, side, model, k_from, k_last + 1, True,
                                                              True, False, sigma, q[0], q[1], lx, ly, lz, q[4], q[5],
                                                              cg, sg)
                    res[i, R["n_zones"]] = n_z
                    res[i, R["k_scan"]] = out[i, side, 0, C["x_wheel"]]
                    res[i, R["n_scan"]] = n_s


#: the largest motion of each pose quantity from the full scan's pose (m, m, rad, rad, m, m, rad):
#: most of the moved poses stay warm (the motion bound below WARM_WINDOW), some do not
MOTION_MAX = (8e-6, 5e-6, 5e-6, 5e-5, 5e-6, 5e-6, 3e-5)


def _random_poses(tables, n: int, seed: int, yaw_max: float = 0.02) -> np.ndarray:
    """Wheel poses over the whole tread and flange range (lateral +-10 mm), yaw up to the fast
    search's limit, roll, rail motion and roll, both wheels, Models 1-5; the vertical position
    set (one probe pass) so that the deepest sample's gap is 10-150 um, a loaded wheel's; and a
    random motion of each pose quantity up to MOTION_MAX."""
    rng = np.random.default_rng(seed)
    poses = np.zeros((n, len(POSE_COLUMNS)))
    poses[:, P["y"]] = rng.uniform(-10e-3, 10e-3, n)
    poses[:, P["roll"]] = rng.uniform(-5e-3, 5e-3, n)
    poses[:, P["yaw"]] = rng.uniform(-yaw_max, yaw_max, n)
    poses[:, P["rail_dy"]] = rng.uniform(-1e-3, 1e-3, n)
    poses[:, P["rail_dz"]] = rng.uniform(-1e-3, 1e-3, n)
    poses[:, P["rail_dgamma"]] = rng.uniform(-2e-3, 2e-3, n)
    poses[:, P["side"]] = rng.integers(0, 2, n)
    poses[:, P["model"]] = rng.integers(1, 6, n)
    poses[:, P["k0_offset"]] = rng.integers(-4, 5, n)
    gap, _res = _run_probe(tables, poses)
    poses[:, P["z"]] = (gap.max(axis=1) - rng.uniform(10e-6, 150e-6, n)) / np.cos(tables.floats[PF["cant"]])
    for q, m in zip(POSE, MOTION_MAX):
        poses[:, P["m_" + q]] = rng.uniform(-m, m, n)
    return poses


def _run_probe(tables, poses):
    n = poses.shape[0]
    gap = np.zeros((n, int(tables.ints[PI["n_wheel"]])))
    res = np.zeros((n, len(RESULTS)))
    out = np.zeros((n, 2, MAX_CONTACTS, N_CONTACT_FIELDS))
    warm = np.zeros((n, 2, N_WARM))
    _probe(tables.floats, tables.ints, np.ascontiguousarray(poses), gap, res, out, warm)
    return gap, res


def test_sparse_tables_give_every_range_maximum():
    """Two lookups of kernels.window_bounds.sparse_max_table give NumPy's maximum over each of the
    703 ranges of a 37-row, 3-channel array (odd length: the last level is partial)."""
    v = np.random.default_rng(3).normal(size=(37, 3))
    table = wb.sparse_max_table(v)
    for c in range(3):
        for i0 in range(37):
            for i1 in range(i0, 37):
                assert wb.range_max(table, 37, 3, c, i0, i1) == v[i0:i1 + 1, c].max()


def test_rail_channels_are_the_hermites_maxima():
    """The rail channels (per cell: largest second derivative, largest |slope|) against the cubic
    Hermite the kernels evaluate, sampled 200 times per cell: never below, and equal to 1e-9
    relative (the second derivative is linear in a cell, the slope quadratic: the maxima are
    exact)."""
    t = build_tables(wheel_step_mm=0.5)
    z, slope, dx = t.rail.h_mm * 1e-3, t.rail.slope, t.rail.step_mm * 1e-3
    ch = wb.rail_channels(z, slope, dx)
    u = np.linspace(0.0, 1.0, 201)[None, :]
    z0, z1, d0, d1 = z[:-1, None], z[1:, None], slope[:-1, None] * dx, slope[1:, None] * dx
    f2 = ((12 * u - 6) * z0 + (6 * u - 4) * d0 + (-12 * u + 6) * z1 + (6 * u - 2) * d1) / dx**2
    f1 = ((6 * u**2 - 6 * u) * z0 + (3 * u**2 - 4 * u + 1) * d0 + (-6 * u**2 + 6 * u) * z1
          + (3 * u**2 - 2 * u) * d1) / dx
    scale2 = np.abs(f2).max()
    assert np.all(ch[:, wb.R_F2_MAX] >= f2.max(axis=1) - 1e-12 * scale2)
    np.testing.assert_allclose(ch[:, wb.R_F2_MAX], f2.max(axis=1), rtol=0, atol=1e-9 * scale2)
    assert np.all(ch[:, wb.R_F1_ABS] >= np.abs(f1).max(axis=1) - 1e-12)
    np.testing.assert_allclose(ch[:, wb.R_F1_ABS], np.abs(f1).max(axis=1), rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("pair", [("lma", "chn60"), ("s1002", "uic60")])
def test_concavity_bound_is_never_below_the_gaps_second_differences(pair, taichi_ready):
    """On 1500 random poses per pair (yaw up to 0.02 rad, roll, rail motion, both wheels), each
    moved from the pose whose full scan set the window and its certificate tables (most moves
    keep the window warm, some do not), the certificate's bound at the moved pose is at or above
    every second difference of the gap over its concave run (the whole window or the part around
    the deepest gap that its blocks certify), computed sample by sample there (a bound below one
    would certify a run that is not concave). It certifies (bound <= 0) at least 80 % of the
    LMA/CHN60 windows whose gaps are concave throughout, and the penetration rates lie in (0, 1]."""
    from fragility.profiles.files import load_profile

    tables = build_tables(load_profile(pair[0], kind="wheel"), load_profile(pair[1], kind="rail"),
                          wheel_step_mm=0.5, tracked_zones=True, coarse_zones=True)
    poses = _random_poses(tables, 1500, seed=5)
    gap, res = _run_probe(tables, poses)
    warm = res[:, R["motion"]] < WARM_WINDOW
    assert 0.5 < warm.mean() < 0.99
    formed = warm & (res[:, R["k_last"]] >= res[:, R["k_from"]] + 4) & (res[:, R["bound"]] < 1e29)
    formed &= res[:, R["run_last"]] >= res[:, R["run_from"]] + 2
    d2_max = np.array([np.max(np.diff(gap[i, int(res[i, R["run_from"]]):int(res[i, R["run_last"]]) + 1], 2))
                       if formed[i] else -np.inf for i in range(len(poses))])
    assert formed.sum() > 500
    assert np.all(d2_max[formed] <= res[formed, R["bound"]] + 1e-15)
    assert np.all((res[formed, R["rate_v"]] > 0) & (res[formed, R["rate_v"]] <= 1.0))
    assert np.all((res[formed, R["rate_n"]] >= 0) & (res[formed, R["rate_n"]] <= 1.0))
    whole = np.array([np.max(np.diff(gap[i, int(res[i, R["k_from"]]):int(res[i, R["k_last"]]) + 1], 2))
                      if formed[i] else np.inf for i in range(len(poses))])
    concave = formed & (whole <= 0)
    if pair == ("lma", "chn60"):
        assert (res[concave, R["bound"]] <= 0).mean() > 0.8


@pytest.mark.parametrize("pair", [("lma", "chn60"), ("lmb", "chn60"), ("s1002", "uic60")])
def test_tracked_search_chooses_the_scans_sample(pair, taichi_ready):
    """Wherever the tracked search proves its choice (1500 random poses per pair, moved from the
    full scan's pose as above, starting up to four samples off the deepest gap) and no sample of
    the window outside its concave run penetrates (wheel_contacts scans those parts, and the whole
    window where one does), the
    window's sample-by-sample segment search finds one zone and the same sample; and it proves it
    on most LMA/CHN60 poses with a third of the scan's samples or fewer (about 5 against 26
    here)."""
    from fragility.profiles.files import load_profile

    tables = build_tables(load_profile(pair[0], kind="wheel"), load_profile(pair[1], kind="rail"),
                          wheel_step_mm=0.5, tracked_zones=True, coarse_zones=True)
    poses = _random_poses(tables, 1500, seed=8)
    gap, res = _run_probe(tables, poses)
    # where samples of the window outside the concave run penetrate, wheel_contacts scans the window
    beside = np.array([np.any(gap[i, int(res[i, R["k_from"]]):int(res[i, R["run_from"]])] > 0)
                       or np.any(gap[i, int(res[i, R["run_last"]]) + 1:int(res[i, R["k_last"]]) + 1] > 0)
                       for i in range(len(poses))])
    found = (res[:, R["found"]] == 1) & ~beside
    assert found.sum() > 100
    np.testing.assert_array_equal(res[found, R["n_zones"]], 1)
    np.testing.assert_array_equal(res[found, R["k_tracked"]], res[found, R["k_scan"]])
    if pair == ("lma", "chn60"):
        assert found[res[:, R["motion"]] < WARM_WINDOW].mean() > 0.6
        assert res[found, R["n_tracked"]].mean() < 0.35 * res[found, R["n_scan"]].mean()
