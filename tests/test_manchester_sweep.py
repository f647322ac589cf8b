"""Model 5 on the Manchester contact benchmark's S1002 / UIC60 sweep (docs/physics.md §13).

References, each independent of the package's contact search:

* the rigid contact of the same pair by brute force on 0.002 mm profiles
  (:mod:`fragility.validation.rigid_contact`, unyawed): Model 5's main patch must approach its
  contact angle as the load vanishes and reproduce its jumps (tread -> flange root -> flank);
* CONTACT's static solution of benchmark case A-2.2 (eve70a/CONTACT, ``examples/mbench_a22_left.inp``:
  the roll at which its exact half-space solution carries 10 kN on each wheel; docs/physics.md S3),
  and its user guide §5.7: two contact patches on the flange-side wheel at y = 5 mm.
"""

import pytest

from fragility.profiles.files import load_profile
from fragility.validation import manchester_sweep as ms
from fragility.validation.rigid_contact import RigidWheelset, flange_jump


@pytest.fixture(scope="module")
def tables():
    return ms.benchmark_tables()


@pytest.fixture(scope="module")
def rigid():
    return RigidWheelset(load_profile("s1002", kind="wheel"), load_profile("uic60", kind="rail"))


def _main_angle(tables, y_mm, load_kN, yaw_per_mm=0.0):
    return ms.sweep_point(tables, y_mm, load_kN=load_kN, yaw_per_mm=yaw_per_mm)["model5_main"]


@pytest.mark.parametrize("y_mm", [4.0, 7.0])
def test_main_patch_angle_tends_to_the_rigid_contact_angle_as_the_load_vanishes(tables, rigid, y_mm):
    """On the tread (y = 4 mm) and on the flange (7 mm, 61.5°): the gap between Model 5's main-patch angle
    and the brute-force rigid contact angle shrinks with the load (10, 2, 0.5 kN per wheel; measured 0.03,
    0.01, 0.005° on the tread, 0.37, 0.12, 0.05° on the flange) and is below 0.06° at 0.5 kN."""
    ref = rigid.contact(y_mm)["left"]["contact_angle_deg"]
    gaps = [abs(_main_angle(tables, y_mm, p)["contact_angle_deg"] - ref) for p in (10.0, 2.0, 0.5)]
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 0.06


def test_main_patch_reproduces_the_rigid_jumps_to_flange_root_and_flank(tables, rigid):
    """The rigid contact jumps from the tread (7.2°) to the flange root (17.2°) at y = 4.992 mm and from the root
    (39°) to the 70° flank at 6.260 mm; the second lies where CONTACT's roll jumps, between 6.0 and 6.5 mm
    (0.63 -> 4.38 mrad, mbench_a22_left.inp). At 0.5 kN Model 5's main patch switches within 0.03 mm of both."""
    y1, y2 = flange_jump(rigid, 4.5, 5.5), flange_jump(rigid, 6.0, 6.5)
    assert y1 == pytest.approx(4.992, abs=0.01) and 6.0 < y2 < 6.5
    before, after = _main_angle(tables, y1 - 0.03, 0.5), _main_angle(tables, y1 + 0.03, 0.5)
    assert before["zone"] == "tread" and before["contact_angle_deg"] < 8.0
    assert after["zone"] == "flange" and 16.0 < after["contact_angle_deg"] < 18.0
    before, after = _main_angle(tables, y2 - 0.03, 0.5), _main_angle(tables, y2 + 0.03, 0.5)
    assert before["contact_angle_deg"] < 40.0 and after["contact_angle_deg"] > 69.0


def test_roll_follows_contacts_static_solution_of_case_a22(tables):
    """Benchmark case A-2.2 (10 kN per wheel, yaw 2.4 mrad/mm): Model 5's roll for equal wheel loads lies within 7 %
    of CONTACT's (measured -2.4, -5.0, -3.9, -0.5 % at 2, 5, 6.5, 9 mm; at most 6.5 % over the sweep; the
    benchmark's UIC60 file differs from the EN 60E1 head by up to 0.04 mm); at y = 5 mm the flange-side wheel
    holds two patches, as CONTACT finds (user guide §5.7)."""
    for y_mm in (2.0, 5.0, 6.5, 9.0):
        row = ms.sweep_point(tables, y_mm)
        ref = ms.CONTACT_ROLL_RAD[int(round(2 * y_mm))]
        assert -row["model5_roll_rad"] == pytest.approx(ref, rel=0.07)       # opposite sign conventions
        if y_mm == 5.0:
            assert len(row["model5_patches"]) == 2


@pytest.mark.parametrize("argv", [["--load-kN", "-1"], ["--load-kN", "nan"], ["--yaw-per-mm", "0.5"]])
def test_bad_input_is_one_line_and_exit_2(argv, capsys):
    assert ms.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("manchester_sweep: error:") and "\n" not in err
