"""The batch simulator: every case of a batch advances in one Taichi kernel (seed §3, Eqs. 12–20).

Parallel over cases, serial in time; the kernel is launched per chunk of steps so the host can
show progress and checkpoint between chunks. One step of one case reads as named stages
(:func:`evaluate`):

    ground motion -> wheelset contact (4 wheelsets x 2 wheels, kernels.contact; rail loads,
    per-wheel peaks and history) -> suspension and inertia (kernels.vehicle) -> track
    (kernels.track) -> clamped window ends -> flags -> Zhai update (kernels.integrator) ->
    window shift

Per-case arrays (columns in :mod:`kernels.layout`): read-only inputs ``case_in_i`` /
``case_in_f`` (:data:`~kernels.layout.CASE_INPUT_INT`, :data:`~kernels.layout.CASE_INPUT_FLOAT`:
contact model, lateral and optional vertical record (offset, length, dt, scale into the packed
record array), speed, duration, static wheelset poses, irregularity grid), the evolving state
``case_state_i`` / ``case_state_f`` (status, step, window head; car and window position) and the
outputs ``case_out`` (stop time, largest contact count) next to ``peaks`` and ``hist``. A case that
derails (wheel lift over the flange height, or the wheelset off the rail head laterally) or
diverges (a non-finite or absurd state) stops where it is, keeps its maxima and never touches
other cases. The criteria come from the caller (fragility/data/simulation_criteria.json).

Threads: Taichi 1.7.4's CPU backend hands a parallel range-for to at most one thread per 512
iterations (measured here: 64-512 iterations of long serial bodies ran on one thread whatever
``ti.loop_config`` said, 1024 on two). The case loop is therefore padded to 512 iterations per
thread: iteration j runs case j // pad when j % pad == 0 and is empty otherwise, so each case
becomes its own task and the thread pool spreads them over all threads. The arithmetic of a case
does not depend on the padding, the batch composition or the order: results are batch-invariant.
"""

import numpy as np
import taichi as ti

from kernels import runtime
from kernels.contact import accumulate_totals, wheel_contacts
from kernels.contact_tables import C, MAX_CONTACTS, N_CONTACT_FIELDS, N_TOTAL, N_WARM
from kernels.integrator import zhai_update
from kernels.layout import (BODY_DOF, CASE_INPUT_FLOAT, CASE_INPUT_INT, CASE_OUTPUT, CASE_STATE_FLOAT,
                            CASE_STATE_INT, CII, CIF, CO, CRITERIA, CSF, CSI, DROLL, DY, DYAW, DZ, FF_BASE, FF_END,
                            FF_GROUP_DOF, FF_SLAB, FREE_FIELD, HIST_CHANNELS, HP_RAIL_DGAMMA, HP_RAIL_DY, HP_RAIL_DZ,
                            HP_ROLL, HP_Y, HP_YAW, HP_Z, HW_FY, HW_FZ, HW_LIFT, HW_N_CONTACTS, HZ_DELTA, HZ_FN, HZ_K,
                            H_POSE, H_TIME, H_YWS, LAYER_NODE_DOF, N_BODIES, N_HIST, N_PEAKS, N_WHEEL_PEAKS,
                            N_WHEELSETS, N_ZONE_CHANNELS, PK_DPP, PK_FY, PK_FZ, PK_LIFT, PK_QP, PK_SUMQ,
                            RAIL_NODE_DOF, SIM_SLOTS, SKIP_CONTACT, SKIP_SUSPENSION, SKIP_TRACK, SP, STATUS_DERAILED,
                            STATUS_DIVERGED, STATUS_DONE, STATUS_RUNNING, TANGENTIAL_SLOTS, TP, VP, WHEEL_PEAKS,
                            WHEELSET0,
                            base_offset, free_field_rail_offset, hist_rail_pose, hist_wheel, hist_zone, n_dof,
                            rail_offset, slab_offset, sum_q_peak, wheel_peak, wheel_peak_columns)
from kernels.tangential import wheel_tangential
from kernels.track import add_rail_load, base_dof, node_of_slot, rail_dof, rail_motion, slab_dof, track_forces
from kernels.vehicle import suspension_forces

#: the wheel-lift measure of kernels.contact.wheel_contacts below this (m) means that no wheel
#: sample lay over the rail (its starting value, -1e30, was never raised)
NO_SAMPLE_OVER_RAIL = -1.0e29

assert TANGENTIAL_SLOTS == MAX_CONTACTS, "kernels.layout keeps a tangential state per contact slot"

# what the host side reads from this module (kernels.layout is their one home)
__all__ = ["run_batch", "window_nodes", "inverse_masses", "HIST_CHANNELS", "N_HIST", "N_PEAKS", "N_WHEEL_PEAKS",
           "PK_SUMQ", "WHEEL_PEAKS", "SIM_SLOTS", "CRITERIA", "SKIP_CONTACT", "SKIP_SUSPENSION", "SKIP_TRACK",
           "STATUS_RUNNING", "STATUS_DONE", "STATUS_DERAILED", "STATUS_DIVERGED", "CASE_INPUT_INT",
           "CASE_INPUT_FLOAT", "CASE_STATE_INT", "CASE_STATE_FLOAT", "CASE_OUTPUT"]

