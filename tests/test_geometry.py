"""Contact geometry (fragility geometry, kernels.contact_geometry): Δr, equivalent conicity, jumps, the command."""

import json
import subprocess
import sys

import numpy as np
import pytest

from kernels import contact_geometry
from kernels.contact_tables import build_tables


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "fragility", *args], capture_output=True, text=True, cwd=cwd, timeout=600)


@pytest.mark.parametrize("gamma", [0.025, 1 / 15, 0.2])
def test_conicity_of_a_cone_is_its_cone_angle(gamma):
    """Closed form: a cone wheelset of conicity gamma has Δr = 2 gamma y, and the harmonic linearisation of
    EN 15302 returns gamma exactly (the fundamental of a linear function is itself)."""
    y = np.linspace(-10, 10, 201)
    assert contact_geometry.equivalent_conicity(y, 2 * gamma * y, 3.0) == pytest.approx(gamma, rel=1e-12)


def test_conicity_of_linear_and_cubic_delta_r():
    """Closed forms of gamma_e = (1/(pi A)) ∫ Δr(A sin t)/2 sin t dt: Δr = s y gives s/2; Δr = c y^3 gives
    3 c A^2 / 8 (∫ sin^4 = 3 pi / 4); the y^3 case on a 0.01 mm grid, linearly interpolated, to 1e-4."""
    y = np.linspace(-5, 5, 1001)
    assert contact_geometry.equivalent_conicity(y, 0.08 * y, 3.0) == pytest.approx(0.04, rel=1e-12)
    assert contact_geometry.equivalent_conicity(y, 0.01 * y**3, 3.0) == pytest.approx(3 * 0.01 * 9 / 8, rel=1e-4)
    with pytest.raises(ValueError):
        contact_geometry.equivalent_conicity(y[y > -2], 0.08 * y[y > -2], 3.0)


def test_rigid_sweep_of_a_symmetric_pair_is_antisymmetric():
    """LMA on CHN60 (both symmetric, both rails canted alike): Δr(-y) = -Δr(y), roll(-y) = -roll(y), Δr(0) = 0,
    and on the 1:40 tread the contact angle is the cant-free tread slope atan(1/40) at y = 0 (docs/physics.md §1.2)."""
    tab = build_tables()
    sw = contact_geometry.rigid_sweep(tab, np.array([-2.0, 0.0, 2.0]) * 1e-3)
    dr = sw["rolling_radius"][0] - sw["rolling_radius"][1]
    assert dr[1] == pytest.approx(0.0, abs=1e-12) and dr[0] == pytest.approx(-dr[2], abs=1e-9)
    assert sw["roll"][0] == pytest.approx(-sw["roll"][2], abs=1e-12) and dr[2] > 0
    assert np.degrees(sw["contact_angle"][:, 1]) == pytest.approx([np.degrees(np.arctan(1 / 40))] * 2, abs=1e-6)
    assert list(sw["zones"][:, 1]) == [1, 1]


def test_jump_is_confirmed_by_bisection_and_continuous_motion_is_not():
    """Between y = 9.0 and 9.1 mm the LMA/CHN60 contact leaves the R90 throat for the R14 flange root (x_wheel about
    -25 -> -30 mm, a discontinuity that survives bisection to 1 µm); between 3.0 and 3.5 mm it moves 1.5 mm along the
    R450 tread arc continuously (over 1 µm: 3 nm), so a 1 mm threshold flags it as a candidate only."""
    tab = build_tables()
    jump = contact_geometry.confirm_jump(tab, 9.0e-3, 9.1e-3, 0, 2e-3)
    assert jump is not None and jump[2] * 1e3 == pytest.approx(-25.2, abs=0.3) and jump[3] * 1e3 == pytest.approx(-30.2, abs=0.3)
    assert contact_geometry.confirm_jump(tab, 3.0e-3, 3.5e-3, 0, 1e-3) is None


def test_geometry_json_gives_the_delta_r_that_contact_implies(tmp_path):
    """Must-show (issue 17): at y = 3 mm `fragility geometry --json` gives the Δr that `fragility contact` implies
    (left minus right rolling radius of the loaded wheelset, Model 2, 68.6 kN per wheel) within 0.05 mm; the JSON
    carries the documented keys and the plot is written as a PNG."""
    png = tmp_path / "geom.png"
    g = run_cli("geometry", "--json", "--step-mm", "0.5", "--y-max-mm", "4", "--plot", str(png), cwd=tmp_path)
    assert g.returncode == 0, g.stderr
    geo = json.loads(g.stdout)
    row = next(r for r in geo["rows"] if r["y_mm"] == pytest.approx(3.0))
    keys = {"y_mm", "delta_r_mm", "contact_angle_left_deg", "contact_angle_right_deg", "zones_left", "zones_right"}
    assert keys <= set(row) and {"rows", "equivalent_conicity_3mm", "jumps"} <= set(geo)
    c = run_cli("contact", "--model", "2", "--y-mm", "3", "--load-kN", "68.6", "--json", cwd=tmp_path)
    assert c.returncode == 0, c.stderr
    wheels = json.loads(c.stdout)["wheels"]
    dr_contact = (wheels["left"][0]["rolling_radius_m"] - wheels["right"][0]["rolling_radius_m"]) * 1e3
    assert row["delta_r_mm"] == pytest.approx(dr_contact, abs=0.05)
    assert 0.0 < geo["equivalent_conicity_3mm"] < 0.1
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("args", [
    ("geometry", "--step-mm", "0"),
    ("geometry", "--y-max-mm", "2"),
    ("geometry", "--wheel", "chn60"),
    ("geometry", "--plot", "out.pdf"),
])
def test_geometry_bad_arguments_give_one_line_and_exit_2(tmp_path, args):
    p = run_cli(*args, cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr
