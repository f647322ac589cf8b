"""Normal contact stiffness: Hertz (Model 4) against an independent route, empirical (Models 1-3)
against seed Eq. (7), and the seed's curvature-sign reading as an option."""

import math

import numpy as np
import pytest

from _hertz_reference import empirical_stiffness, hertz_stiffness
from kernels import contact, hertz, wheelset_statics
from kernels.contact_tables import C, Assembly, build_tables

E, NU = 2.06e11, 0.3


def test_hertz_table_reproduces_the_classical_coefficients():
    """docs/physics.md §6.1 table (θ = 60°: m 1.486, n 0.717; θ = 30°: 2.731, 0.493, classical Hertz)."""
    t = hertz.build_hertz_table()
    for th, m, n in ((60, 1.486, 0.717), (30, 2.731, 0.493), (10, 6.612, 0.311)):
        _, mm, nn, _ = hertz.lookup_hertz(t, math.cos(math.radians(th)))
        assert mm == pytest.approx(m, abs=2e-3) and nn == pytest.approx(n, abs=2e-3)


def test_sphere_on_flat_limit():
    """A = B = 1/(2R): K = 2 E sqrt(R) / (3 (1 - nu^2)) exactly (Hertz, sphere on a half-space)."""
    t = hertz.build_hertz_table()
    g, _, _, S = hertz.lookup_hertz(t, 0.0)
    R = 0.3
    K = math.pi * E / (3 * (1 - NU**2)) * S / math.sqrt(1 / R)
    assert g == pytest.approx(1.0) and K == pytest.approx(2 * E * math.sqrt(R) / (3 * (1 - NU**2)), rel=1e-6)


def _loaded_contact(tables, model, y_mm, side=0):
    st = wheelset_statics.solve_load(tables, model, y_mm * 1e-3, 68.6e3, speed=83.3)
    res = contact.solve_static(tables, st[None], model)
    assert res["counts"][0, side] == 1
    return res["contacts"][0, side, 0]


def _reference_K(tables, c):
    """The independent Hertz K for the curvatures at contact c (R_wx = r / cos(delta_w))."""
    kw = c[C["wheel_curvature"]]
    t = tables.wheel.slope[int(round((c[C["x_wheel"]] * 1e3 - tables.wheel.x_mm[0]) / tables.wheel.step_mm))]
    A = 0.5 / (c[C["rolling_radius"]] * math.sqrt(1 + t * t))
    B = 0.5 * (kw + c[C["rail_curvature"]])
    return hertz_stiffness(A, B)[0]


@pytest.fixture(scope="module")
def point_tables():
    """Hertz from the curvatures at the contact point (no patch averaging)."""
    return build_tables(assembly=Assembly(patch_curvature=False))


@pytest.mark.parametrize("y_mm, wheel_seg, rail_seg, target, rel", [
    (0.0, "1:40 tread", "R300 crown", 9.20e10, 0.05),        # seed §4.1: 9.20e10
    (4.0, "R450 tread arc", "R300 crown", 1.20e11, 0.03),    # docs/physics.md 'Read first': 1.20–1.22e11
    (9.2, "R14 flange root", "R13 gauge corner", 8.35e10, 0.04),  # 'Read first': 8.1–8.6e10
])
def test_model4_stiffness_with_signed_curvatures(point_tables, taichi_ready, y_mm, wheel_seg, rail_seg, target,
                                                 rel):
    """Model 4 K at loaded contacts on each segment pair, from the curvatures at the contact point: within
    1 % of an independent Hertz calculation (Johnson Eqs. 4.39–4.41 with Carlson integrals,
    tests/_hertz_reference.py) and near the reference value.

    At the flange root the value grows with the contact angle through R_wx = r / cos(delta)
    (Meusnier); the 8.1–8.6e10 band holds on the lower flange root (contact angle ~30° at y = 9.2 mm)."""
    tables = point_tables
    c = _loaded_contact(tables, 4, y_mm)
    assert tables.wheel_segment_names[int(c[C["wheel_segment"]])] == wheel_seg
    assert tables.rail_segment_names[int(c[C["rail_segment"]])] == rail_seg
    assert c[C["k"]] == pytest.approx(_reference_K(tables, c), rel=0.01)
    assert c[C["k"]] == pytest.approx(target, rel=rel)