#: the peak and history offsets of kernels.layout, the very same functions compiled for the kernels
wheel_peak_col = ti.func(wheel_peak)
sum_q_peak_col = ti.func(sum_q_peak)
hist_wheel_col = ti.func(hist_wheel)
hist_zone_col = ti.func(hist_zone)
hist_rail_pose_col = ti.func(hist_rail_pose)


@ti.func
def record_value(rec: ti.template(), offset, npts, dt, scale, t):
    """Scaled ground acceleration at time t, linear between samples, zero outside the record."""
    a = 0.0
    if offset >= 0 and npts > 1:
        u = t / dt
        k = ti.cast(ti.floor(u), ti.i32)
        if k >= 0 and k < npts - 1:
            w = u - k
            a = scale * (rec[offset + k] * (1.0 - w) + rec[offset + k + 1] * w)
    return a


@ti.func
def irregularity(irr: ti.template(), i, c, step, x, fade):
    """Rail irregularity channel c (0 vert L, 1 vert R, 2 lat L, 3 lat R) at track position x."""
    n = irr.shape[2]
    u = ti.max(x / step, 0.0)
    k = ti.min(ti.cast(ti.floor(u), ti.i32), n - 2)
    w = ti.min(u - k, 1.0)
    return fade * (irr[i, c, k] * (1.0 - w) + irr[i, c, k + 1] * w)


# ------------------------------------------------------------------------------ stages of one step
@ti.func
def ground_motion(rec: ti.template(), case_in_i: ti.template(), case_in_f: ti.template(), i, t):
    """Lateral and vertical ground acceleration of case i at time t (m/s²; 0 without a record)."""
    ag = record_value(rec, case_in_i[i, CII["rec_offset"]], case_in_i[i, CII["rec_npts"]],
                      case_in_f[i, CIF["rec_dt_s"]], case_in_f[i, CIF["rec_scale"]], t)
    agz = record_value(rec, case_in_i[i, CII["vrec_offset"]], case_in_i[i, CII["vrec_npts"]],
                       case_in_f[i, CIF["vrec_dt_s"]], case_in_f[i, CIF["vrec_scale"]], t)
    return ag, agz


@ti.func
def history_row(sim: ti.template(), case_in_i: ti.template(), case_state_i: ti.template(), hist: ti.template(),
                i, t):
    """Whether this step of case i is recorded (every hist_decimation-th step of a recorded case)
    and its row; the row's time is written here."""
    hslot = case_in_i[i, CII["hist_slot"]]
    record = 0
    row = 0
    dec = ti.cast(sim[SP["hist_decimation"]], ti.i32)
    if hslot >= 0 and case_state_i[i, CSI["step"]] % dec == 0:
        row = case_state_i[i, CSI["step"]] // dec
        if row < hist.shape[1]:
            record = 1
            hist[hslot, row, H_TIME] = t
    return record, row


@ti.func
def irregularity_fade(case_in_f: ti.template(), case_state_f: ti.template(), i):
    """Irregularities fade in linearly over the first irr_ramp_m metres travelled."""
    ramp = case_in_f[i, CIF["irr_ramp_m"]]
    travelled = case_state_f[i, CSF["x_car_m"]] - case_in_f[i, CIF["x_car0_m"]]
    fade = 1.0
    if ramp > 0.0:
        fade = ti.min(ti.max(travelled / ramp, 0.0), 1.0)
    return fade


@ti.func
def rail_loads(tp: ti.template(), F: ti.template(), cout: ti.template(), i, ic, side, nc, head, x_rear, xk):
    """The loads on rail ``side`` under wheelset ic: minus the patch forces, at the patch, with
    the torsional moment about the rail's shear centre (seed Eq. 19)."""
    sig = 1.0 - 2.0 * side
    h_sc = tp[TP["rail_shear_centre_below_top_m"]]
    y_crown = tp[TP["rail_crown_y_m"]]
    for slot in range(nc):
        fy = -cout[ic, side, slot, C["force_y"]]
        fz = -cout[ic, side, slot, C["force_z"]]
        py = cout[ic, side, slot, C["pos_y"]]
        pz = cout[ic, side, slot, C["pos_z"]]
        mx = (py - sig * y_crown) * fz - (pz + h_sc) * fy
        add_rail_load(tp, F, i, side, head, x_rear, xk, fy, fz, mx)


@ti.func
def wheel_peaks(sim: ti.template(), peaks: ti.template(), case_out: ti.template(), i, wi, Q, P, p_static, lift,
                nc):
    """Running maxima of wheel wi: Q/P (only while P exceeds qp_min_vertical_load_N), dP/P,
    |Q|, P, lift; and the largest number of contacts of the case."""
    if P > sim[SP["qp_min_vertical_load_N"]]:
        peaks[i, wheel_peak_col(wi, PK_QP)] = ti.max(peaks[i, wheel_peak_col(wi, PK_QP)], ti.abs(Q) / P)
    peaks[i, wheel_peak_col(wi, PK_DPP)] = ti.max(peaks[i, wheel_peak_col(wi, PK_DPP)], (p_static - P) / p_static)
    peaks[i, wheel_peak_col(wi, PK_FY)] = ti.max(peaks[i, wheel_peak_col(wi, PK_FY)], ti.abs(Q))
    peaks[i, wheel_peak_col(wi, PK_FZ)] = ti.max(peaks[i, wheel_peak_col(wi, PK_FZ)], P)
    peaks[i, wheel_peak_col(wi, PK_LIFT)] = ti.max(peaks[i, wheel_peak_col(wi, PK_LIFT)], lift)
    case_out[i, CO["max_contacts"]] = ti.max(case_out[i, CO["max_contacts"]], nc)


