"""Model 5's main contact patch over the Manchester contact benchmark's lateral sweep, beside Model 4.

The set-up is case A-2.2 of the Manchester contact benchmark (Shackleton P., Iwnicki S.,
"Comparison of wheel-rail contact codes for railway vehicle simulation: an introduction to the
Manchester Contact Benchmark and initial results", Vehicle System Dynamics 46(Suppl.):181-197,
2008), as CONTACT's distribution states it (S3: eve70a/CONTACT ``examples/mbench_a22_left.inp``
and its user guide §5.7): new S1002 wheels (:func:`kernels.en_profiles.s1002_wheel`) on new UIC60
rails inclined 1:40 (:func:`kernels.en_profiles.uic60_rail`), gauge 1435 mm measured 14 mm below
the rail top, back-to-back 1360 mm, nominal rolling radius 460 mm; the wheelset shifted laterally
0-10 mm in 0.5 mm steps and yawed 2.4 mrad per mm of shift (0-24 mrad); 10 kN vertical load on
each wheel; G = 82 GPa, nu = 0.28; V = 2 m/s (creepages only).

Per lateral position: Model 4's static state (equal wheel loads, :func:`kernels.wheelset_statics.solve_load`)
and its zones, then Model 5's own (:func:`kernels.kik_piotrowski.solve_load`) and its patches on
the flange-side (left) wheel; the **main patch** is the one carrying the largest normal force.
Compared with (docs/physics.md §13): the rigid contact of the same pair by brute force
(:mod:`fragility.validation.rigid_contact`, unyawed), and the roll angle of CONTACT's static
solution (the ROLL column of ``mbench_a22_left.inp``, CONTACT's exact half-space solution with the
load shared equally: it follows the contact points' heights, so it checks where the contact is).
No published table of the benchmark's contact angles was found; Shackleton & Iwnicki give theirs
as figures.

Run as ``python -m fragility.validation.manchester_sweep [--json] [--load-kN P] [--yaw-per-mm Q]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from fragility.errors import UserInputError
from fragility.validation.study_cli import print_study

#: the benchmark's assembly (mbench_a22_left.inp: GAUGHT 14, GAUGWD 1435, FBDIST 1360, FBPOS -70,
#: NOMRAD 460, POISS 0.28, GG 82000 N/mm^2; the rail canted 1:40 in its profile file)
ASSEMBLY = dict(gauge_mm=1435.0, gauge_depth_mm=14.0, back_to_back_mm=1360.0, nominal_radius_m=0.46,
                rail_cant=1.0 / 40.0, young_Pa=2.0 * 82e9 * (1.0 + 0.28), poisson=0.28)
WHEEL, RAIL = "s1002", "uic60"
#: case A-2.2: yaw = 2.4 mrad per mm of lateral shift, 10 kN per wheel, V = 2 m/s
YAW_PER_MM = 2.4e-3
LOAD_KN = 10.0
SPEED_MPS = 2.0
Y_MM = tuple(0.5 * i for i in range(21))
#: roll of CONTACT's static solution per lateral position, rad (mbench_a22_left.inp, cases 1-21;
#: its sign: the flange-side wheel rises with negative ROLL)
CONTACT_ROLL_RAD = (0.0, -2.304e-5, -5.049e-5, -8.103e-5, -1.1280e-4, -1.4570e-4, -1.8030e-4, -2.1680e-4,
                    -2.5570e-4, -2.9770e-4, -3.5540e-4, -4.7770e-4, -6.2720e-4, -4.37600e-3, -6.39300e-3,
                    -7.64200e-3, -8.60600e-3, -9.40800e-3, -1.010113e-2, -1.071386e-2, -1.126431e-2)


def benchmark_tables():
    """(Model 4 tables, Model 5 tables) of the benchmark pair and assembly."""
    from fragility.profiles.static_contact import tables_for
    from kernels import kik_piotrowski as kp

    return (tables_for(WHEEL, RAIL, **ASSEMBLY),
            tables_for(WHEEL, RAIL, wheel_step_mm=kp.WHEEL_STEP_MM, **ASSEMBLY))


def sweep_point(tables, y_mm: float, load_kN: float = LOAD_KN, yaw_per_mm: float = YAW_PER_MM) -> dict:
    """One lateral position: Model 4's zones and Model 5's patches on the left (flange-side) wheel."""
    from kernels import contact, kik_piotrowski as kp, wheelset_statics
    from kernels.contact_tables import C, S

    tab4, tab5 = tables
    yaw = yaw_per_mm * y_mm
    try:
        st4 = wheelset_statics.solve_load(tab4, 4, y_mm * 1e-3, load_kN * 1e3, yaw=yaw, speed=SPEED_MPS)
        st5 = kp.solve_load(tab5, st4, load_kN * 1e3)
    except (ValueError, RuntimeError) as exc:
        raise UserInputError(f"y = {y_mm} mm: {exc}") from None
    m4 = contact.solve_static(tab4, st4[None], 4)
    zones4 = [{"contact_angle_deg": math.degrees(v[C["contact_angle"]]), "normal_force_N": float(v[C["normal_force"]]),
               "y_wheel_mm": float(v[C["x_wheel"]] * 1e3)}
              for v in (m4["contacts"][0, 0, k] for k in range(int(m4["counts"][0, 0])))]
    patches = kp.wheelset_patches(tab5, st5)[0][0]
    m5 = [{"contact_angle_deg": math.degrees(p["contact_angle"]), "normal_force_N": float(p["normal_force"]),
           "y_wheel_mm": p["ref_x_wheel"] * 1e3, "track_y_mm": p["ref_y"] * 1e3, "track_z_mm": p["ref_z"] * 1e3,
           "width_mm": p["ds"] * p["s"].size * 1e3, "zone": "flange" if p["zone"] else "tread"} for p in patches]
    main = max(m5, key=lambda p: p["normal_force_N"]) if m5 else None
    return {"y_mm": y_mm, "yaw_mrad": yaw * 1e3, "model5_main": main, "model5_patches": m5,
            "model5_roll_rad": float(st5[S["roll"]]), "model4_zones": zones4, "model4_roll_rad": float(st4[S["roll"]])}


def sweep(y_values=Y_MM, load_kN: float = LOAD_KN, yaw_per_mm: float = YAW_PER_MM, tables=None) -> list[dict]:
    """The benchmark sweep: one row per lateral position, with the rigid contact (unyawed) and
    CONTACT's roll beside it where the position is one of the benchmark's."""
    from fragility.profiles.files import load_profile
    from fragility.validation.rigid_contact import RigidSetup, RigidWheelset

    tables = tables or benchmark_tables()
    rigid = RigidWheelset(load_profile(WHEEL, kind="wheel"), load_profile(RAIL, kind="rail"),
                          RigidSetup(gauge_mm=ASSEMBLY["gauge_mm"], gauge_depth_mm=ASSEMBLY["gauge_depth_mm"],
                                     back_to_back_mm=ASSEMBLY["back_to_back_mm"],
                                     nominal_radius_mm=ASSEMBLY["nominal_radius_m"] * 1e3,
                                     cant_rad=math.atan(ASSEMBLY["rail_cant"])))
    rows = []
    for y in y_values:
        row = sweep_point(tables, y, load_kN, yaw_per_mm)
        rc = rigid.contact(y)
        row["rigid"] = {"contact_angle_deg": rc["left"]["contact_angle_deg"], "x_wheel_mm": rc["left"]["x_wheel_mm"],
                        "roll_rad": rc["roll_rad"]}
        k = int(round(2 * y))
        row["contact_roll_rad"] = CONTACT_ROLL_RAD[k] if abs(2 * y - k) < 1e-9 and 0 <= k < 21 else None
        rows.append(row)
    return rows


def _zones_text(zones) -> str:
    return ", ".join(f"{z['contact_angle_deg']:.2f}° ({z['normal_force_N'] / 1e3:.1f})" for z in zones) or "—"


def markdown(rows: list[dict]) -> str:
    """The README's table: per lateral position Model 5's main patch beside Model 4's zones."""
    lines = ["| y mm | yaw mrad | M5 main: angle | y_w mm | F_N kN | width mm | M5 patches | M4 zones: angle (F_N kN) "
             "| rigid angle (ψ = 0) | roll M5 / CONTACT mrad |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        m = r["model5_main"]
        roll_c = "—" if r["contact_roll_rad"] is None else f"{r['contact_roll_rad'] * 1e3:.3f}"
        # the package's roll is positive where the left (flange-side) wheel rises; CONTACT's negative
        lines.append(f"| {r['y_mm']:.1f} | {r['yaw_mrad']:.1f} | {m['contact_angle_deg']:.2f}° ({m['zone']}) | "
                     f"{m['y_wheel_mm']:.2f} | {m['normal_force_N'] / 1e3:.2f} | {m['width_mm']:.2f} | "
                     f"{len(r['model5_patches'])} | {_zones_text(r['model4_zones'])} | "
                     f"{r['rigid']['contact_angle_deg']:.2f}° | {-r['model5_roll_rad'] * 1e3:.3f} / {roll_c} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m fragility.validation.manchester_sweep",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--load-kN", type=float, default=LOAD_KN, help="vertical load on each wheel (default 10 kN)")
    p.add_argument("--yaw-per-mm", type=float, default=YAW_PER_MM,
                   help="yaw per mm of lateral shift, rad (default 2.4e-3, the benchmark's; 0 for none)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)
    try:
        if not (math.isfinite(args.load_kN) and args.load_kN > 0):
            raise UserInputError(f"--load-kN must be a positive number, got {args.load_kN}")
        if not (math.isfinite(args.yaw_per_mm) and abs(args.yaw_per_mm) * max(Y_MM) <= 0.1):
            raise UserInputError(f"--yaw-per-mm must be finite, at most 0.01 rad/mm in size, got {args.yaw_per_mm}")
        t0 = time.time()
        rows = sweep(load_kN=args.load_kN, yaw_per_mm=args.yaw_per_mm)
    except UserInputError as exc:
        print(f"manchester_sweep: error: {exc}", file=sys.stderr)
        return 2
    setup = {"wheel": WHEEL, "rail": RAIL, **ASSEMBLY, "load_kN": args.load_kN, "yaw_per_mm_rad": args.yaw_per_mm,
             "speed_mps": SPEED_MPS}
    return print_study(args.json, {"setup": setup, "rows": rows}, markdown(rows),
                       f"S1002 on UIC60 1:40, {args.load_kN:g} kN per wheel, yaw {args.yaw_per_mm * 1e3:g} mrad/mm",
                       t0)


if __name__ == "__main__":
    sys.exit(main())
