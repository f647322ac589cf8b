"""Tangential contact in the batch kernel: linear creep with a relaxation length, valid down to standstill (Taichi functions).

Kalker's linear theory with Shen–Hedrick–Elkins saturation (docs/physics.md §7.2–§7.3,
:mod:`kernels.contact`) relates the creep force to the creepage xi = (slip velocity) / V. Made
explicit it is a damper f22 / V: undefined at V = 0, and, integrated explicitly at dt = 1e-4 s
against the light rail nodes, unstable below about 250 km/h (the lateral force flips sign every
step, saturated at +-mu N: measured under El Centro at 36, 120, 200 and, intermittently, 250 km/h).
The batch kernel therefore uses, at every speed, the single-contact-point transient law of tyre
and wheel-rail dynamics (docs/physics.md §7.5), whose steady state is Kalker's law:

* each contact patch carries an elastic tangential displacement u = (u_x, u_y) (the shift of the
  stuck material relative to the rail, contact frame e_X, t2), a state of the batch kernel;
* it grows with the slip velocity and relaxes as the rolling carries fresh, unstrained material
  into the patch over the relaxation length L:   du/dt = dv - (V / L) u
  (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed. 2012, ch. 7, the "single contact point"
  transient model, valid at standstill; for wheel-rail contact the same first-order lag of the
  creep force with a relaxation length of the order of the patch, Knothe & Gross-Thebing 1986);
* the linear force is the patch's stuck stiffness times u,  F_j = -k_j u_j,  with Kalker's
  simplified theory: a stuck patch shifted rigidly by u carries pi a b u / L_j, L_j = 8 a / (3 G C_jj)
  (Kalker 1982, the FASTSIM flexibilities), i.e. k_j = 3 pi G b C_jj / 8 = f_jj / L with the
  relaxation length L = 8 a / (3 pi) the same for both directions;
* Model 5's non-elliptic patches carry FASTSIM's linear law on their strips instead
  (:func:`kernels.creep_law.strip_law`): f_jj from the strips' half-lengths, spin couplings of an
  asymmetric patch (f13, f31), and L = sum a_j^2 ds / sum a_j ds, the same ratio of linear
  coefficient to rigid-shift stiffness (8 a / (3 pi) on an ellipse); each patch's law comes with
  its contact (:mod:`kernels.creep_law`, written by kernels.contact.write_contact);
* so in steady rolling (constant dv) u -> L dv / V and F -> -f_jj dv / V: exactly the patch's linear
  law (Kalker's on a Hertz patch), whatever V (at 300 km/h the lag L / V is 60 microseconds: the maxima of a 0.3 g El Centro
  run move by less than 0.1 %, near derailment more, docs/physics.md §7.5); at V = 0 the law is a
  spring that holds a body below the friction limit;
* the force is saturated by Shen–Hedrick–Elkins like Kalker's, and u is held at the full-slip
  displacement |k u| <= 3 mu N (where SHE reaches mu N): an elastic-plastic, Coulomb-capped spring
  (Cattaneo–Mindlin's full-slip displacement is the same 3 mu N over the initial stiffness, and
  SHE's cubic rises to mu N with zero slope as Mindlin's curve does; Johnson, *Contact Mechanics*,
  1985, §7.2). Sliding therefore takes exactly mu N, opposite the elastic shift.

Spin: the rolling spin terms (f13, f23, f33, and the moment M_z altogether) enter with the weight
min(V / spin_fade_speed, 1), so a standing wheelset's pivot rate carries no spin force. The static solve (kernels.contact), which has
no history, keeps the quasi-static law of §7.2–§7.3.

The update is semi-implicit: u at a step is advanced with that step's slip velocity (the exact
solution of the relaxation equation over dt for a constant dv), and the force uses the new u.
"""

import taichi as ti

from kernels import creep_law
from kernels.contact import she_factor
from kernels.contact_tables import C, CREEP_LAW_FIELDS, PF
from kernels.layout import TANGENTIAL_SLOTS, TS_HELD, TS_UX, TS_UY, TS_X_WHEEL, tangential_state

#: the elastic shift is held at the displacement where SHE saturates: |k u| <= SLIP_RATIO mu N
SLIP_RATIO = 3.0
#: relaxation steps V dt / L below which the update is the plain u + dv dt (no exp(-0) round-off)
SMALL_RELAXATION = 1e-12


@ti.func
def relax(u, dv, V, L, dt):
    """One step of du/dt = dv - (V / L) u for a constant slip velocity dv (exact solution)."""
    lam = V / L * dt
    u_new = u + dv * dt
    if lam > SMALL_RELAXATION:
        e = ti.exp(-lam)
        u_new = u * e + dv * (L / V) * (1.0 - e)
    return u_new


@ti.func
def cap_shift(ux, uy, kx, ky, cap):
    """Hold the elastic shift at the full-slip displacement: |(kx ux, ky uy)| <= cap."""
    f = ti.sqrt((kx * ux) ** 2 + (ky * uy) ** 2)
    s = 1.0
    if f > cap:
        s = cap / f
    return ux * s, uy * s