@ti.func
def wheel_history(hist: ti.template(), cout: ti.template(), hslot, row, ic, side, wi, Q, P, lift, nc):
    """History channels of wheel wi: Q, P, lift, contact count, and per contact zone the patch
    with the largest normal force (its compression, stiffness and force)."""
    hist[hslot, row, hist_wheel_col(wi, HW_FY)] = Q
    hist[hslot, row, hist_wheel_col(wi, HW_FZ)] = P
    hist[hslot, row, hist_wheel_col(wi, HW_LIFT)] = lift
    hist[hslot, row, hist_wheel_col(wi, HW_N_CONTACTS)] = nc
    for zf in range(N_ZONE_CHANNELS):
        hist[hslot, row, hist_zone_col(wi, 0, 0) + zf] = 0.0
    for slot in range(nc):
        z = ti.cast(cout[ic, side, slot, C["zone"]], ti.i32)
        fn = cout[ic, side, slot, C["normal_force"]]
        if fn >= hist[hslot, row, hist_zone_col(wi, z, HZ_FN)]:
            hist[hslot, row, hist_zone_col(wi, z, HZ_DELTA)] = cout[ic, side, slot, C["delta"]]
            hist[hslot, row, hist_zone_col(wi, z, HZ_K)] = cout[ic, side, slot, C["k"]]
            hist[hslot, row, hist_zone_col(wi, z, HZ_FN)] = fn


