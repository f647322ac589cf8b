"""The shipped profiles: names, the listing, the coordinate tables and their quirks, LMA construction vs table, 60D."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from fragility.profiles import shipped
from fragility.profiles.files import load_profile
from kernels import profiles

NAMES = ["lma", "lmb", "lmb10", "xp55", "chn60", "60n", "60d"]


def test_profiles_json_without_argument_lists_every_shipped_profile():
    """Must-show (issue 17): `fragility profiles --json` lists lma, lmb, lmb10, xp55, chn60 and 60n (and 60d) with
    name, kind and source — metadata only, no points, so the listing stays small."""
    p = subprocess.run([sys.executable, "-m", "fragility", "profiles", "--json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    listing = json.loads(p.stdout)["profiles"]
    assert [e["name"] for e in listing] == NAMES
    kinds = {e["name"]: e["kind"] for e in listing}
    assert {n for n, k in kinds.items() if k == "wheel"} == {"lma", "lmb", "lmb10", "xp55"}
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
