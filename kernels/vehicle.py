"""CRH2 car (31 DOF): suspension, inertia and gravity forces as Taichi functions (seed §3.1, Eq. 13).

Bodies and DOFs follow :mod:`kernels.layout`; displacements are measured from the static
equilibrium, so gravity on the car body and bogies is balanced by the suspension preloads and
drops out; each wheelset keeps its constant load -(m_w g + primary preloads) = -2P, balanced at
rest by its static contact forces.

Small rotations: a point (x_a, y_a, z_a) of a body (relative to its centre of mass) moves by
    dX = -y_a psi + z_a beta,  dY = y + x_a psi - z_a phi,  dZ = z + y_a phi - x_a beta
and a force F there gives the generalised forces (F_y, F_z, M_x = y_a F_z - z_a F_y,
M_y = z_a F_x - x_a F_z, M_z = x_a F_y - y_a F_x). Every suspension element is a spring-damper
between two such points:

* primary (8 axle boxes): vertical, lateral, longitudinal springs, vertical and lateral dampers,
  at the axle height, ±primary_half_span laterally, ±wheelbase_half from the bogie centre;
* secondary (4 air springs): vertical, lateral, longitudinal springs and vertical dampers at
  ±secondary_half_span, at secondary_height above the rail; one lateral damper per bogie whose
  force saturates at its relief force; the lateral bump stop (free gap, then a stiff spring);
  an anti-roll bar (roll stiffness between car body and bogie);
* yaw dampers (2 per bogie, ±yaw_damper_half_span): longitudinal, bilinear with blow-off.

Gyroscopic terms of the spinning wheelsets and products of inertia are neglected.
"""

import taichi as ti

from kernels.layout import BODY_DOF, BOGIE0, CAR, DPITCH, DROLL, DY, DYAW, DZ, VP, WHEELSET0


@ti.func
def point_motion(X: ti.template(), V: ti.template(), i, body, xa, ya, za):
    """Displacement and velocity (x, y, z) of a body point, small rotations."""
    o = body * BODY_DOF
    dx = -ya * X[i, o + DYAW] + za * X[i, o + DPITCH]
    dy = X[i, o + DY] + xa * X[i, o + DYAW] - za * X[i, o + DROLL]
    dz = X[i, o + DZ] + ya * X[i, o + DROLL] - xa * X[i, o + DPITCH]
    vx = -ya * V[i, o + DYAW] + za * V[i, o + DPITCH]
    vy = V[i, o + DY] + xa * V[i, o + DYAW] - za * V[i, o + DROLL]
    vz = V[i, o + DZ] + ya * V[i, o + DROLL] - xa * V[i, o + DPITCH]
    return dx, dy, dz, vx, vy, vz


@ti.func
def add_point_force(F: ti.template(), i, body, xa, ya, za, fx, fy, fz):
    o = body * BODY_DOF
    F[i, o + DY] = F[i, o + DY] + fy
    F[i, o + DZ] = F[i, o + DZ] + fz
    F[i, o + DROLL] = F[i, o + DROLL] + (ya * fz - za * fy)
    F[i, o + DPITCH] = F[i, o + DPITCH] + (za * fx - xa * fz)
    F[i, o + DYAW] = F[i, o + DYAW] + (xa * fy - ya * fx)


@ti.func
def saturated(f, limit):
    return ti.min(ti.max(f, -limit), limit)


@ti.func
def yaw_damper_force(v, c1, f_blow, c2):
    """Bilinear damper: slope c1 up to the blow-off force, c2 beyond (docs/physics.md §3.3, S24)."""
    f = c1 * v
    v_blow = f_blow / c1
    if v > v_blow:
        f = f_blow + c2 * (v - v_blow)
    elif v < -v_blow:
        f = -f_blow + c2 * (v + v_blow)
    return f


@ti.func
def link(X: ti.template(), V: ti.template(), F: ti.template(), i, body_a, xa, ya, za, body_b, xb, yb, zb,
         kx, ky, kz, cx, cy, cz):
    """Linear spring-damper (per axis) between a point of body_a and a point of body_b."""
    ax, ay, az, avx, avy, avz = point_motion(X, V, i, body_a, xa, ya, za)
    bx, by, bz, bvx, bvy, bvz = point_motion(X, V, i, body_b, xb, yb, zb)
    fx = -kx * (ax - bx) - cx * (avx - bvx)
    fy = -ky * (ay - by) - cy * (avy - bvy)
    fz = -kz * (az - bz) - cz * (avz - bvz)
    add_point_force(F, i, body_a, xa, ya, za, fx, fy, fz)
    add_point_force(F, i, body_b, xb, yb, zb, -fx, -fy, -fz)


