"""SIMPACK .prw/.prr read as SIMPACK defines them: kind from the header, the spline block's modifications
in SIMPACK's order, commented points skipped (fragility.profiles.simpack)."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fragility.errors import UserInputError
from fragility.profiles import simpack
from fragility.profiles.files import load_profile
from kernels import profiles

FIXTURE = Path(__file__).parent / "data" / "profiles" / "mbench_structure_lma.prw"
POINTS = [(0.0, 0.0), (1.0, 0.5), (2.0, 2.0), (3.0, 4.5)]          # z = y^2 / 2


def write(path, spline_keys="", points=POINTS, header="  type = 1\n"):
    body = "\n".join(f"  {y} {z}" for y, z in points)
    path.write_text(f"header.begin\n{header}header.end\nspline.begin\n{spline_keys}  point.begin\n{body}\n"
                    "  point.end\nspline.end\n")
    return path


def read(tmp_path, keys):
    kind, y, z = simpack.read_simpack(write(tmp_path / "p.prw", keys))
    return y, z


@pytest.mark.parametrize("keys, expected", [
    ("", [(0, 0), (1, .5), (2, 2), (3, 4.5)]),
    ("  mirror.y = 1\n", [(0, 0), (-1, .5), (-2, 2), (-3, 4.5)]),
    ("  mirror.z = 1\n", [(0, 0), (1, -.5), (2, -2), (3, -4.5)]),
    ("  inversion = 1\n", [(3, 4.5), (2, 2), (1, .5), (0, 0)]),
    ("  shift.y = 10.\n", [(10, 0), (11, .5), (12, 2), (13, 4.5)]),
    ("  shift.z = -1.\n", [(0, -1), (1, -.5), (2, 1), (3, 3.5)]),
    ("  bound.y.min = 0.5\n  bound.y.max = 2.5\n", [(1, .5), (2, 2)]),
    ("  bound.z.min = 0.25\n  bound.z.max = 3\n", [(0, .25), (1, .5), (2, 2), (3, 3)]),
    ("  units.len.f = 1.\n", [(0, 0), (1000, 500), (2000, 2000), (3000, 4500)]),
    ("  point.dist.min = 1.5\n", [(0, 0), (2, 2)]),
    # shift before mirror: y -> -(y + 10); bounds before mirror: kept 1..2, then mirrored
    ("  mirror.y = 1\n  shift.y = 10.\n", [(-10, 0), (-11, .5), (-12, 2), (-13, 4.5)]),
    ("  mirror.y = 1\n  bound.y.min = 0.5\n  bound.y.max = 2.5\n", [(-1, .5), (-2, 2)]),
    # lengths converted last: shift in file units (m here), result in mm
    ("  units.len.f = 1.\n  shift.y = 1.\n", [(1000, 0), (2000, 500), (3000, 2000), (4000, 4500)]),
])
def test_each_key_gives_its_closed_form(tmp_path, keys, expected):
    """Each key on z = y^2/2 at y = 0..3: the transformed points follow from the key's definition (CONTACT
    read_simpack's modifications 1-10, in that order: dist.min, shift, rotate, bounds, mirror, inversion, units)."""
    y, z = read(tmp_path, keys)
    assert np.allclose(np.c_[y, z], np.array(expected, float), atol=1e-12)


def test_rotate_turns_about_the_origin_in_the_file_angle_unit(tmp_path):
    """rotate = 90 with units.ang.f = 180/pi (degrees) turns (y, z) into (-z, y): y' = y cos a - z sin a,
    z' = y sin a + z cos a at a = pi/2; applied after the shifts, so (1, 0) shifted by shift.y = 1 -> (0, 2)."""
    y, z = read(tmp_path, f"  units.ang.f = {180 / math.pi!r}\n  rotate = 90.\n")
    assert np.allclose(np.c_[y, z], [(-pz, py) for py, pz in POINTS], atol=1e-12)
    y, z = read(tmp_path, f"  units.ang.f = {180 / math.pi!r}\n  rotate = 90.\n  shift.y = 1.\n")
    assert np.allclose([y[0], z[0]], [0.0, 1.0], atol=1e-12)


def test_kind_comes_from_the_header_not_the_spline_type(tmp_path):
    """The spline block's 'type = 0' is the original data file's type (MBench_S1002_v3.prw has it): the header's
    type = 1 makes a wheel even in a .prr file; without a header type the extension decides."""
    kind, _, _ = simpack.read_simpack(write(tmp_path / "w.prr", "  type = 0\n"))
    assert kind == "wheel"
    kind, _, _ = simpack.read_simpack(write(tmp_path / "r.prw", "  type = 1\n", header="  type = 0\n"))
    assert kind == "rail"
    kind, _, _ = simpack.read_simpack(write(tmp_path / "x.prr", "  type = 1\n", header="  version = 1\n"))
    assert kind == "rail"