@ti.func
def transient_patch(ux, uy, dvx, dvy, xi_sp, V, N, mu, law, v_spin, dt):
    """The tangential law of one patch (module docstring).

    ux, uy: elastic shift (m) before the step; dvx, dvy: slip velocity of the wheel over the rail
    (m/s, contact frame e_X, t2); xi_sp: Kalker's spin creepage (1/m, :func:`kernels.contact
    .creepages`); V: rolling speed; N: normal force; mu: friction coefficient; law: the patch's
    linear creep law (:mod:`kernels.creep_law`: Kalker's coefficients on a Hertz patch, FASTSIM's
    on Model 5's strips) with its relaxation length L; v_spin: the speed below which the spin
    terms fade out; dt: time step.
    Returns the new shift (ux, uy) and the saturated forces (fx, fy, mz) on the wheel."""
    fx = 0.0
    fy = 0.0
    mz = 0.0
    ux_new = 0.0
    uy_new = 0.0
    L = law[creep_law.RELAXATION]
    if N > 0.0 and L > 0.0:
        f11 = law[creep_law.F11]
        kx = f11 / L
        ky = law[creep_law.F22] / L
        ux_new = relax(ux, dvx, V, L, dt)
        uy_new = relax(uy, dvy, V, L, dt)
        ux_new, uy_new = cap_shift(ux_new, uy_new, kx, ky, SLIP_RATIO * mu * N)
        r = ti.min(V / v_spin, 1.0)
        # the spring force of the stuck patch, with the rolling spin terms (in steady rolling
        # u / L = xi: the law's F_x = -f11 xi_x + f13 xi_sp, F_y = -f22 xi_y - f23 xi_sp,
        # M_z = f31 xi_x + f32 xi_y - f33 xi_sp; Kalker's on a Hertz patch, f13 = f31 = 0, f32 = f23)
        fx = -kx * ux_new + r * law[creep_law.F13] * xi_sp
        fy = -ky * uy_new - r * law[creep_law.F23] * xi_sp
        mz = r * (law[creep_law.F32] * uy_new / L + law[creep_law.F31] * ux_new / L - law[creep_law.F33] * xi_sp)
        eps = she_factor(ti.sqrt(fx * fx + fy * fy), mu * N)
        fx *= eps
        fy *= eps
        mz *= eps
    return ux_new, uy_new, fx, fy, mz


# ------------------------------------------------------------------------------ the patches of one wheel
#: a patch keeps its elastic shift from the last step only if it lies within this distance on the
#: wheel profile of where a patch was (m); farther (a contact jump, a new zone) it starts unstrained
MATCH_DISTANCE = 1.0e-3

tangential_col = ti.func(tangential_state)


@ti.func
def matched_shift(case_state_f: ti.template(), i, k, side, xw):
    """The elastic shift of the last step's patch of this wheel nearest to xw on the wheel profile
    (zero when none lies within MATCH_DISTANCE)."""
    ux = 0.0
    uy = 0.0
    best = MATCH_DISTANCE
    for j in ti.static(range(TANGENTIAL_SLOTS)):
        if case_state_f[i, tangential_col(k, side, j, TS_HELD)] > 0.5:
            d = ti.abs(case_state_f[i, tangential_col(k, side, j, TS_X_WHEEL)] - xw)
            if d < best:
                best = d
                ux = case_state_f[i, tangential_col(k, side, j, TS_UX)]
                uy = case_state_f[i, tangential_col(k, side, j, TS_UY)]
    return ux, uy


@ti.func
def wheel_tangential(tf: ti.template(), cout: ti.template(), case_state_f: ti.template(),
                     i, ic, k, side, nc, V, dt):
    """Replace the quasi-static creep forces of the nc patches of wheel ``side`` of wheelset k
    (case i, contact row ic; written by kernels.contact.write_contact) by the transient law, and
    keep each patch's elastic shift in case_state_f for the next step."""
    sigma = 1.0 - 2.0 * side
    Vc = ti.max(V, tf[PF["speed_min"]])
    mu = tf[PF["friction"]]
    new_ux = ti.Vector([0.0] * TANGENTIAL_SLOTS)
    new_uy = ti.Vector([0.0] * TANGENTIAL_SLOTS)
    new_x = ti.Vector([0.0] * TANGENTIAL_SLOTS)
    for s in ti.static(range(TANGENTIAL_SLOTS)):
        if s < nc:
            N = cout[ic, side, s, C["normal_force"]]
            law = ti.Vector([cout[ic, side, s, C[CREEP_LAW_FIELDS[q]]] for q in ti.static(range(creep_law.N_LAW))])
            xi_x = cout[ic, side, s, C["creep_x"]]
            xi_y = cout[ic, side, s, C["creep_y"]]
            xi_sp = cout[ic, side, s, C["creep_spin"]]
            xw = cout[ic, side, s, C["x_wheel"]]
            ux, uy = matched_shift(case_state_f, i, k, side, xw)
            ux, uy, fx, fy, mz = transient_patch(ux, uy, xi_x * Vc, xi_y * Vc, xi_sp, V, N, mu, law,
                                                 tf[PF["spin_fade_speed"]], dt)
            th = cout[ic, side, s, C["contact_angle"]]
            ncY = -sigma * ti.sin(th)
            ncZ = ti.cos(th)
            cout[ic, side, s, C["fx"]] = fx
            cout[ic, side, s, C["fy"]] = fy
            cout[ic, side, s, C["mz"]] = mz
            cout[ic, side, s, C["force_x"]] = fx
            cout[ic, side, s, C["force_y"]] = N * ncY + fy * ncZ
            cout[ic, side, s, C["force_z"]] = N * ncZ - fy * ncY
            new_ux[s] = ux
            new_uy[s] = uy
            new_x[s] = xw
    for s in ti.static(range(TANGENTIAL_SLOTS)):
        held = 0.0
        if s < nc:
            held = 1.0
        case_state_f[i, tangential_col(k, side, s, TS_UX)] = new_ux[s]
        case_state_f[i, tangential_col(k, side, s, TS_UY)] = new_uy[s]
        case_state_f[i, tangential_col(k, side, s, TS_X_WHEEL)] = new_x[s]
        case_state_f[i, tangential_col(k, side, s, TS_HELD)] = held