@ti.func
def suspension_forces(vp: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(), i):
    """All suspension forces of case i added to F (generalised forces on the 7 bodies)."""
    lc = vp[VP["bogie_half_distance_m"]]
    lt = vp[VP["wheelbase_half_m"]]
    dp = vp[VP["primary_half_span_m"]]
    ds = vp[VP["secondary_half_span_m"]]
    dyd = vp[VP["yaw_damper_half_span_m"]]
    r0 = vp[VP["nominal_radius_m"]]
    hc = vp[VP["car_cg_height_m"]]
    hb = vp[VP["bogie_cg_height_m"]]
    hs = vp[VP["secondary_height_m"]]
    for j in range(2):                       # bogies: 0 front, 1 rear
        bogie = BOGIE0 + j
        xb = lc * (1.0 - 2.0 * j)            # bogie centre along the car body
        for side in range(2):
            sig = 1.0 - 2.0 * side
            # primary suspension: axle boxes of this bogie's two wheelsets
            for a in range(2):
                ws = WHEELSET0 + 2 * j + a
                xa = lt * (1.0 - 2.0 * a)
                link(X, V, F, i, bogie, xa, sig * dp, r0 - hb, ws, 0.0, sig * dp, 0.0,
                     vp[VP["primary_longitudinal_N_per_m"]], vp[VP["primary_lateral_N_per_m"]],
                     vp[VP["primary_vertical_N_per_m"]], 0.0, vp[VP["primary_lateral_Ns_per_m"]],
                     vp[VP["primary_vertical_Ns_per_m"]])
            # air spring
            link(X, V, F, i, CAR, xb, sig * ds, hs - hc, bogie, 0.0, sig * ds, hs - hb,
                 vp[VP["secondary_longitudinal_N_per_m"]], vp[VP["secondary_lateral_N_per_m"]],
                 vp[VP["secondary_vertical_N_per_m"]], 0.0, 0.0, vp[VP["secondary_vertical_Ns_per_m"]])
            # yaw damper (longitudinal)
            _cx, _cy, _cz, cvx, _cvy, _cvz = point_motion(X, V, i, CAR, xb, sig * dyd, hs - hc)
            _bx, _by, _bz, bvx, _bvy, _bvz = point_motion(X, V, i, bogie, 0.0, sig * dyd, hs - hb)
            fyd = -yaw_damper_force(cvx - bvx, vp[VP["yaw_damper_Ns_per_m"]], vp[VP["yaw_damper_blowoff_N"]],
                                    vp[VP["yaw_damper_blowoff_Ns_per_m"]])
            add_point_force(F, i, CAR, xb, sig * dyd, hs - hc, fyd, 0.0, 0.0)
            add_point_force(F, i, bogie, 0.0, sig * dyd, hs - hb, -fyd, 0.0, 0.0)
        # secondary lateral damper (saturating) and lateral bump stop, at the bogie centre
        _cx, cy, _cz, _cvx, cvy, _cvz = point_motion(X, V, i, CAR, xb, 0.0, hs - hc)
        _bx, by, _bz, _bvx, bvy, _bvz = point_motion(X, V, i, bogie, 0.0, 0.0, hs - hb)
        fy = -saturated(vp[VP["secondary_lateral_damper_Ns_per_m"]] * (cvy - bvy),
                        vp[VP["secondary_lateral_damper_saturation_N"]])
        rel = cy - by
        gap = vp[VP["lateral_stop_gap_m"]]
        if rel > gap:
            fy -= vp[VP["lateral_stop_N_per_m"]] * (rel - gap)
        elif rel < -gap:
            fy -= vp[VP["lateral_stop_N_per_m"]] * (rel + gap)
        add_point_force(F, i, CAR, xb, 0.0, hs - hc, 0.0, fy, 0.0)
        add_point_force(F, i, bogie, 0.0, 0.0, hs - hb, 0.0, -fy, 0.0)
        # anti-roll bar
        m_roll = -vp[VP["anti_roll_Nm_per_rad"]] * (X[i, CAR * BODY_DOF + DROLL] - X[i, bogie * BODY_DOF + DROLL])
        F[i, CAR * BODY_DOF + DROLL] = F[i, CAR * BODY_DOF + DROLL] + m_roll
        F[i, bogie * BODY_DOF + DROLL] = F[i, bogie * BODY_DOF + DROLL] - m_roll
    # each wheelset carries its weight and the primary preloads: -2P in total
    for w in range(4):
        F[i, (WHEELSET0 + w) * BODY_DOF + DZ] = F[i, (WHEELSET0 + w) * BODY_DOF + DZ] - (2.0 * vp[VP["wheel_load_N"]])


def body_masses(vp) -> list[list[float]]:
    """Mass or inertia for every (body, dof) from the packed parameters; 0 marks a frozen dof
    (wheelset pitch). Host-side."""
    car = [vp[VP["car_mass_kg"]], vp[VP["car_mass_kg"]], vp[VP["car_roll_inertia_kgm2"]],
           vp[VP["car_pitch_inertia_kgm2"]], vp[VP["car_yaw_inertia_kgm2"]]]
    bogie = [vp[VP["bogie_mass_kg"]], vp[VP["bogie_mass_kg"]], vp[VP["bogie_roll_inertia_kgm2"]],
             vp[VP["bogie_pitch_inertia_kgm2"]], vp[VP["bogie_yaw_inertia_kgm2"]]]
    ws = [vp[VP["wheelset_mass_kg"]], vp[VP["wheelset_mass_kg"]], vp[VP["wheelset_roll_inertia_kgm2"]],
          0.0, vp[VP["wheelset_yaw_inertia_kgm2"]]]
    return [car, bogie, bogie, ws, ws, ws, ws]
