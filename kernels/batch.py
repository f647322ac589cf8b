"""The batch simulator: every case of a batch advances in one Taichi kernel (seed §3, Eqs. 12–20).

Parallel over cases, serial in time; the kernel is launched per chunk of steps so the host can
show progress and checkpoint between chunks. One step of one case reads as named stages:

    ground motion -> wheel-rail contact (4 wheelsets x 2 wheels, kernels.contact) ->
    suspension (kernels.vehicle) -> track (kernels.track) -> accelerations ->
    peaks and flags -> Zhai update (kernels.integrator) -> window shift

Per-case inputs (``case_i`` / ``case_f`` columns, :data:`CASE_INT` / :data:`CASE_FLOAT`): contact
model, lateral and optional vertical record (offset, length, dt, scale into the packed record
array), speed, duration, static wheelset poses, irregularity grid. A case that derails (wheel
lift over the flange height, or the wheelset off the rail head laterally) or diverges (a
non-finite or absurd state) stops where it is, keeps its maxima and never touches other cases.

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
from kernels.contact_tables import C, MAX_CONTACTS, N_CONTACT_FIELDS, N_TOTAL
from kernels.integrator import zhai_update
from kernels.layout import (BODY_DOF, DROLL, DY, DYAW, DZ, FF_BASE, FF_END, FF_RAIL_L, FF_SLAB, FREE_FIELD,
                            LAYER_NODE_DOF, N_BODIES, RAIL_NODE_DOF, TP, VP, WHEELSET0, base_offset,
                            n_dof, rail_offset, slab_offset)
from kernels.track import add_rail_load, base_dof, node_of_slot, rail_dof, rail_motion, slab_dof, track_forces
from kernels.vehicle import suspension_forces

CASE_INT = ("model", "rec_offset", "rec_npts", "vrec_offset", "vrec_npts", "status", "step", "head",
            "hist_slot", "max_contacts")
CI = {k: i for i, k in enumerate(CASE_INT)}
CASE_FLOAT = ("speed_mps", "duration_s", "rec_dt", "rec_scale", "vrec_dt", "vrec_scale", "x_car", "x_car0", "x_rear",
              "irr_step", "irr_ramp_m", "t_stop") + tuple(f"ws{k}_{q}" for k in range(4) for q in ("z0", "roll0"))
CF = {k: i for i, k in enumerate(CASE_FLOAT)}
STATUS_RUNNING, STATUS_DONE, STATUS_DERAILED, STATUS_DIVERGED = 0, 1, 2, 3

#: per-wheel peak fields (wheel w = 2 * wheelset + side, side 0 left)
WHEEL_PEAKS = ("qp", "dpp", "fy", "fz", "lift")
N_WHEEL_PEAKS = len(WHEEL_PEAKS)
PK_SUMQ = 8 * N_WHEEL_PEAKS            # 4 wheelset lateral forces follow the wheel block
N_PEAKS = PK_SUMQ + 4

#: history channels of a recorded case (SI)
HIST_CHANNELS = (("t",) + tuple(f"{q}_w{k + 1}{'lr'[s]}" for k in range(4) for s in range(2)
                                for q in ("fy", "fz", "lift", "n_contacts"))
                 + tuple(f"{q}_z{z + 1}_w{k + 1}{'lr'[s]}" for k in range(4) for s in range(2) for z in range(2)
                         for q in ("delta", "k", "fn"))
                 + tuple(f"y_rel_ws{k + 1}" for k in range(4))   # wheelset lateral relative to its rails
                 # the leading wheelset's contact state (kernels.contact_tables.STATE_FIELDS subset):
                 # enough to redo its static contact solution at any recorded instant
                 + ("ws1_y", "ws1_z", "ws1_roll", "ws1_yaw", "ws1_rail_l_dy", "ws1_rail_l_dz", "ws1_rail_l_dgamma",
                    "ws1_rail_r_dy", "ws1_rail_r_dz", "ws1_rail_r_dgamma"))
N_HIST = len(HIST_CHANNELS)
H_WHEEL = 1
H_ZONE = 1 + 8 * 4
H_YWS = H_ZONE + 8 * 2 * 3
H_POSE = H_YWS + 4

#: simulation constants (slots of the small ``sim`` array)
SIM_SLOTS = ("g", "flange_height_m", "derail_lateral_m", "diverge_limit", "hist_decimation", "lane_pad",
             "lift_min_load_N", "profile_skip")
#: profiling aid for benchmarks/: bits of sim["profile_skip"] switch stages off (never in production)
SKIP_CONTACT, SKIP_TRACK, SKIP_SUSPENSION = 1, 2, 4
SP = {k: i for i, k in enumerate(SIM_SLOTS)}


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


@ti.func
def evaluate(tf: ti.template(), tin: ti.template(), vp: ti.template(), tp: ti.template(), sim: ti.template(),
             inv_mass: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(),
             case_i: ti.template(), case_f: ti.template(), rec: ti.template(), irr: ti.template(),
             cout: ti.template(), ctot: ti.template(), peaks: ti.template(), hist: ti.template(), i, t):
    """Forces on case i at time t into F (zero on entry; the Zhai update consumes and clears it);
    peaks, history and flags updated."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    head = case_i[i, CI["head"]]
    x_car = case_f[i, CF["x_car"]]
    x_rear = case_f[i, CF["x_rear"]]
    speed = case_f[i, CF["speed_mps"]]
    model = case_i[i, CI["model"]]
    r0 = vp[VP["nominal_radius_m"]]
    lc = vp[VP["bogie_half_distance_m"]]
    lt = vp[VP["wheelbase_half_m"]]
    h_sc = tp[TP["rail_shear_centre_below_top_m"]]
    y_crown = tp[TP["rail_crown_y_m"]]
    p_static = vp[VP["wheel_load_N"]]
    # --- ground motion (relative formulation: -m a_g on every mass)
    ag = record_value(rec, case_i[i, CI["rec_offset"]], case_i[i, CI["rec_npts"]], case_f[i, CF["rec_dt"]],
                      case_f[i, CF["rec_scale"]], t)
    agz = record_value(rec, case_i[i, CI["vrec_offset"]], case_i[i, CI["vrec_npts"]], case_f[i, CF["vrec_dt"]],
                       case_f[i, CF["vrec_scale"]], t)
    hslot = case_i[i, CI["hist_slot"]]
    record = 0
    row = 0
    dec = ti.cast(sim[SP["hist_decimation"]], ti.i32)
    if hslot >= 0 and case_i[i, CI["step"]] % dec == 0:
        row = case_i[i, CI["step"]] // dec
        if row < hist.shape[1]:
            record = 1
            hist[hslot, row, 0] = t
    # --- wheel-rail contact, wheelset by wheelset
    irr_step = case_f[i, CF["irr_step"]]
    ramp = case_f[i, CF["irr_ramp_m"]]
    travelled = x_car - case_f[i, CF["x_car0"]]
    fade = 1.0
    if ramp > 0.0:
        fade = ti.min(ti.max(travelled / ramp, 0.0), 1.0)      # irregularities fade in over the first metres
    max_lift = 0.0
    max_lat = 0.0
    skip = ti.cast(sim[SP["profile_skip"]], ti.i32)
    for k in range(4 * (1 - (skip & SKIP_CONTACT))):
        ws = (WHEELSET0 + k) * BODY_DOF
        xk = x_car + lc * (1.0 - 2.0 * (k // 2)) + lt * (1.0 - 2.0 * (k % 2))
        Yw = X[i, ws + DY]
        Zw = case_f[i, CF["ws0_z0"] + 2 * k] + X[i, ws + DZ]
        roll = case_f[i, CF["ws0_roll0"] + 2 * k] + X[i, ws + DROLL]
        yaw = X[i, ws + DYAW]
        ic = i * 4 + k
        for q in ti.static(range(N_TOTAL)):
            for r in ti.static(range(3)):
                ctot[ic, r, q] = 0.0
        rail_lat_mean = 0.0
        for side in range(2):
            sig = 1.0 - 2.0 * side
            w_r, v_r, phi_r, dw_r, dv_r, dphi_r = rail_motion(tp, X, V, i, side, head, x_rear, xk)
            dY = irregularity(irr, i, 2 + side, irr_step, xk, fade) + v_r - h_sc * phi_r
            dZ = irregularity(irr, i, side, irr_step, xk, fade) + w_r
            rail_lat_mean += 0.5 * dY
            if record == 1 and k == 0:
                hist[hslot, row, H_POSE + 4 + 3 * side] = dY
                hist[hslot, row, H_POSE + 5 + 3 * side] = dZ
                hist[hslot, row, H_POSE + 6 + 3 * side] = sig * phi_r
            nc, lam_max = wheel_contacts(tf, tin, cout, ic, side, model, Yw, Zw, roll, yaw,
                                         V[i, ws + DY], V[i, ws + DZ], V[i, ws + DROLL], V[i, ws + DYAW], speed,
                                         dY, dZ, sig * phi_r, dv_r - h_sc * dphi_r, dw_r)
            accumulate_totals(cout, ctot, ic, side, nc, Yw, Zw, r0)
            # loads on the rail: minus the patch forces, at the patch
            for slot in range(nc):
                fy = -cout[ic, side, slot, C["force_y"]]
                fz = -cout[ic, side, slot, C["force_z"]]
                py = cout[ic, side, slot, C["pos_y"]]
                pz = cout[ic, side, slot, C["pos_z"]]
                mx = (py - sig * y_crown) * fz - (pz + h_sc) * fy
                add_rail_load(tp, F, i, side, head, x_rear, xk, fy, fz, mx)
            # per-wheel peaks
            wi = 2 * k + side
            Q = ctot[ic, side, 1]
            P = ctot[ic, side, 2]
            lift = 0.0
            if nc == 0:
                lift = ti.max(-lam_max, 0.0)
            pk = wi * 5
            if P > sim[SP["lift_min_load_N"]]:
                peaks[i, pk + 0] = ti.max(peaks[i, pk + 0], ti.abs(Q) / P)
            peaks[i, pk + 1] = ti.max(peaks[i, pk + 1], (p_static - P) / p_static)
            peaks[i, pk + 2] = ti.max(peaks[i, pk + 2], ti.abs(Q))
            peaks[i, pk + 3] = ti.max(peaks[i, pk + 3], P)
            peaks[i, pk + 4] = ti.max(peaks[i, pk + 4], lift)
            case_i[i, CI["max_contacts"]] = ti.max(case_i[i, CI["max_contacts"]], nc)
            max_lift = ti.max(max_lift, lift)
            if record == 1:
                hb = 1 + wi * 4
                hist[hslot, row, hb + 0] = Q
                hist[hslot, row, hb + 1] = P
                hist[hslot, row, hb + 2] = lift
                hist[hslot, row, hb + 3] = nc
                zb = H_ZONE + wi * 6
                for z in range(6):
                    hist[hslot, row, zb + z] = 0.0
                for slot in range(nc):
                    z = ti.cast(cout[ic, side, slot, C["zone"]], ti.i32)
                    fn = cout[ic, side, slot, C["normal_force"]]
                    if fn >= hist[hslot, row, zb + 3 * z + 2]:
                        hist[hslot, row, zb + 3 * z + 0] = cout[ic, side, slot, C["delta"]]
                        hist[hslot, row, zb + 3 * z + 1] = cout[ic, side, slot, C["k"]]
                        hist[hslot, row, zb + 3 * z + 2] = fn
        max_lat = ti.max(max_lat, ti.abs(Yw - rail_lat_mean))
        F[i, ws + DY] = F[i, ws + DY] + ctot[ic, 2, 1]
        F[i, ws + DZ] = F[i, ws + DZ] + ctot[ic, 2, 2]
        F[i, ws + DROLL] = F[i, ws + DROLL] + ctot[ic, 2, 3]
        F[i, ws + DYAW] = F[i, ws + DYAW] + ctot[ic, 2, 5]
        peaks[i, PK_SUMQ + k] = ti.max(peaks[i, PK_SUMQ + k], ti.abs(ctot[ic, 2, 1]))
        if record == 1:
            hist[hslot, row, H_YWS + k] = Yw - rail_lat_mean
            if k == 0:
                hist[hslot, row, H_POSE + 0] = Yw
                hist[hslot, row, H_POSE + 1] = Zw
                hist[hslot, row, H_POSE + 2] = roll
                hist[hslot, row, H_POSE + 3] = yaw
    # --- suspension and ground-motion inertia of the car
    if (skip & SKIP_SUSPENSION) == 0:
        suspension_forces(vp, X, V, F, i)
    for b in range(N_BODIES):
        m = 0.0
        if inv_mass[b * BODY_DOF + DY] > 0.0:
            m = 1.0 / inv_mass[b * BODY_DOF + DY]
        F[i, b * BODY_DOF + DY] = F[i, b * BODY_DOF + DY] - (m * ag)
        F[i, b * BODY_DOF + DZ] = F[i, b * BODY_DOF + DZ] - (m * agz)
    # --- track: internal forces; the ground motion drives the free-field cross-section only
    if (skip & SKIP_TRACK) == 0:
        track_forces(tp, X, V, F, i, head)
    for q in range(4):
        base = FREE_FIELD + 3 * q       # rail L, rail R, slab, base groups: (v, w, phi)
        m = 1.0 / inv_mass[base]
        F[i, base + 0] = F[i, base + 0] - (m * ag)
        F[i, base + 1] = F[i, base + 1] - (m * agz)
    # --- the two clamped window ends are held at rest (frozen DOFs have inv_mass 0); the
    # accelerations F * inv_mass are formed in the Zhai update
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
    # --- flags
    if max_lift > sim[SP["flange_height_m"]] or max_lat > sim[SP["derail_lateral_m"]]:
        case_i[i, CI["status"]] = STATUS_DERAILED
        case_f[i, CF["t_stop"]] = t
    finite = 1
    for b in range(N_BODIES):
        for q in range(BODY_DOF):
            x = X[i, b * BODY_DOF + q]
            if not (ti.abs(x) < sim[SP["diverge_limit"]]):   # also catches NaN
                finite = 0
    if finite == 0:
        case_i[i, CI["status"]] = STATUS_DIVERGED
        case_f[i, CF["t_stop"]] = t


@ti.func
def shift_window(vp: ti.template(), tp: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(),
                 Ap: ti.template(), case_i: ti.template(), case_f: ti.template(), i):
    """Move the window one node forward once the last wheelset is more than window_behind + one bay
    ahead of the rear node: the rear node re-enters in front at rest, the next one becomes the
    clamped rear end (zeroed)."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    s = tp[TP["fastener_spacing_m"]]
    rear_wheel = case_f[i, CF["x_car"]] - vp[VP["bogie_half_distance_m"]] - vp[VP["wheelbase_half_m"]]
    if rear_wheel - case_f[i, CF["x_rear"]] > tp[TP["window_behind_m"]] + s:
        head = case_i[i, CI["head"]]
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
        case_i[i, CI["head"]] = (head + 1) % n
        case_f[i, CF["x_rear"]] = case_f[i, CF["x_rear"]] + s


@ti.kernel
def _advance(tf: ti.types.ndarray(dtype=ti.f64, ndim=1), tin: ti.types.ndarray(dtype=ti.i32, ndim=1),
             vp: ti.types.ndarray(dtype=ti.f64, ndim=1), tp: ti.types.ndarray(dtype=ti.f64, ndim=1),
             sim: ti.types.ndarray(dtype=ti.f64, ndim=1), inv_mass: ti.types.ndarray(dtype=ti.f64, ndim=1),
             X: ti.types.ndarray(dtype=ti.f64, ndim=2), V: ti.types.ndarray(dtype=ti.f64, ndim=2),
             Ap: ti.types.ndarray(dtype=ti.f64, ndim=2), F: ti.types.ndarray(dtype=ti.f64, ndim=2),
             case_i: ti.types.ndarray(dtype=ti.i32, ndim=2), case_f: ti.types.ndarray(dtype=ti.f64, ndim=2),
             rec: ti.types.ndarray(dtype=ti.f64, ndim=1), irr: ti.types.ndarray(dtype=ti.f64, ndim=3),
             cout: ti.types.ndarray(dtype=ti.f64, ndim=4), ctot: ti.types.ndarray(dtype=ti.f64, ndim=3),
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
            if case_i[i, CI["step"]] == 0 and case_i[i, CI["status"]] == STATUS_RUNNING:
                init = 1
            for s in range(n_steps + init):
                if case_i[i, CI["status"]] == STATUS_RUNNING:
                    t = 0.0
                    if s >= init:
                        step = case_i[i, CI["step"]]
                        first = step == 0
                        for d in range(n_dof):
                            zhai_update(X, V, Ap, i, d, F[i, d] * inv_mass[d], dt, first)
                            F[i, d] = 0.0
                        step += 1
                        case_i[i, CI["step"]] = step
                        t = step * dt
                        case_f[i, CF["x_car"]] = case_f[i, CF["x_car"]] + case_f[i, CF["speed_mps"]] * dt
                    evaluate(tf, tin, vp, tp, sim, inv_mass, X, V, F, case_i, case_f, rec, irr, cout, ctot,
                             peaks, hist, i, t)
                    if s >= init:
                        shift_window(vp, tp, X, V, F, Ap, case_i, case_f, i)
                        if case_i[i, CI["status"]] == STATUS_RUNNING and t >= case_f[i, CF["duration_s"]] - 0.5 * dt:
                            case_i[i, CI["status"]] = STATUS_DONE
                            case_f[i, CF["t_stop"]] = t


# ---------------------------------------------------------------------------------------------
# host boundary
# ---------------------------------------------------------------------------------------------

def window_nodes(vp: np.ndarray, tp: np.ndarray) -> int:
    """Number of track nodes in the moving window: the car's wheel span plus both margins."""
    span = 2.0 * (vp[VP["bogie_half_distance_m"]] + vp[VP["wheelbase_half_m"]])
    length = span + tp[TP["window_behind_m"]] + tp[TP["window_ahead_m"]]
    return int(np.ceil(length / tp[TP["fastener_spacing_m"]])) + 3


def inverse_masses(vp_named: dict, tp: np.ndarray) -> np.ndarray:
    """1/mass for every DOF of the state vector (0: frozen)."""
    from kernels.vehicle import body_masses

    n = int(tp[TP["n_nodes"]])
    inv = np.zeros(n_dof(n))
    for b, masses in enumerate(body_masses(vp_named)):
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
    for q in (FF_RAIL_L, FF_RAIL_L + 3):
        inv[ff + q: ff + q + 3] = [1 / m_rail, 1 / m_rail, 1 / j_rail]
    inv[ff + FF_SLAB: ff + FF_SLAB + 3] = layer["slab"]
    inv[ff + FF_BASE: ff + FF_BASE + 3] = layer["base"]
    for p in range(n):
        for side in range(2):
            o = rail_offset(n, side, p)
            inv[o:o + RAIL_NODE_DOF] = rail_node            # w, w', v, v', phi
        inv[slab_offset(n, p):slab_offset(n, p) + LAYER_NODE_DOF] = layer["slab"]   # v, w, phi
        inv[base_offset(n, p):base_offset(n, p) + LAYER_NODE_DOF] = layer["base"]
    return inv


def run_batch(tables, vp: np.ndarray, vp_named: dict, tp: np.ndarray, cases: dict, records: list,
              irregularities: np.ndarray, irr_step_m: float, dt: float = 1e-4, chunk_steps: int = 2000,
              history_cases=(), history_decimation: int = 10, sim_overrides: dict | None = None,
              progress=None, threads: int | None = None, arch: str = "cpu", static_cache: dict | None = None) -> dict:
    """Simulate a batch of cases; NumPy in, NumPy out.

    ``cases``: dict of equal-length arrays — model (1..4), speed_mps, duration_s, record (index into
    ``records`` or -1 for none), scale, vrecord (index or -1), vscale, irr_ramp_m.
    ``records``: list of (acc_mps2 array, dt_s). ``irregularities``: (n_cases, 4, n_irr) rail
    irregularities on a grid of ``irr_step_m`` starting at the rear wheelset's initial position.
    ``static_cache`` (dict, filled in place): static states per contact model, reusable by later
    batches with the same tables and parameters.
    Returns peaks (n_cases, N_PEAKS), status, t_stop, max_contacts, histories (dict case -> array).
    """
    from kernels import statics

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
    nd = n_dof(n)
    inv_mass = inverse_masses(vp_named, tp)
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
    X = np.zeros((n_cases, nd))
    case_f = np.zeros((n_cases, len(CASE_FLOAT)))
    for i, m in enumerate(model):
        st = static[int(m)]
        X[i, FF_END:] = st["u"]
        for k in range(4):
            case_f[i, CF["ws0_z0"] + 2 * k] = st["z0"][k]
            case_f[i, CF["ws0_roll0"] + 2 * k] = st["roll0"][k]
    V = np.zeros_like(X)
    Ap = np.zeros_like(X)
    F = np.zeros_like(X)
    # records packed end to end
    offsets, lengths, dts = [], [], []
    packed = []
    pos = 0
    for acc, rdt in records:
        acc = np.asarray(acc, float)
        offsets.append(pos)
        lengths.append(acc.size)
        dts.append(float(rdt))
        packed.append(acc)
        pos += acc.size
    rec = np.concatenate(packed) if packed else np.zeros(2)
    case_i = np.zeros((n_cases, len(CASE_INT)), np.int32)
    case_i[:, CI["model"]] = model
    case_i[:, CI["hist_slot"]] = -1
    for i in range(n_cases):
        for key, ok, nk, dk, sk, scale_key in (("record", "rec_offset", "rec_npts", "rec_dt", "rec_scale", "scale"),
                                               ("vrecord", "vrec_offset", "vrec_npts", "vrec_dt", "vrec_scale",
                                                "vscale")):
            r = int(np.asarray(cases.get(key, [-1] * n_cases))[i])
            if r >= 0:
                case_i[i, CI[ok]] = offsets[r]
                case_i[i, CI[nk]] = lengths[r]
                case_f[i, CF[dk]] = dts[r]
                case_f[i, CF[sk]] = float(np.asarray(cases.get(scale_key, [1.0] * n_cases))[i])
            else:
                case_i[i, CI[ok]] = -1
    case_f[:, CF["speed_mps"]] = np.asarray(cases["speed_mps"], float)
    case_f[:, CF["duration_s"]] = np.asarray(cases["duration_s"], float)
    case_f[:, CF["x_car"]] = x_car0
    case_f[:, CF["x_car0"]] = x_car0
    case_f[:, CF["x_rear"]] = x_rear0
    case_f[:, CF["irr_step"]] = irr_step_m
    case_f[:, CF["irr_ramp_m"]] = np.asarray(cases.get("irr_ramp_m", [20.0] * n_cases), float)
    # irregularity grids start at the rear wheelset's initial position
    irr = np.ascontiguousarray(irregularities, float)
    if irr.shape[0] != n_cases or irr.shape[1] != 4 or irr.shape[2] < 2:
        raise ValueError("irregularities must have shape (n_cases, 4, n >= 2)")
    shift = int(round(wheel_x[3] / irr_step_m))
    irr = np.ascontiguousarray(np.concatenate([np.repeat(irr[:, :, :1], shift, axis=2), irr], axis=2))
    hist_cases = list(history_cases)
    n_rows = int(np.max(case_f[:, CF["duration_s"]]) / dt / history_decimation) + 2 if hist_cases else 1
    hist = np.zeros((max(len(hist_cases), 1), n_rows, N_HIST))
    for slot, ci in enumerate(hist_cases):
        case_i[ci, CI["hist_slot"]] = slot
    sim = np.zeros(len(SIM_SLOTS))
    sim[SP["g"]] = 9.81
    sim[SP["flange_height_m"]] = 0.028
    sim[SP["derail_lateral_m"]] = 0.045
    sim[SP["diverge_limit"]] = 10.0
    sim[SP["hist_decimation"]] = history_decimation
    # Taichi 1.7.4 gives a parallel range-for one thread per 512 iterations (measured: 64-512
    # iterations ran on one thread, 1024 on two), so the case loop is padded to 512 per thread:
    # iteration j runs case j // pad when j % pad == 0, the others are empty.
    # (CUDA: one GPU thread per case, no padding)
    sim[SP["lane_pad"]] = 1 if arch == "cuda" else max(1, int(np.ceil(512 * runtime.cpu_pool_threads() / n_cases)))
    sim[SP["lift_min_load_N"]] = 1000.0
    for k, v in (sim_overrides or {}).items():
        sim[SP[k]] = v
    cout = np.zeros((n_cases * 4, 2, MAX_CONTACTS, N_CONTACT_FIELDS))
    ctot = np.zeros((n_cases * 4, 3, N_TOTAL))
    peaks = np.zeros((n_cases, N_PEAKS))
    peaks[:, 1::N_WHEEL_PEAKS] = -np.inf       # dP/P may be negative (overloading)
    total_steps = int(np.ceil(np.max(case_f[:, CF["duration_s"]]) / dt - 1e-9))
    done = 0
    while done < total_steps:
        k = min(chunk_steps, total_steps - done)
        _advance(tables.floats, tables.ints, vp, tp, sim, inv_mass, X, V, Ap, F, case_i, case_f, rec, irr,
                 cout, ctot, peaks, hist, k, dt)
        done += k
        if progress is not None:
            progress(done / total_steps, done * dt)
        if np.all(case_i[:, CI["status"]] != STATUS_RUNNING):
            break
    peaks[:, 1::N_WHEEL_PEAKS][~np.isfinite(peaks[:, 1::N_WHEEL_PEAKS])] = 0.0
    histories = {}
    for slot, ci in enumerate(hist_cases):
        rows = min(n_rows, int(case_i[ci, CI["step"]]) // history_decimation + 1)
        histories[ci] = hist[slot, :rows].copy()
    return {"peaks": peaks, "status": case_i[:, CI["status"]].copy(), "t_stop": case_f[:, CF["t_stop"]].copy(),
            "max_contacts": case_i[:, CI["max_contacts"]].copy(), "histories": histories,
            "final_state": X, "static": static, "n_nodes": n}
