"""The converged reference of the contact search (benchmarks/contact_accuracy.py).

The reference is the same search (kernels/contact_numpy.py, steps 1-8; seed Eqs. 1-9) with the
wheel profile sampled every 0.05 mm instead of the simulator's 0.5 mm (README "The simulator";
fragility.campaign.settings.SimulationSettings.wheel_step_mm), the rail every 0.05 mm as always.
"""

import numpy as np
import pytest

from kernels import contact, wheelset_statics
from kernels.contact_tables import C, S, build_tables, zero_states

#: fixed poses (y m, roll rad, yaw rad), each 60 um below first touch: tread contacts on the 1:40
#: line and the R450 arc, and a flange contact (the last)
POSES = ((-4e-3, 0.0, 0.0), (0.0, 1e-3, 0.0), (3e-3, 0.0, 2e-3), (6e-3, -1e-3, 0.0), (8e-3, 0.0, 0.0),
         (9.5e-3, 1e-3, -2e-3))
APPROACH_M = 6e-5
STEPS_MM = (0.5, 0.05, 0.025)


@pytest.fixture(scope="module")
def solutions(taichi_ready):
    touch_tables = build_tables(wheel_step_mm=0.0125)
    st = zero_states(len(POSES))
    for i, (y, roll, yaw) in enumerate(POSES):
        st[i, S["y"]], st[i, S["roll"]], st[i, S["yaw"]] = y, roll, yaw
        st[i, S["z"]] = max(wheelset_statics.touch_height(touch_tables, y, roll, yaw)) - APPROACH_M
    st = np.repeat(st, 3, axis=0)
    models = np.tile(np.array([1, 2, 3], np.int32), len(POSES))
    return {h: contact.solve_static(build_tables(wheel_step_mm=h), st, models) for h in STEPS_MM}


def _largest_difference(a, b, field):
    assert np.array_equal(a["counts"], b["counts"])
    held = np.arange(a["contacts"].shape[2])[None, None, :] < a["counts"][..., None]
    return float(np.abs(a["contacts"][..., C[field]] - b["contacts"][..., C[field]])[held].max())


def test_reference_step_is_converged_and_far_below_the_scan_error(solutions):
    """Halving the reference's 0.05 mm step changes contact position, compression and contact angle
    by far less (over 100x) than the 0.5 mm scan differs from the reference, on tread and flange
    poses under Models 1-3 (Model 4's K also depends on the wheel step through the patch-averaged
    curvature, see benchmarks/contact_accuracy.py)."""
    coarse, ref, finer = (solutions[h] for h in STEPS_MM)
    assert (ref["counts"] > 0).sum() == 18
    held = np.arange(4)[None, None, :] < ref["counts"][..., None]
    assert (ref["contacts"][..., C["zone"]][held] == 1).sum() == 3      # the flange pose, every model
    limits = {"x_wheel": 1e-6, "delta": 5e-8, "contact_angle": 1e-8}
    for field, limit in limits.items():
        converged = _largest_difference(ref, finer, field)
        scan_error = _largest_difference(coarse, ref, field)
        assert converged < limit, field
        assert scan_error > 100.0 * converged, field
    fn = ref["contacts"][..., C["normal_force"]][held]
    fn_finer = finer["contacts"][..., C["normal_force"]][held]
    assert np.max(np.abs(fn_finer / fn - 1.0)) < 1e-3