@ti.func
def wheelset_contact(tf: ti.template(), tin: ti.template(), vp: ti.template(), tp: ti.template(),
                     sim: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(),
                     case_in_i: ti.template(), case_in_f: ti.template(), case_state_i: ti.template(),
                     case_state_f: ti.template(), case_out: ti.template(), irr: ti.template(),
                     cout: ti.template(), ctot: ti.template(), warm: ti.template(), peaks: ti.template(),
                     hist: ti.template(), i, k, fade, record, row):
    """Wheelset k (0 leading) of case i: both wheels' contacts on the moving rails (kernels.contact),
    their loads on the rails, the contact forces on the wheelset, peaks and history.

    Returns the largest wheel lift (m) and the wheelset's lateral displacement relative to its
    rails (m), for the derailment flags."""
    head = case_state_i[i, CSI["head"]]
    x_car = case_state_f[i, CSF["x_car_m"]]
    x_rear = case_state_f[i, CSF["x_rear_m"]]
    lc = vp[VP["bogie_half_distance_m"]]
    lt = vp[VP["wheelbase_half_m"]]
    h_sc = tp[TP["rail_shear_centre_below_top_m"]]
    irr_step = case_in_f[i, CIF["irr_step_m"]]
    hslot = case_in_i[i, CII["hist_slot"]]
    ws = (WHEELSET0 + k) * BODY_DOF
    xk = x_car + lc * (1.0 - 2.0 * (k // 2)) + lt * (1.0 - 2.0 * (k % 2))
    Yw = X[i, ws + DY]
    Zw = case_in_f[i, CIF["ws0_z0_m"] + 2 * k] + X[i, ws + DZ]
    roll = case_in_f[i, CIF["ws0_roll0_rad"] + 2 * k] + X[i, ws + DROLL]
    yaw = X[i, ws + DYAW]
    ic = i * N_WHEELSETS + k
    for q in ti.static(range(N_TOTAL)):
        for r in ti.static(range(3)):
            ctot[ic, r, q] = 0.0
    rail_lat_mean = 0.0
    max_lift = 0.0
    for side in range(2):
        sig = 1.0 - 2.0 * side
        # the rail under the wheel: window + free field + irregularity (lateral at the gauge, i.e.
        # the shear-centre motion corrected for the rail's roll)
        w_r, v_r, phi_r, dw_r, dv_r, dphi_r = rail_motion(tp, X, V, i, side, head, x_rear, xk)
        dY = irregularity(irr, i, 2 + side, irr_step, xk, fade) + v_r - h_sc * phi_r
        dZ = irregularity(irr, i, side, irr_step, xk, fade) + w_r
        rail_lat_mean += 0.5 * dY
        if record == 1 and k == 0:
            hist[hslot, row, hist_rail_pose_col(side, HP_RAIL_DY)] = dY
            hist[hslot, row, hist_rail_pose_col(side, HP_RAIL_DZ)] = dZ
            hist[hslot, row, hist_rail_pose_col(side, HP_RAIL_DGAMMA)] = sig * phi_r
        nc, lam_max, is_warm, n_scanned = wheel_contacts(
            tf, tin, cout, warm, ic, side, case_in_i[i, CII["model"]], Yw, Zw, roll, yaw, V[i, ws + DY],
            V[i, ws + DZ], V[i, ws + DROLL], V[i, ws + DYAW], case_in_f[i, CIF["speed_mps"]], dY, dZ, sig * phi_r,
            dv_r - h_sc * dphi_r, dw_r, 0)
        case_out[i, CO["contact_searches"]] = case_out[i, CO["contact_searches"]] + 1.0
        case_out[i, CO["warm_searches"]] = case_out[i, CO["warm_searches"]] + is_warm
        case_out[i, CO["samples_scanned"]] = case_out[i, CO["samples_scanned"]] + n_scanned
        # the tangential law with its relaxation length (Kalker's in steady rolling, valid at standstill)
        wheel_tangential(tf, cout, case_state_f, i, ic, k, side, nc, case_in_f[i, CIF["speed_mps"]],
                         sim[SP["dt_s"]])
        accumulate_totals(cout, ctot, ic, side, nc, Yw, Zw, vp[VP["nominal_radius_m"]])
        rail_loads(tp, F, cout, i, ic, side, nc, head, x_rear, xk)
        wi = 2 * k + side
        Q = ctot[ic, side, 1]
        P = ctot[ic, side, 2]
        lift = 0.0
        if nc == 0:
            lift = ti.max(-lam_max, 0.0)     # the smallest vertical gap of a wheel off its rail
            if lam_max < NO_SAMPLE_OVER_RAIL:
                # no wheel sample lies over the rail head: the wheel stands beside its rail, its
                # flange past it, which counts as a lift to the flange height (the derailment limit)
                lift = sim[SP["flange_height_m"]]
        wheel_peaks(sim, peaks, case_out, i, wi, Q, P, vp[VP["wheel_load_N"]], lift, nc)
        max_lift = ti.max(max_lift, lift)
        if record == 1:
            wheel_history(hist, cout, hslot, row, ic, side, wi, Q, P, lift, nc)
    # the contact forces on the wheelset (seed Eq. 15): lateral, vertical, roll and yaw
    F[i, ws + DY] = F[i, ws + DY] + ctot[ic, 2, 1]
    F[i, ws + DZ] = F[i, ws + DZ] + ctot[ic, 2, 2]
    F[i, ws + DROLL] = F[i, ws + DROLL] + ctot[ic, 2, 3]
    F[i, ws + DYAW] = F[i, ws + DYAW] + ctot[ic, 2, 5]
    peaks[i, sum_q_peak_col(k)] = ti.max(peaks[i, sum_q_peak_col(k)], ti.abs(ctot[ic, 2, 1]))
    if record == 1:
        hist[hslot, row, H_YWS + k] = Yw - rail_lat_mean
        if k == 0:
            hist[hslot, row, H_POSE + HP_Y] = Yw
            hist[hslot, row, H_POSE + HP_Z] = Zw
            hist[hslot, row, H_POSE + HP_ROLL] = roll
            hist[hslot, row, H_POSE + HP_YAW] = yaw
    return max_lift, ti.abs(Yw - rail_lat_mean)


@ti.func
def suspension_and_inertia(vp: ti.template(), inv_mass: ti.template(), X: ti.template(), V: ti.template(),
                           F: ti.template(), i, ag, agz, skip):
    """Suspension forces (kernels.vehicle) and the ground-motion inertia -m a_g of the car's bodies
    (relative formulation: the DOFs are measured from the moving ground)."""
    if (skip & SKIP_SUSPENSION) == 0:
        suspension_forces(vp, X, V, F, i)
    for b in range(N_BODIES):
        m = 0.0
        if inv_mass[b * BODY_DOF + DY] > 0.0:
            m = 1.0 / inv_mass[b * BODY_DOF + DY]
        F[i, b * BODY_DOF + DY] = F[i, b * BODY_DOF + DY] - (m * ag)
        F[i, b * BODY_DOF + DZ] = F[i, b * BODY_DOF + DZ] - (m * agz)


@ti.func
def track_and_inertia(tp: ti.template(), inv_mass: ti.template(), X: ti.template(), V: ti.template(),
                      F: ti.template(), i, head, ag, agz, skip):
    """Track internal forces (kernels.track); the ground motion drives the free-field
    cross-section only (the window carries the vehicle-induced response)."""
    if (skip & SKIP_TRACK) == 0:
        track_forces(tp, X, V, F, i, head)
    for q in range(4):
        base = FREE_FIELD + FF_GROUP_DOF * q       # rail L, rail R, slab, base groups: (v, w, phi)
        m = 1.0 / inv_mass[base]
        F[i, base + 0] = F[i, base + 0] - (m * ag)
        F[i, base + 1] = F[i, base + 1] - (m * agz)


@ti.func
def clamp_window_ends(F: ti.template(), i, head, n):
    """The two clamped window ends (logical slots 0 and n - 1) are held at rest: their forces are
    zeroed (the accelerations F * inv_mass are formed in the Zhai update)."""
    for e in range(2):
        p = head
        if e == 1:
            p = head + n - 1
            if p >= n:
                p -= n
        for side in range(2):
            o = rail_dof(n, side, p)
            for q in ti.static(range(RAIL_NODE_DOF)):
                F[i, o + q] = 0.0
        for q in ti.static(range(LAYER_NODE_DOF)):
            F[i, slab_dof(n, p) + q] = 0.0
            F[i, base_dof(n, p) + q] = 0.0


@ti.func
def flags(sim: ti.template(), X: ti.template(), case_state_i: ti.template(), case_out: ti.template(), i, t,
          max_lift, max_lat):
    """Derailed: a wheel lifted over the flange height, or a wheelset displaced laterally off the
    rail head; diverged: a vehicle DOF non-finite or beyond diverge_limit. Either stops the case."""
    if max_lift > sim[SP["flange_height_m"]] or max_lat > sim[SP["derail_lateral_m"]]:
        case_state_i[i, CSI["status"]] = STATUS_DERAILED
        case_out[i, CO["t_stop_s"]] = t
    finite = 1
    for b in range(N_BODIES):
        for q in range(BODY_DOF):
            x = X[i, b * BODY_DOF + q]
            if not (ti.abs(x) < sim[SP["diverge_limit"]]):   # also catches NaN
                finite = 0
    if finite == 0:
        case_state_i[i, CSI["status"]] = STATUS_DIVERGED
        case_out[i, CO["t_stop_s"]] = t


@ti.func
def evaluate(tf: ti.template(), tin: ti.template(), vp: ti.template(), tp: ti.template(), sim: ti.template(),
             inv_mass: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(),
             case_in_i: ti.template(), case_in_f: ti.template(), case_state_i: ti.template(),
             case_state_f: ti.template(), case_out: ti.template(), rec: ti.template(), irr: ti.template(),
             cout: ti.template(), ctot: ti.template(), warm: ti.template(), peaks: ti.template(),
             hist: ti.template(), i, t):
    """Forces on case i at time t into F (zero on entry; the Zhai update consumes and clears it);
    peaks, history and flags updated. The stages, in order:
    ground motion -> wheelset contact -> suspension and inertia -> track -> clamps -> flags."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    head = case_state_i[i, CSI["head"]]
    skip = ti.cast(sim[SP["profile_skip"]], ti.i32)
    ag, agz = ground_motion(rec, case_in_i, case_in_f, i, t)
    record, row = history_row(sim, case_in_i, case_state_i, hist, i, t)
    fade = irregularity_fade(case_in_f, case_state_f, i)
    max_lift = 0.0
    max_lat = 0.0
    for k in range(N_WHEELSETS * (1 - (skip & SKIP_CONTACT))):
        lift_k, lat_k = wheelset_contact(tf, tin, vp, tp, sim, X, V, F, case_in_i, case_in_f, case_state_i,
                                         case_state_f, case_out, irr, cout, ctot, warm, peaks, hist, i, k,
                                         fade, record, row)
        max_lift = ti.max(max_lift, lift_k)
        max_lat = ti.max(max_lat, lat_k)
    suspension_and_inertia(vp, inv_mass, X, V, F, i, ag, agz, skip)
    track_and_inertia(tp, inv_mass, X, V, F, i, head, ag, agz, skip)
    clamp_window_ends(F, i, head, n)
    flags(sim, X, case_state_i, case_out, i, t, max_lift, max_lat)


@ti.func
def shift_window(vp: ti.template(), tp: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(),
                 Ap: ti.template(), case_state_i: ti.template(), case_state_f: ti.template(), i):
    """Move the window one node forward once the last wheelset is more than window_behind + one bay
    ahead of the rear node: the rear node re-enters in front at rest, the next one becomes the
    clamped rear end (zeroed)."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    s = tp[TP["fastener_spacing_m"]]
    rear_wheel = case_state_f[i, CSF["x_car_m"]] - vp[VP["bogie_half_distance_m"]] - vp[VP["wheelbase_half_m"]]
    if rear_wheel - case_state_f[i, CSF["x_rear_m"]] > tp[TP["window_behind_m"]] + s:
        head = case_state_i[i, CSI["head"]]
        for q in ti.static(range(2)):
            p = node_of_slot(head, q, n)     # q = 0: the dropped rear node (re-enters in front), q = 1: new clamped end
            for side in range(2):
                o = rail_dof(n, side, p)
                for d in range(RAIL_NODE_DOF):
                    X[i, o + d] = 0.0
                    V[i, o + d] = 0.0
                    F[i, o + d] = 0.0
                    Ap[i, o + d] = 0.0
            for L in ti.static(range(2)):
                o = slab_dof(n, p)
                if ti.static(L == 1):
                    o = base_dof(n, p)
                for d in range(LAYER_NODE_DOF):
                    X[i, o + d] = 0.0
                    V[i, o + d] = 0.0
                    F[i, o + d] = 0.0
                    Ap[i, o + d] = 0.0
        case_state_i[i, CSI["head"]] = (head + 1) % n
        case_state_f[i, CSF["x_rear_m"]] = case_state_f[i, CSF["x_rear_m"]] + s


@ti.kernel
def _advance(tf: ti.types.ndarray(dtype=ti.f64, ndim=1), tin: ti.types.ndarray(dtype=ti.i32, ndim=1),
             vp: ti.types.ndarray(dtype=ti.f64, ndim=1), tp: ti.types.ndarray(dtype=ti.f64, ndim=1),
             sim: ti.types.ndarray(dtype=ti.f64, ndim=1), inv_mass: ti.types.ndarray(dtype=ti.f64, ndim=1),
             X: ti.types.ndarray(dtype=ti.f64, ndim=2), V: ti.types.ndarray(dtype=ti.f64, ndim=2),
             Ap: ti.types.ndarray(dtype=ti.f64, ndim=2), F: ti.types.ndarray(dtype=ti.f64, ndim=2),
             case_in_i: ti.types.ndarray(dtype=ti.i32, ndim=2), case_in_f: ti.types.ndarray(dtype=ti.f64, ndim=2),
             case_state_i: ti.types.ndarray(dtype=ti.i32, ndim=2),
             case_state_f: ti.types.ndarray(dtype=ti.f64, ndim=2),
             case_out: ti.types.ndarray(dtype=ti.f64, ndim=2),
             rec: ti.types.ndarray(dtype=ti.f64, ndim=1), irr: ti.types.ndarray(dtype=ti.f64, ndim=3),
             cout: ti.types.ndarray(dtype=ti.f64, ndim=4), ctot: ti.types.ndarray(dtype=ti.f64, ndim=3),
             warm: ti.types.ndarray(dtype=ti.f64, ndim=3),
             peaks: ti.types.ndarray(dtype=ti.f64, ndim=2), hist: ti.types.ndarray(dtype=ti.f64, ndim=3),
             n_steps: ti.i32, dt: ti.f64):
    n_cases = X.shape[0]
    pad = ti.cast(sim[SP["lane_pad"]], ti.i32)
    n_dof = X.shape[1]
    for j in range(n_cases * pad):
        if j % pad == 0:
            i = j // pad
            # a case that has not started first evaluates its forces at t = 0 (pass s = 0, no step).
            # evaluate() has one call site: the kernel's front end (Taichi's Python AST pass, run on
            # every start, cache or not) then builds the large contact code once, not twice
            init = 0
            if case_state_i[i, CSI["step"]] == 0 and case_state_i[i, CSI["status"]] == STATUS_RUNNING:
                init = 1
            for s in range(n_steps + init):
                if case_state_i[i, CSI["status"]] == STATUS_RUNNING:
                    t = 0.0
                    if s >= init:
                        step = case_state_i[i, CSI["step"]]
                        first = step == 0
                        for d in range(n_dof):
                            zhai_update(X, V, Ap, i, d, F[i, d] * inv_mass[d], dt, first)
                            F[i, d] = 0.0
                        step += 1
                        case_state_i[i, CSI["step"]] = step
                        t = step * dt
                        case_state_f[i, CSF["x_car_m"]] = (case_state_f[i, CSF["x_car_m"]]
                                                           + case_in_f[i, CIF["speed_mps"]] * dt)
                    evaluate(tf, tin, vp, tp, sim, inv_mass, X, V, F, case_in_i, case_in_f, case_state_i,
                             case_state_f, case_out, rec, irr, cout, ctot, warm, peaks, hist, i, t)
                    if s >= init:
                        shift_window(vp, tp, X, V, F, Ap, case_state_i, case_state_f, i)
                        if (case_state_i[i, CSI["status"]] == STATUS_RUNNING
                                and t >= case_in_f[i, CIF["duration_s"]] - 0.5 * dt):
                            case_state_i[i, CSI["status"]] = STATUS_DONE
                            case_out[i, CO["t_stop_s"]] = t


# ---------------------------------------------------------------------------------------------
# host boundary
# ---------------------------------------------------------------------------------------------

def window_nodes(vp: np.ndarray, tp: np.ndarray) -> int:
    """Number of track nodes in the moving window: the car's wheel span plus both margins."""
    span = 2.0 * (vp[VP["bogie_half_distance_m"]] + vp[VP["wheelbase_half_m"]])
    length = span + tp[TP["window_behind_m"]] + tp[TP["window_ahead_m"]]
    return int(np.ceil(length / tp[TP["fastener_spacing_m"]])) + 3


def inverse_masses(vp: np.ndarray, tp: np.ndarray) -> np.ndarray:
    """1/mass for every DOF of the state vector (0: frozen)."""
    from kernels.vehicle import body_masses

    n = int(tp[TP["n_nodes"]])
    inv = np.zeros(n_dof(n))
    for b, masses in enumerate(body_masses(vp)):
        for q, m in enumerate(masses):
            inv[b * BODY_DOF + q] = 1.0 / m if m > 0 else 0.0
    s = tp[TP["fastener_spacing_m"]]
    m_rail = tp[TP["rail_mass_kg_per_m"]] * s
    j_rail = tp[TP["rail_density_kg_per_m3"]] * (tp[TP["rail_I_vertical_m4"]] + tp[TP["rail_I_lateral_m4"]]) * s
    rot = tp[TP["rail_mass_kg_per_m"]] * s**3 / tp[TP["rail_rotary_inertia_factor"]]
    rail_node = np.array([1 / m_rail, 1 / rot, 1 / m_rail, 1 / rot, 1 / j_rail])
    layer = {"slab": np.array([1 / tp[TP["slab_mass_kg_per_node"]], 1 / tp[TP["slab_mass_kg_per_node"]],
                               1 / tp[TP["slab_roll_inertia_kgm2_per_node"]]]),
             "base": np.array([1 / tp[TP["base_mass_kg_per_node"]], 1 / tp[TP["base_mass_kg_per_node"]],
                               1 / tp[TP["base_roll_inertia_kgm2_per_node"]]])}
    ff = FREE_FIELD
    for side in range(2):
        o = free_field_rail_offset(side)
        inv[o: o + FF_GROUP_DOF] = [1 / m_rail, 1 / m_rail, 1 / j_rail]     # v, w, phi
    inv[ff + FF_SLAB: ff + FF_SLAB + FF_GROUP_DOF] = layer["slab"]
    inv[ff + FF_BASE: ff + FF_BASE + FF_GROUP_DOF] = layer["base"]
    for p in range(n):
        for side in range(2):
            o = rail_offset(n, side, p)
            inv[o:o + RAIL_NODE_DOF] = rail_node            # w, w', v, v', phi
        inv[slab_offset(n, p):slab_offset(n, p) + LAYER_NODE_DOF] = layer["slab"]   # v, w, phi
        inv[base_offset(n, p):base_offset(n, p) + LAYER_NODE_DOF] = layer["base"]
    return inv


def _pack_records(records: list):
    """Records end to end in one array: (packed, offsets, lengths, dts)."""
    offsets, lengths, dts, packed = [], [], [], []
    pos = 0
    for acc, rdt in records:
        acc = np.asarray(acc, float)
        offsets.append(pos)
        lengths.append(acc.size)
        dts.append(float(rdt))
        packed.append(acc)
        pos += acc.size
    rec = np.concatenate(packed) if packed else np.zeros(2)
    return rec, offsets, lengths, dts


def _case_inputs(cases: dict, n_cases: int, records: list, static: dict, x_car0: float, irr_step_m: float):
    """The read-only per-case arrays (CASE_INPUT_INT / CASE_INPUT_FLOAT) and the packed records."""
    model = np.asarray(cases["model"], np.int32)
    rec, offsets, lengths, dts = _pack_records(records)
    case_in_i = np.zeros((n_cases, len(CASE_INPUT_INT)), np.int32)
    case_in_f = np.zeros((n_cases, len(CASE_INPUT_FLOAT)))
    case_in_i[:, CII["model"]] = model
    case_in_i[:, CII["hist_slot"]] = -1
    for i in range(n_cases):
        for key, ok, nk, dk, sk, scale_key in (("record", "rec_offset", "rec_npts", "rec_dt_s", "rec_scale", "scale"),
                                               ("vrecord", "vrec_offset", "vrec_npts", "vrec_dt_s", "vrec_scale",
                                                "vscale")):
            r = int(np.asarray(cases.get(key, [-1] * n_cases))[i])
            if r >= 0:
                case_in_i[i, CII[ok]] = offsets[r]
                case_in_i[i, CII[nk]] = lengths[r]
                case_in_f[i, CIF[dk]] = dts[r]
                case_in_f[i, CIF[sk]] = float(np.asarray(cases.get(scale_key, [1.0] * n_cases))[i])
            else:
                case_in_i[i, CII[ok]] = -1
        st = static[int(model[i])]
        for k in range(N_WHEELSETS):
            case_in_f[i, CIF["ws0_z0_m"] + 2 * k] = st["z0"][k]
            case_in_f[i, CIF["ws0_roll0_rad"] + 2 * k] = st["roll0"][k]
    case_in_f[:, CIF["speed_mps"]] = np.asarray(cases["speed_mps"], float)
    case_in_f[:, CIF["duration_s"]] = np.asarray(cases["duration_s"], float)
    case_in_f[:, CIF["x_car0_m"]] = x_car0
    case_in_f[:, CIF["irr_step_m"]] = irr_step_m
    case_in_f[:, CIF["irr_ramp_m"]] = np.asarray(cases.get("irr_ramp_m", [20.0] * n_cases), float)
    return case_in_i, case_in_f, rec


def run_batch(tables, vp: np.ndarray, tp: np.ndarray, cases: dict, records: list, irregularities: np.ndarray,
              irr_step_m: float, criteria: dict, dt: float = 1e-4, chunk_steps: int = 2000, history_cases=(),
              history_decimation: int = 10, sim_overrides: dict | None = None, progress=None,
              threads: int | None = None, arch: str = "cpu", static_cache: dict | None = None) -> dict:
    """Simulate a batch of cases; NumPy in, NumPy out.

    ``vp``, ``tp``: packed vehicle and track parameters (:data:`kernels.layout.VEHICLE_SLOTS`,
    :data:`~kernels.layout.TRACK_SLOTS`; gravity enters through the host-derived wheel_load_N).
    ``cases``: dict of equal-length arrays — model (1..4), speed_mps, duration_s, record (index into
    ``records`` or -1 for none), scale, vrecord (index or -1), vscale, irr_ramp_m.
    ``records``: list of (acc_mps2 array, dt_s). ``irregularities``: (n_cases, 4, n_irr) rail
    irregularities on a grid of ``irr_step_m`` starting at the rear wheelset's initial position.
    ``criteria``: every name of :data:`kernels.layout.CRITERIA` (derailment and divergence
    thresholds, the least vertical load for Q/P; fragility/data/simulation_criteria.json), no defaults.
    ``static_cache`` (dict, filled in place): static states per contact model, reusable by later
    batches with the same tables and parameters.
    Returns peaks (n_cases, N_PEAKS), status, t_stop, max_contacts, histories (dict case -> array),
    warm_search_fraction (per case: the share of wheel contact searches that scanned only a warm
    window, kernels.contact.warm_window).
    """
    from kernels import statics

    missing = [k for k in CRITERIA if k not in criteria]
    if missing:
        raise ValueError(f"criteria lack {', '.join(missing)}")
    arch = runtime.init(arch, threads)
    model = np.asarray(cases["model"], np.int32)
    n_cases = model.size
    tp = np.array(tp, float)
    # whole bays behind, so the wheels sit at the same place relative to the fasteners whatever the margin
    s = tp[TP["fastener_spacing_m"]]
    tp[TP["window_behind_m"]] = np.ceil(tp[TP["window_behind_m"]] / s - 1e-9) * s
    tp[TP["n_nodes"]] = window_nodes(vp, tp)
    tp[TP["rail_crown_y_m"]] = tables.rail_y0
    n = int(tp[TP["n_nodes"]])
    inv_mass = inverse_masses(vp, tp)
    lc, lt = vp[VP["bogie_half_distance_m"]], vp[VP["wheelbase_half_m"]]
    # window and car at t = 0: the rear node window_behind + one bay behind the last wheelset
    x_rear0 = 0.0
    x_car0 = x_rear0 + tp[TP["window_behind_m"]] + 0.5 * s + lc + lt
    wheel_x = [x_car0 + lc + lt, x_car0 + lc - lt, x_car0 - lc + lt, x_car0 - lc - lt]
    # static states, one per contact model in the batch
    static = static_cache if static_cache is not None else {}
    K = None
    for m in np.unique(model):
        if int(m) not in static:
            K = statics.track_stiffness(tp) if K is None else K
            static[int(m)] = statics.static_state(tables, vp, tp, int(m), [x - x_rear0 for x in wheel_x], K=K)
    # DOF vectors from the static equilibrium; per-case inputs, state and outputs
    X = np.zeros((n_cases, n_dof(n)))
    for i, m in enumerate(model):
        X[i, FF_END:] = static[int(m)]["u"]
    V = np.zeros_like(X)
    Ap = np.zeros_like(X)
    F = np.zeros_like(X)
    case_in_i, case_in_f, rec = _case_inputs(cases, n_cases, records, static, x_car0, irr_step_m)
    case_state_i = np.zeros((n_cases, len(CASE_STATE_INT)), np.int32)
    case_state_f = np.zeros((n_cases, len(CASE_STATE_FLOAT)))
    case_state_f[:, CSF["x_car_m"]] = x_car0
    case_state_f[:, CSF["x_rear_m"]] = x_rear0
    case_out = np.zeros((n_cases, len(CASE_OUTPUT)))
    # irregularity grids start at the rear wheelset's initial position
    irr = np.ascontiguousarray(irregularities, float)
    if irr.shape[0] != n_cases or irr.shape[1] != 4 or irr.shape[2] < 2:
        raise ValueError("irregularities must have shape (n_cases, 4, n >= 2)")
    shift = int(round(wheel_x[3] / irr_step_m))
    irr = np.ascontiguousarray(np.concatenate([np.repeat(irr[:, :, :1], shift, axis=2), irr], axis=2))
    hist_cases = list(history_cases)
    duration_max = np.max(case_in_f[:, CIF["duration_s"]])
    n_rows = int(duration_max / dt / history_decimation) + 2 if hist_cases else 1
    hist = np.zeros((max(len(hist_cases), 1), n_rows, N_HIST))
    for slot, ci in enumerate(hist_cases):
        case_in_i[ci, CII["hist_slot"]] = slot
    sim = np.zeros(len(SIM_SLOTS))
    for k in CRITERIA:
        sim[SP[k]] = float(criteria[k])
    sim[SP["hist_decimation"]] = history_decimation
    sim[SP["dt_s"]] = dt
    # Taichi 1.7.4 gives a parallel range-for one thread per 512 iterations (measured: 64-512
    # iterations ran on one thread, 1024 on two), so the case loop is padded to 512 per thread:
    # iteration j runs case j // pad when j % pad == 0, the others are empty.
    # (CUDA: one GPU thread per case, no padding)
    sim[SP["lane_pad"]] = 1 if arch == "cuda" else max(1, int(np.ceil(512 * runtime.cpu_pool_threads() / n_cases)))
    for k, v in (sim_overrides or {}).items():
        sim[SP[k]] = v
    cout = np.zeros((n_cases * N_WHEELSETS, 2, MAX_CONTACTS, N_CONTACT_FIELDS))
    ctot = np.zeros((n_cases * N_WHEELSETS, 3, N_TOTAL))
    # the contact search's warm-start records, cleared: each wheel's first search is a full scan
    warm = np.zeros((n_cases * N_WHEELSETS, 2, N_WARM))
    peaks = np.zeros((n_cases, N_PEAKS))
    dpp = wheel_peak_columns(PK_DPP)
    peaks[:, dpp] = -np.inf       # dP/P may be negative (overloading)
    total_steps = int(np.ceil(duration_max / dt - 1e-9))
    done = 0
    while done < total_steps:
        k = min(chunk_steps, total_steps - done)
        _advance(tables.floats, tables.ints, vp, tp, sim, inv_mass, X, V, Ap, F, case_in_i, case_in_f,
                 case_state_i, case_state_f, case_out, rec, irr, cout, ctot, warm, peaks, hist, k, dt)
        done += k
        if progress is not None:
            progress(done / total_steps, done * dt)
        if np.all(case_state_i[:, CSI["status"]] != STATUS_RUNNING):
            break
    peaks[:, dpp][~np.isfinite(peaks[:, dpp])] = 0.0
    histories = {}
    for slot, ci in enumerate(hist_cases):
        rows = min(n_rows, int(case_state_i[ci, CSI["step"]]) // history_decimation + 1)
        histories[ci] = hist[slot, :rows].copy()
    return {"peaks": peaks, "status": case_state_i[:, CSI["status"]].copy(),
            "t_stop": case_out[:, CO["t_stop_s"]].copy(),
            "max_contacts": case_out[:, CO["max_contacts"]].astype(np.int32), "histories": histories,
            "warm_search_fraction": case_out[:, CO["warm_searches"]] / np.maximum(case_out[:, CO["contact_searches"]], 1),
            "samples_per_search": case_out[:, CO["samples_scanned"]] / np.maximum(case_out[:, CO["contact_searches"]], 1),
            "final_state": X, "static": static, "n_nodes": n}
