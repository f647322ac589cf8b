"""LMA wheel and CHN60 rail built from their arcs: breakpoints, tangency, signed radii."""

import math

import numpy as np
import pytest

from kernels import profiles


def test_lma_breakpoints_match_the_fitted_coordinate_table():
    """Joints derived from exact tangency reproduce the circle/line fits of the public LMA table
    (docs/physics.md §1.2: -62.31, -52.56, -40.27, -38.05, -28.47, -10.75, +4.25, 30, 60) to 0.02 mm."""
    lma = profiles.lma_wheel()
    joints = [s.x1 for s in lma.segments[:-1]]
    expected = [-62.31, -52.56, -40.27, -38.05, -28.47, -10.75, 4.25, 30.0, 60.0]
    assert np.allclose(joints, expected, atol=0.02)


def test_lma_is_tangent_continuous_from_flange_back_to_the_1_40_line():
    """§1.2: 'All joints 1–8 are tangent-continuous'; kinks only at x = 30 (1:40→1:15) and 60 (chamfer)."""
    lma = profiles.lma_wheel()
    for left, right in zip(lma.segments[:-1], lma.segments[1:]):
        x = np.array([left.x1])
        h_l, dh_l, _ = left.evaluate(x)
        h_r, dh_r, _ = right.evaluate(x)
        assert abs(h_l[0] - h_r[0]) < 1e-9
        if left.x1 < 29.0:
            assert abs(dh_l[0] - dh_r[0]) < 1e-9


def test_lma_key_dimensions():
    """Flange height 28.0 mm (crest at x = -54), flange angle 70.0°, 1:40 tread slope (§1.2)."""
    s = profiles.sample(profiles.lma_wheel(), 0.01)
    assert s.h_mm.max() == pytest.approx(28.0, abs=1e-4)
    assert s.x_mm[np.argmax(s.h_mm)] == pytest.approx(-54.0, abs=0.01)
    flank = s.segment == s.segment_names.index("70deg flank")
    assert math.degrees(math.atan(-s.slope[flank].mean())) == pytest.approx(70.0, abs=1e-9)
    tread = s.segment == s.segment_names.index("1:40 tread")
    assert np.allclose(s.slope[tread], -1 / 40)
    assert s.h_mm[np.argmin(np.abs(s.x_mm))] == pytest.approx(0.0, abs=1e-9)   # rolling circle at x = 0


@pytest.mark.parametrize("segment, radius_m", [
    ("R450 tread arc", -0.450), ("R90 throat", -0.090), ("R14 flange root", -0.014),
    ("R15 flange face", 0.015), ("R12 flange crest", 0.012), ("R25 flange back", 0.025),
])
def test_lma_signed_radii(segment, radius_m):
    """Concave (hollow) arcs negative, convex positive, as seen from the rail (docs/physics.md 'Read first')."""
    s = profiles.sample(profiles.lma_wheel(), 0.1)
    m = s.segment == s.segment_names.index(segment)
    assert np.allclose(s.radius_m[m][2:-2], radius_m, rtol=1e-9)


def test_chn60_head():
    """R300/R80/R13 convex arcs, 73 mm head (S17), symmetric, top at h = 0 (docs/physics.md §2)."""
    rail = profiles.chn60_rail()
    s = profiles.sample(rail, 0.05)
    assert s.h_mm.max() == pytest.approx(0.0, abs=1e-6)                    # grid need not hit x = 0
    for name, r in (("R300 crown", 0.3), ("R80", 0.08), ("R13 gauge corner", 0.013)):
        m = s.segment == s.segment_names.index(name)
        assert np.allclose(s.radius_m[m][1:-1], r, rtol=1e-9)
    r13 = [seg for seg in rail.segments if seg.name == "R13 gauge corner"]
    assert max(seg.xc + seg.R for seg in r13) == pytest.approx(36.5)        # half of the 73 mm head
    x = np.linspace(-37.8, 37.8, 757)
    assert np.allclose(rail.evaluate(x)[0], rail.evaluate(-x)[0], atol=1e-12)  # symmetric


def test_points_are_smoothed_and_differentiated_robustly():
    """A profile rebuilt from 0.25 mm points with 0.5 µm noise (coordinates given to the µm) stays within 10 µm of the analytic one,
    keeps the tread slope within 1e-2 and the flange-root radius within 5 % (noise seed fixed)."""
    lma = profiles.lma_wheel()
    x = np.arange(-69.0, 64.9, 0.25)
    h, dh, _, _ = lma.evaluate(x)
    rng = np.random.default_rng(7)
    prof = profiles.profile_from_points("noisy LMA", "wheel", x, h + rng.normal(0, 0.0005, x.size), step_mm=0.1)
    inner = (prof.x_mm > -60) & (prof.x_mm < 28)
    h_true, dh_true, _, _ = lma.evaluate(prof.x_mm[inner])
    assert np.max(np.abs(prof.h_mm[inner] - h_true)) < 0.010
    tread = (prof.x_mm > -25) & (prof.x_mm < 25)
    _, dh_tread, _, _ = lma.evaluate(prof.x_mm[tread])
    assert np.max(np.abs(prof.slope[tread] - dh_tread)) < 1e-2
    root = (prof.x_mm > -36) & (prof.x_mm < -31)
    assert np.median(prof.radius_m[root]) == pytest.approx(-0.014, rel=0.05)
    assert prof.flange_boundary_x == pytest.approx(-28.47, abs=0.5)


def test_overhanging_points_are_refused():
    with pytest.raises(ValueError, match="single-valued"):
        profiles.profile_from_points("bad", "rail", [0, 1, 1, 2, 3, 4, 5, 6, 7], [0] * 9)
