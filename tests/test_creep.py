"""Tangential contact: Kalker's linear law at small creepage, Shen–Hedrick–Elkins saturation bound."""

import numpy as np
import pytest

from kernels import contact, wheelset_statics
from kernels.contact_tables import C, S, Assembly, build_tables

#: Kalker coefficients at nu = 0.3 as tabulated in docs/physics.md §7.1 (derived there from Kalker's
#: Table E.3 with CONTACT's interpolation) — an independent tabulation of what kernels/hertz.py derives.
A_LE_B = {"ratio": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
          "C11": [3.535, 3.585, 3.647, 3.730, 3.813, 3.911, 3.996, 4.095, 4.192, 4.300],
          "C22": [2.522, 2.637, 2.763, 2.900, 3.036, 3.173, 3.319, 3.456, 3.593, 3.729],
          "C23": [0.512, 0.635, 0.743, 0.849, 0.953, 1.055, 1.166, 1.277, 1.388, 1.500],
          "C33": [8.792, 4.486, 3.082, 2.395, 1.978, 1.710, 1.517, 1.378, 1.270, 1.185]}
A_GT_B = {"ratio": [0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1],   # b/a
          "C11": [4.399, 4.537, 4.717, 4.955, 5.275, 5.744, 6.519, 7.968, 11.92],
          "C22": [3.876, 4.065, 4.296, 4.599, 5.020, 5.628, 6.596, 8.425, 13.33],
          "C23": [1.623, 1.786, 1.992, 2.280, 2.682, 3.323, 4.443, 6.848, 15.18],
          "C33": [1.100, 1.024, 0.944, 0.864, 0.785, 0.706, 0.625, 0.540, 0.444]}


def kalker(a, b, name):
    if a <= b:
        t, r = A_LE_B, a / b
    else:
        t, r = A_GT_B, b / a
    xs, ys = np.array(t["ratio"]), np.array(t[name])
    order = np.argsort(xs)
    return float(np.interp(r, xs[order], ys[order]))


@pytest.mark.parametrize("y_mm", [0.0, 4.0])
def test_small_creepage_follows_kalker_linear_theory(taichi_ready, y_mm):
    """With saturation far away (mu = 100, so F / (mu N) < 1e-2 and SHE departs from linear by < 0.4 %), F_x = -G ab C11 xi_x,
    F_y = -G ab C22 xi_y - G (ab)^1.5 C23 xi_sp and M_z = G (ab)^1.5 C23 xi_y - G (ab)^2 C33 xi_sp
    within 1 % (docs/physics.md §7.2), G = E / (2 (1 + nu))."""
    tab = build_tables(assembly=Assembly(friction=100.0))
    st = wheelset_statics.solve_load(tab, 4, y_mm * 1e-3, 68.6e3, speed=83.3)
    st[S["vy"]] = 0.05
    st[S["vyaw"]] = 0.02
    res = contact.solve_static(tab, st[None], 4)
    G = 2.06e11 / (2 * 1.3)
    checked = 0
    for side in (0, 1):
        for slot in range(res["counts"][0, side]):
            c = res["contacts"][0, side, slot]
            a, b = c[C["semi_axis_rolling"]], c[C["semi_axis_lateral"]]
            ab = a * b
            xi_x, xi_y, xi_sp = c[C["creep_x"]], c[C["creep_y"]], c[C["creep_spin"]]
            fx = -G * ab * kalker(a, b, "C11") * xi_x
            fy = -G * ab * kalker(a, b, "C22") * xi_y - G * ab**1.5 * kalker(a, b, "C23") * xi_sp
            mz = G * ab**1.5 * kalker(a, b, "C23") * xi_y - G * ab**2 * kalker(a, b, "C33") * xi_sp
            assert np.hypot(c[C["fx"]], c[C["fy"]]) < 1e-2 * 100.0 * c[C["normal_force"]]
            assert c[C["fx"]] == pytest.approx(fx, rel=0.01)
            assert c[C["fy"]] == pytest.approx(fy, rel=0.01)
            assert c[C["mz"]] == pytest.approx(mz, rel=0.01)
            checked += 1
    assert checked == 2


def test_creep_forces_never_exceed_friction_limit(tables, taichi_ready):
    """Shen–Hedrick–Elkins (docs/physics.md §7.3): |F_t| <= mu N for any creepage; violent wheelset
    motion saturates the patches (|F_t| -> mu N), gentle motion stays below."""
    rng = np.random.default_rng(11)
    n = 400
    states = []
    for i in range(n):
        y = rng.uniform(-0.011, 0.011)
        zl, zr = wheelset_statics.touch_height(tables, y)
        st = np.zeros(len(S))
        st[S["y"]], st[S["z"]], st[S["speed"]] = y, max(zl, zr) - rng.uniform(0, 2e-4), rng.uniform(1.0, 100.0)
        st[S["vy"]], st[S["vyaw"]], st[S["vroll"]], st[S["vz"]] = rng.normal(0, [1.0, 0.5, 0.2, 0.1])
        states.append(st)
    res = contact.solve_static(tables, np.array(states), rng.integers(1, 5, n))
    ratios = []
    for i in range(n):
        for side in (0, 1):
            for slot in range(res["counts"][i, side]):
                c = res["contacts"][i, side, slot]
                ratios.append(np.hypot(c[C["fx"]], c[C["fy"]]) / (0.3 * c[C["normal_force"]]))
    ratios = np.array(ratios)
    assert ratios.size > 200
    assert ratios.max() <= 1.0 + 1e-12
    assert ratios.max() > 0.99          # saturation is reached by the violent states
