"""Profiles from files: SIMPACK .prw/.prr and two-column coordinates; malformed files rejected."""

import numpy as np
import pytest

from fragility.errors import UserInputError
from fragility.profiles.files import load_profile, write_simpack
from kernels import profiles


def test_simpack_wheel_round_trip(tmp_path):
    """LMA written as .prw (z downward, mm) reads back to the analytic profile within 10 µm, with its
    flange boundary at the R90/R14 joint (-28.47 mm) recovered from the slope."""
    lma = profiles.lma_wheel()
    x = np.arange(-69.0, 65.0, 0.2)
    h = lma.evaluate(x)[0]
    path = tmp_path / "lma.prw"
    write_simpack(path, "wheel", x[::-1], h[::-1], comment="LMA test")   # SIMPACK wheels run descending
    prof = load_profile(str(path), kind="wheel")
    assert prof.kind == "wheel"
    inner = (prof.x_mm > -60) & (prof.x_mm < 55)
    assert np.max(np.abs(prof.h_mm[inner] - lma.evaluate(prof.x_mm[inner])[0])) < 0.010
    assert prof.flange_boundary_x == pytest.approx(-28.47, abs=0.3)


def test_simpack_rail_and_plain_columns_agree(tmp_path):
    """CHN60 as .prr (z downward) and as a two-column file (h upward) give the same profile."""
    rail = profiles.chn60_rail()
    x = np.arange(-37.8, 37.8, 0.1)
    h = rail.evaluate(x)[0]
    write_simpack(tmp_path / "r.prr", "rail", x, h)
    (tmp_path / "r.txt").write_text("y_mm z_mm\n" + "\n".join(f"{a:.6f} {b:.6f}" for a, b in zip(x, h)))
    a = load_profile(str(tmp_path / "r.prr"), kind="rail")
    b = load_profile(str(tmp_path / "r.txt"), kind="rail")
    assert np.allclose(a.h_mm, b.h_mm, atol=1e-6)
    crown = np.abs(a.x_mm) < 8
    assert np.median(a.radius_m[crown]) == pytest.approx(0.3, rel=0.05)


@pytest.mark.parametrize("content, needle", [
    ("header.begin\n type = 1\nheader.end\nspline.begin\n point.begin\n 1.0 2.0\n 2.0 x\n point.end\n", "line 7"),
    ("header.begin\n type = 1\nheader.end\nspline.begin\n point.begin\n 1.0 2.0\n 2.0 3.0\n", "truncated"),
    ("just some text\n", "point.begin"),
    ("header.begin\n type = 1\nheader.end\n point.begin\n 1 nan\n point.end\n", "non-finite"),
])
def test_malformed_simpack_files_name_file_and_line(tmp_path, content, needle):
    path = tmp_path / "bad.prw"
    path.write_text(content)
    with pytest.raises(UserInputError) as err:
        load_profile(str(path), kind="wheel")
    msg = str(err.value)
    assert "bad.prw" in msg and needle in msg and "\n" not in msg


def test_unknown_name_and_wrong_kind():
    with pytest.raises(UserInputError, match="neither a built-in"):
        load_profile("S1002-does-not-exist")
    with pytest.raises(UserInputError, match="rail profile, not a wheel"):
        load_profile("CHN60", kind="wheel")
