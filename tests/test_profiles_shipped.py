"""The shipped profiles: names, the listing, the coordinate tables and their quirks, LMA construction vs table, 60D,
and the Manchester benchmark pair S1002 / UIC60 (60E1) against the facts of EN 13715 and EN 13674-1."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from fragility.profiles import shipped
from fragility.profiles.files import load_profile
from kernels import profiles

NAMES = ["lma", "lmb", "lmb10", "xp55", "chn60", "60n", "60d", "s1002", "uic60"]


def test_profiles_json_without_argument_lists_every_shipped_profile():
    """Must-show (issue 17): `fragility profiles --json` lists lma, lmb, lmb10, xp55, chn60 and 60n (and 60d) with
    name, kind and source — metadata only, no points, so the listing stays small."""
    p = subprocess.run([sys.executable, "-m", "fragility", "profiles", "--json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    listing = json.loads(p.stdout)["profiles"]
    assert [e["name"] for e in listing] == NAMES
    kinds = {e["name"]: e["kind"] for e in listing}
    assert {n for n, k in kinds.items() if k == "wheel"} == {"lma", "lmb", "lmb10", "xp55", "s1002"}
    assert all(e["source"] and "points" not in e for e in listing) and len(p.stdout) < 10_000
    assert "reconstructed" in next(e for e in listing if e["name"] == "chn60")["label"]


def test_names_are_case_insensitive_and_the_old_names_still_work():
    """LMA and CHN60 (the names used so far) give the arc constructions, like lma and chn60."""
    assert isinstance(load_profile("LMA", kind="wheel"), profiles.AnalyticProfile)
    assert load_profile("CHN60", kind="rail").name == load_profile("chn60").name == "CHN60"
    assert shipped.find("60N").name == "60n" and shipped.find("LMB10").name == "lmb10"


def test_lma_construction_matches_the_lma_table():
    """The arc construction vs LMA.txt (data/README.md): within 1e-6 mm from the flange root to the rim (x >= -28.47,
    the table's 8-digit rounding) and within 0.01 mm everywhere (max 5.8 µm on the R15 face, flank and R14 root,
    whose centres the construction takes rounded to 0.01 mm: R14 at x = -24.90 vs the table fit -24.8976)."""
    x, z = shipped.read_table("lma")
    m = (x >= -69.5) & (x <= 65.0)
    dev = profiles.lma_wheel().evaluate(x[m])[0] - z[m]
    assert np.max(np.abs(dev)) < 0.01
    tread = x[m] >= -28.47
    assert np.max(np.abs(dev[tread])) < 1e-6


def test_table_quirks_are_handled():
    """LMB: 1290 rows, one repeated (rows 1012/1013) -> 1289; LMB_10: stored from x = +60 down to -75, tread
    reference at x = -5 -> sorted and shifted, so z = 0 at x = 0 and the crest (z = 28) at -55 as in LMB; 60N: the
    0.05 mm grid rows keep x = 0 (the crown top, z = 0) and both ends."""
    x, _ = shipped.read_table("lmb")
    xs, _ = shipped.table_points("lmb")
    assert x.size == 1290 and xs.size == 1289 and np.all(np.diff(xs) > 0)
    x10, _ = shipped.read_table("lmb10")
    assert np.all(np.diff(x10) < 0)
    xs, hs = shipped.table_points("lmb10")
    assert np.all(np.diff(xs) > 0) and hs[np.argmin(np.abs(xs))] == pytest.approx(0.0, abs=1e-12)
    assert xs[np.argmax(hs)] == pytest.approx(-55.0) and hs.max() == pytest.approx(28.0)
    xn, hn = shipped.table_points("60n")
    assert 0.0 in xn and hn[xn == 0.0][0] == 0.0 and xn[0] == -36.18 and xn[-1] == 36.18


def test_a_table_builds_into_a_wheel_profile():
    """XP55 (115 points, 2 decimals): a wheel, flange crest 28.99 mm at x = -55.04 within the 5 µm smoothing."""
    prof = load_profile("xp55", kind="wheel")
    assert prof.kind == "wheel" and prof.h_mm.max() == pytest.approx(28.99, abs=0.02)
    assert prof.x_mm[np.argmax(prof.h_mm)] == pytest.approx(-55.04, abs=0.3)


def _circle(x, z):
    a = np.column_stack([x, z, np.ones_like(x)])
    c, *_ = np.linalg.lstsq(a, x * x + z * z, rcond=None)
    xc, zc = c[0] / 2, c[1] / 2
    return xc, zc, math.sqrt(c[2] + xc * xc + zc * zc)


def test_60d_is_a_60kg_head_in_canted_position():
    """60D.txt: its R300 crown (rows -9 <= x <= 0) is tilted by atan(1/40) to 2e-5 rad; turned upright, the section is
    centred on the crown axis (half-widths 16 mm below the top equal to 0.05 mm, 35.5 mm like 60N's 35.49), and its
    field half follows the CHN60 family: an R80 arc whose centre x matches the construction's R80 centre to 0.05 mm
    (docs/physics.md §2), an R13 corner (R = 13.0 ± 0.05)."""
    x, z = shipped.read_table("60d")
    crown = (x >= -9) & (x <= 0)
    xc, zc, r = _circle(x[crown], z[crown])
    assert r == pytest.approx(300.0, abs=1.0)
    assert math.atan2(-xc, zc) == pytest.approx(math.atan(1 / 40), abs=2e-5)
    xu, hu = shipped.table_points("60d")                  # upright, mirrored: field half at +x now
    half = [abs(np.interp(16.0, -hu[s][np.argsort(-hu[s])], xu[s][np.argsort(-hu[s])])) for s in (xu < -20, xu > 20)]
    assert half[0] == pytest.approx(half[1], abs=0.05) and half[0] == pytest.approx(35.5, abs=0.05)
    r80 = (xu > 10.8) & (xu < 21.5)
    xc80, _, r_80 = _circle(xu[r80], -hu[r80])
    chn60_r80 = next(s for s in profiles.chn60_rail().segments if s.name == "R80" and s.xc > 0)
    assert r_80 == pytest.approx(80.0, abs=0.5) and xc80 == pytest.approx(chn60_r80.xc, abs=0.05)
    r13 = (xu > 30.1) & (xu < 35.1)
    assert _circle(xu[r13], -hu[r13])[2] == pytest.approx(13.0, abs=0.05)


def _joint_steps(prof):
    """Per joint of an analytic profile: (x, height step mm, slope-angle step deg)."""
    out = []
    for a, b in zip(prof.segments[:-1], prof.segments[1:]):
        ha, da, _ = (float(np.ravel(v)[0]) for v in a.evaluate(np.array([a.x1])))
        hb, db, _ = (float(np.ravel(v)[0]) for v in b.evaluate(np.array([a.x1])))
        out.append((a.x1, hb - ha, math.degrees(math.atan(db) - math.atan(da))))
    return out


def _face_x(prof, h, x_lo, x_hi):
    """x on the flange face (x_lo..x_hi, height falling with x) where the height is h."""
    x = np.linspace(x_lo, x_hi, 200001)
    hx = prof.evaluate(x)[0]
    return float(np.interp(h, hx[::-1], x[::-1]))


def test_s1002_has_the_reference_dimensions_of_en_13715():
    """S1002 (EN 13715 Annex C): F(0) = 0 at the tread reference point; flange height 28 mm (crest at S = -55);
    flange thickness 32.5 mm 10 mm above the tread reference point, from the back of the flange (S = -70); qR
    10.8 mm (EN 15313: from the thickness point to the flange face 2 mm below the crest; 10.79 here). The eight
    sections join continuously and tangentially: within 0.12 µm and 2.4e-4° (the standard's rounding of the
    polynomial coefficients at S = -35 and -26), 1e-7 mm and 1e-6° at the arcs and lines."""
    w = load_profile("s1002", kind="wheel")
    x = np.linspace(-69.5, 60.0, 260001)
    h = w.evaluate(x)[0]
    assert float(w.evaluate(0.0)[0][0]) == 0.0
    assert h.max() == pytest.approx(28.0, abs=1e-6) and x[np.argmax(h)] == pytest.approx(-55.0, abs=1e-3)
    x10 = _face_x(w, 10.0, -55.0, -30.0)
    assert x10 + 70.0 == pytest.approx(32.5, abs=1e-4)
    assert x10 - _face_x(w, 26.0, -55.0, -30.0) == pytest.approx(10.8, abs=0.01)
    for xj, dh, dang in _joint_steps(w):
        assert abs(dh) < 2e-4 and abs(dang) < 5e-4, xj


def test_s1002_matches_the_lmb_table_and_the_manchester_benchmark_file():
    """Two public point sets of S1002, independent of the construction: the LMB = S1002CN table (data/README.md,
    1289 points, within 2 µm over -69.5..60 mm), and points of the Manchester benchmark's wheel file
    (eve70a/CONTACT testbank/profiles/MBench_S1002_v3.prw, docs/physics.md S3; its y is -x): within 2 µm."""
    w = load_profile("s1002", kind="wheel")
    x, h = shipped.table_points("lmb")
    m = (x >= -69.5) & (x <= 60.0)
    assert np.max(np.abs(w.evaluate(x[m])[0] - h[m])) < 2e-3
    mbench = [(68.450512, 17.337705), (54.892493, 27.999518), (42.496589, 20.752164), (39.105421, 13.864595),
              (36.043389, 7.9420277), (30.364163, 4.0599323), (20.217753, 1.6294212), (9.6087544, 0.49404526),
              (-10.277003, -0.21147812), (-25.681054, -0.44883835), (-60.0, -2.6356764)]
    for y, z in mbench:
        assert float(w.evaluate(-y)[0][0]) == pytest.approx(z, abs=2e-3)


def test_uic60_has_the_head_of_60e1():
    """60E1 (EN 13674-1): R300 crown over 20.456 mm, R80 out to 52.053 mm, R13 down to the 1:20 side, which it meets
    at the head width of 72 mm (72.00 here, derived); the joints lie at the heights the tangent arcs give in closed
    form: 300 - sqrt(300^2 - 10.228^2) = 0.1744 mm below the top, then 2.3025 and 14.300 mm; every joint continuous
    and tangent to 1e-9; the section is symmetric about its crown (x = 0, h = 0)."""
    r = load_profile("uic60", kind="rail")
    joints = _joint_steps(r)
    assert all(abs(dh) < 1e-9 and abs(dang) < 1e-9 for _, dh, dang in joints)
    xs = sorted(x for x, _, _ in joints if x > 0)
    assert xs[:2] == pytest.approx([10.228, 26.0265], abs=1e-9) and 2 * xs[2] == pytest.approx(72.0, abs=0.01)
    h = [float(r.evaluate(x)[0][0]) for x in xs]
    assert h[0] == pytest.approx(-(300.0 - math.sqrt(300.0**2 - 10.228**2)), abs=1e-9)
    assert h[1] == pytest.approx(-2.3025, abs=1e-3) and h[2] == pytest.approx(-14.300, abs=1e-3)
    assert float(r.evaluate(0.0)[0][0]) == 0.0
    probe = np.array([5.0, 20.0, 30.0, 36.5])
    assert np.allclose(r.evaluate(probe)[0], r.evaluate(-probe)[0], atol=1e-12)


def test_uic60_canted_lies_near_the_manchester_benchmark_rail():
    """The Manchester benchmark's rail (eve70a/CONTACT examples/MBench_UIC60_v3.prr, canted 1:40, origin at its
    highest point, z down, gauge side at -y): the 60E1 construction canted by atan(1/40) passes within 0.05 mm of
    its points (0.04 mm measured: the benchmark file's R300 crown reaches |x| = 10.5 mm instead of 60E1's 10.228,
    its R80 centres lie 0.2 mm further out, its R13 centres within 0.001 mm of the construction's)."""
    r = load_profile("uic60", kind="rail")
    x = np.linspace(r.x_min, r.x_max, 100001)
    h = r.evaluate(x)[0]
    g = math.atan(1.0 / 40.0)
    yt, zt = x * math.cos(g) - h * math.sin(g), x * math.sin(g) + h * math.cos(g)
    top = int(np.argmax(zt))
    yt, zt = yt - yt[top], zt - zt[top]
    mbench = [(-43.121819, 15.168459), (-39.951087, 7.0580034), (-33.201506, 2.9401024), (-20.310968, 0.71377119),
              (-10.019191, 0.16755271), (10.231937, 0.41437678), (18.788262, 1.7500008), (24.881831, 5.0341924),
              (28.158769, 10.124447), (29.736599, 25.210043)]
    dist = [float(np.min(np.hypot(yt - y, zt + z))) for y, z in mbench]
    assert max(dist) < 0.05