def test_mbench_structure_file_reads_back_to_the_lma_wheel():
    """The fixture (header type 1, spline type 0, mirror.y = 1, inversion = 1, one commented point) reads as a
    wheel whose points are the LMA construction at 0.25 mm, increasing y, flange at negative y (README.md beside it)."""
    kind, y, z = simpack.read_simpack(FIXTURE)
    assert kind == "wheel" and y.size == 536 and np.all(np.diff(y) > 0)
    assert np.max(np.abs(z - profiles.lma_wheel().evaluate(y)[0])) < 1e-6       # 6-decimal rounding
    prof = load_profile(str(FIXTURE), kind="wheel")
    assert prof.x_mm[np.argmax(prof.h_mm)] == pytest.approx(-54.0, abs=0.2)


def test_mbench_structure_gives_the_contacts_of_its_hand_mirrored_copy(tmp_path):
    """Must-show (issue 17): the file with mirror.y = 1 and inversion = 1 gives the same contacts as a copy mirrored
    by hand (y -> -y, mirror.y = 0) — over a lateral sweep of the rigid wheelset (contact positions and rolling radii
    equal to 1e-12 m) and in the static contact solution at y = 3 mm (fragility contact, Model 2)."""
    from fragility.profiles.static_contact import ContactRequest, solve_contact, tables_for
    from kernels import contact_geometry

    text = FIXTURE.read_text()
    head, rest = text.split("point.begin\n", 1)
    pts, tail = rest.split("  point.end", 1)
    flipped = [f"   {-float(a):11.6f} {b}" for a, b in (ln.split()[:2] for ln in pts.splitlines()
                                                         if ln.strip() and not ln.lstrip().startswith("!"))]
    copy = tmp_path / "hand_mirrored.prw"
    copy.write_text(head.replace("mirror.y      = 1", "mirror.y      = 0") + "point.begin\n" + "\n".join(flipped)
                    + "\n  point.end" + tail)
    y = np.array([-4.0, 0.0, 2.0, 4.0, 6.0]) * 1e-3
    a = contact_geometry.rigid_sweep(tables_for(str(FIXTURE), "chn60"), y)
    b = contact_geometry.rigid_sweep(tables_for(str(copy), "chn60"), y)
    for key in ("x_wheel", "rolling_radius", "contact_angle", "roll"):
        assert np.allclose(a[key], b[key], rtol=0, atol=1e-12), key
    ra, rb = (solve_contact(ContactRequest(model=2, y_mm=3.0, dz_mm=0.05, wheel_profile=str(p))) for p in (FIXTURE, copy))
    for side in ("left", "right"):
        assert [c["y_wheel_mm"] for c in ra["wheels"][side]] == pytest.approx([c["y_wheel_mm"] for c in rb["wheels"][side]], abs=1e-9)
        assert [c["normal_force_N"] for c in ra["wheels"][side]] == pytest.approx([c["normal_force_N"] for c in rb["wheels"][side]], rel=1e-9)


def test_without_mirror_flag_the_same_points_are_refused_naming_the_flag(tmp_path):
    """The fixture with mirror.y = 0 has its flange at positive y: refused, the message names mirror.y."""
    bad = tmp_path / "unmirrored.prw"
    bad.write_text(FIXTURE.read_text().replace("mirror.y      = 1", "mirror.y      = 0"))
    with pytest.raises(UserInputError, match="mirror.y = 1"):
        load_profile(str(bad), kind="wheel")


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "fragility", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def _wheel_rows(y):
    h = profiles.lma_wheel().evaluate(np.asarray(y, float))[0]
    return list(zip(y, h))


@pytest.mark.parametrize("name, rows, needle", [
    ("turns_back.txt", None, "not monotonic"),
    ("flange_right.txt", "mirror", "positive lateral position"),
    ("nan.txt", "nan", "non-finite"),
    ("flange_right.prw", "mirror", "mirror.y = 1"),
])
def test_malformed_profiles_get_one_line_and_exit_2(tmp_path, name, rows, needle):
    """Bad input (docs/design.md §5): points that turn back in y, a flange at positive y with no mirror flag, a NaN —
    `fragility profiles FILE` prints one line on stderr, nothing on stdout, exit code 2, no traceback."""
    y = np.arange(-69.0, 64.0, 1.0)
    pts = _wheel_rows(y)
    if rows is None:
        pts[40], pts[41] = pts[41], pts[40]          # y goes back once
    elif rows == "mirror":
        pts = [(-a, b) for a, b in pts][::-1]
    else:
        pts[30] = (pts[30][0], float("nan"))
    path = tmp_path / name
    if name.endswith(".prw"):
        write(path, points=pts)
    else:
        path.write_text("\n".join(f"{a} {b}" for a, b in pts) + "\n")
    p = _cli("profiles", str(path), "--kind", "wheel", cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
    assert needle in p.stderr, p.stderr