def test_patch_curvature_matches_the_closed_form_at_an_arc_joint(tables):
    """Across the LMA's 1:40 / R450 tangent point x_j the load-weighted patch mean of the wheel curvature
    is kappa_R450 F(u), F(u) = (2 + 3u - u^3)/4 the share of Hertz's line load 1 - (y/b)^2 lying on the
    R450 side, u = (x_j - x_c)/b (integral of the weight); the sampled cells hold it to 2 % of the jump."""
    from kernels.contact_numpy import _patch_mean

    w = tables.wheel
    names = w.segment_names
    arc = w.segment == names.index("R450 tread arc")
    x_joint = w.x_mm[arc].max() * 1e-3 + 0.5 * w.step_mm * 1e-3
    k450 = float(np.median(w.curvature_per_m[arc]))
    assert k450 == pytest.approx(-1.0 / 0.45, rel=1e-3)      # concave R450
    half = 5.0e-3
    for u in (-0.9, -0.5, 0.0, 0.3, 0.8):
        F = (2.0 + 3.0 * u - u**3) / 4.0
        got = _patch_mean(w, x_joint - u * half, half)
        assert got == pytest.approx(k450 * F, abs=0.02 * abs(k450))
    assert _patch_mean(w, x_joint - 2.0 * half, half) == pytest.approx(k450, rel=1e-9)   # all on R450
    assert _patch_mean(w, x_joint + 1.5 * half, half) == pytest.approx(0.0, abs=1e-9)    # all on the line


def test_model4_stiffness_is_continuous_across_the_tread_arc_joint(tables, point_tables, taichi_ready):
    """As the contact crosses the 1:40 / R450 joint (lateral shift 0-5 mm), Model 4's K taken at the
    contact point jumps by a third (9.07e10 -> 1.20e11: a 33 % force step at unchanged compression),
    while with patch-averaged curvatures no 0.1 mm step of the shift changes it by more than 2.5 % and
    it still goes from the 1:40 tread's value (seed §4.1: 9.20e10) to within 3 % of R450's."""
    ys = np.arange(0.0, 5.01, 0.1)
    k_patch = np.array([_loaded_contact(tables, 4, y)[C["k"]] for y in ys])
    k_point = np.array([_loaded_contact(point_tables, 4, y)[C["k"]] for y in ys])
    assert np.max(np.abs(np.diff(k_point)) / k_point[:-1]) > 0.25
    assert np.max(np.abs(np.diff(k_patch)) / k_patch[:-1]) < 0.025
    assert k_point[0] == pytest.approx(9.20e10, rel=0.02) and k_patch[0] == pytest.approx(9.20e10, rel=0.02)
    assert k_patch[-1] == pytest.approx(k_point[-1], rel=0.03)


def test_seed_curvature_signs_reproduce_the_seed_values(taichi_ready):
    """Reading the concave R450 and R14 wheel arcs as convex reproduces the seed's 8.21e10 (R450 on R300)
    and 5.13e10 (R14 on R13) within 5 % (seed §4.2.1; docs/physics.md 'Read first')."""
    seed_tables = build_tables(assembly=Assembly(seed_curvature_signs=True))
    tread = _loaded_contact(seed_tables, 4, 4.0)
    assert seed_tables.wheel_segment_names[int(tread[C["wheel_segment"]])] == "R450 tread arc"
    assert tread[C["k"]] == pytest.approx(8.21e10, rel=0.05)
    root = _loaded_contact(seed_tables, 4, 9.2)
    assert seed_tables.wheel_segment_names[int(root[C["wheel_segment"]])] == "R14 flange root"
    assert root[C["k"]] == pytest.approx(5.13e10, rel=0.05)


@pytest.mark.parametrize("y_mm", [0.0, 4.0, 9.2])
def test_model1_uses_the_empirical_formula(tables, taichi_ready, y_mm):
    """Model 1 K = G^-1.5, G = 3.86e-8 R^-0.115 at the contact's rolling radius (seed Eq. 7),
    about 1.14–1.15e11 on the tread (seed §4.1 reports 11.52e10)."""
    c = _loaded_contact(tables, 1, y_mm)
    assert c[C["k"]] == pytest.approx(empirical_stiffness(c[C["rolling_radius"]]), rel=1e-12)
    assert 1.13e11 < c[C["k"]] < 1.16e11


def test_normal_force_is_K_delta_to_the_three_halves(tables, taichi_ready):
    """Seed Eq. (6) per contact, and the loaded wheel carries 68.6 kN vertically."""
    for model in (1, 2, 3, 4):
        st = wheelset_statics.solve_load(tables, model, 0.0, 68.6e3)
        res = contact.solve_static(tables, st[None], model)
        c = res["contacts"][0, 0, 0]
        assert c[C["normal_force"]] == pytest.approx(c[C["k"]] * c[C["delta"]] ** 1.5, rel=1e-12)
        assert res["totals"][0, 0, 2] == pytest.approx(68.6e3, rel=1e-6)
