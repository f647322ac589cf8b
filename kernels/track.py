"""CRTS II slab track in a window that moves with the car (seed §3.2, Eqs. 14, 19–20).

Model
-----
* Each rail: Euler–Bernoulli beam elements between fasteners (one element per 0.65 m bay),
  cubic Hermite in vertical (w, w') and lateral (v, v') bending, linear in torsion (phi); lumped
  masses: m s per node, rotary inertia m s^3 / alpha (alpha = rail_rotary_inertia_factor), torsional
  inertia rho (I_y + I_z) s.
* Fasteners at every node: vertical, lateral and roll spring-dampers between the rail and the
  slab's rail seat (± rail_seat_half_span).
* Track slab and base plate: one node per bay with lateral, vertical and roll DOFs; longitudinal
  continuity by vertical bending (finite-difference EI w'''') and torsion (GJ) couplings. Their
  in-plane lateral bending (EI ~ 1e10 N m^2) would need a time step under 1e-5 s and is left
  out: each slab/base node moves laterally on its own mortar/subgrade springs.
* CA mortar between slab and base, subgrade under the base: distributed spring-dampers lumped
  per node (vertical, lateral; roll stiffness of a layer of width W: k_v W^2 / 12).
* Wheel loads enter the rails through the Hermite shape functions at the contact (Eq. 20), the
  torsional moment about the rail's shear centre through linear ones.

Why a moving window (fixed cost, unbounded run length)
-----------------------------------------------------
The track is linear, so its response is split exactly into (a) the *free-field* response to the
uniform ground motion — the same at every cross-section of an infinitely long uniform track, so
one cross-section (12 DOFs: both rails, slab, base) carries it — and (b) the vehicle-induced
response, forced only by the wheel loads, which is negligible far from the wheels (the rail
deflection decays within a few metres). (b) lives in a window of N nodes spanning the car plus
``window_behind_m`` / ``window_ahead_m``; its end nodes are clamped. When the car has advanced one
fastener bay the window moves one node: the rear node is dropped and re-enters in front at rest
(ring buffer, no copying). Rails seen by a wheel = free field + window response + irregularity.
The window length is a parameter; the tests check that doubling it leaves the peak wheel-rail
forces unchanged.

All track DOFs are relative to the ground (uniform support excitation: -m a_g on every mass).
"""

import taichi as ti

from kernels.layout import (FF_BASE, FF_END, FF_RAIL_L, FF_SLAB, FREE_FIELD, LAYER_NODE_DOF, LPHI, LV, LW,
                            RAIL_NODE_DOF, RPHI, RTV, RTW, RV, RW, TP)


@ti.func
def rail_dof(n, side, p):
    return FF_END + (side * n + p) * RAIL_NODE_DOF


@ti.func
def slab_dof(n, p):
    return FF_END + 2 * n * RAIL_NODE_DOF + p * LAYER_NODE_DOF


@ti.func
def base_dof(n, p):
    return FF_END + 2 * n * RAIL_NODE_DOF + n * LAYER_NODE_DOF + p * LAYER_NODE_DOF


@ti.func
def node_of_slot(head, j, n):
    return (head + j) % n


@ti.func
def hermite(xi):
    """Cubic Hermite shape functions on [0, 1] (the element length multiplies N2, N4)."""
    xi2 = xi * xi
    xi3 = xi2 * xi
    return 1.0 - 3.0 * xi2 + 2.0 * xi3, xi - 2.0 * xi2 + xi3, 3.0 * xi2 - 2.0 * xi3, xi3 - xi2


@ti.func
def locate(tp: ti.template(), x_rear, x):
    """Window element (logical slot j of its rear node) and local coordinate of position x."""
    s = tp[TP["fastener_spacing_m"]]
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    u = (x - x_rear) / s
    j = ti.min(ti.max(ti.cast(ti.floor(u), ti.i32), 0), n - 2)
    return j, u - j


@ti.func
def element_at(tp: ti.template(), side, head, x_rear, x):
    """The window element under x: its two rail DOF groups, Hermite weights and local coordinate."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    j, xi = locate(tp, x_rear, x)
    a = rail_dof(n, side, node_of_slot(head, j, n))
    b = rail_dof(n, side, node_of_slot(head, j + 1, n))
    n1, n2, n3, n4 = hermite(xi)
    return a, b, n1, n2, n3, n4, xi


@ti.func
def rail_motion(tp: ti.template(), X: ti.template(), V: ti.template(), i, side, head, x_rear, x):
    """Rail displacement at position x: (w, v, phi) and rates, window plus free field."""
    s = tp[TP["fastener_spacing_m"]]
    a, b, n1, n2, n3, n4, xi = element_at(tp, side, head, x_rear, x)
    w = n1 * X[i, a + RW] + s * n2 * X[i, a + RTW] + n3 * X[i, b + RW] + s * n4 * X[i, b + RTW]
    v = n1 * X[i, a + RV] + s * n2 * X[i, a + RTV] + n3 * X[i, b + RV] + s * n4 * X[i, b + RTV]
    phi = (1.0 - xi) * X[i, a + RPHI] + xi * X[i, b + RPHI]
    dw = n1 * V[i, a + RW] + s * n2 * V[i, a + RTW] + n3 * V[i, b + RW] + s * n4 * V[i, b + RTW]
    dv = n1 * V[i, a + RV] + s * n2 * V[i, a + RTV] + n3 * V[i, b + RV] + s * n4 * V[i, b + RTV]
    dphi = (1.0 - xi) * V[i, a + RPHI] + xi * V[i, b + RPHI]
    ff = FREE_FIELD + FF_RAIL_L + 3 * side
    return (w + X[i, ff + 1], v + X[i, ff + 0], phi + X[i, ff + 2],
            dw + V[i, ff + 1], dv + V[i, ff + 0], dphi + V[i, ff + 2])


@ti.func
def add_rail_load(tp: ti.template(), F: ti.template(), i, side, head, x_rear, x, fy, fz, mx):
    """Point load (lateral fy, vertical fz, torsional mx) at x on a rail, by shape functions (Eq. 20)."""
    s = tp[TP["fastener_spacing_m"]]
    a, b, n1, n2, n3, n4, xi = element_at(tp, side, head, x_rear, x)
    F[i, a + RW] += n1 * fz
    F[i, a + RTW] += s * n2 * fz
    F[i, b + RW] += n3 * fz
    F[i, b + RTW] += s * n4 * fz
    F[i, a + RV] += n1 * fy
    F[i, a + RTV] += s * n2 * fy
    F[i, b + RV] += n3 * fy
    F[i, b + RTV] += s * n4 * fy
    F[i, a + RPHI] += (1.0 - xi) * mx
    F[i, b + RPHI] += xi * mx


@ti.func
def beam_element(X: ti.template(), V: ti.template(), F: ti.template(), i, a, b, dof_w, dof_t, EI, s):
    """Hermite beam element between DOF groups a and b: F -= K_e u."""
    k = EI / (s * s * s)
    ua = X[i, a + dof_w]
    ta = X[i, a + dof_t] * s
    ub = X[i, b + dof_w]
    tb = X[i, b + dof_t] * s
    f1 = k * (12.0 * ua + 6.0 * ta - 12.0 * ub + 6.0 * tb)
    f2 = k * (6.0 * ua + 4.0 * ta - 6.0 * ub + 2.0 * tb)
    f3 = -f1
    f4 = k * (6.0 * ua + 2.0 * ta - 6.0 * ub + 4.0 * tb)
    F[i, a + dof_w] -= f1
    F[i, a + dof_t] -= f2 * s
    F[i, b + dof_w] -= f3
    F[i, b + dof_t] -= f4 * s


@ti.func
def layer_between(X: ti.template(), V: ti.template(), F: ti.template(), i, upper, lower, kv, cv, kl, cl, width):
    """Distributed vertical/lateral spring-damper layer between two (v, w, phi) node groups.

    ``lower`` < 0 means the ground (relative coordinates: at rest)."""
    dv = X[i, upper + LV]
    dw = X[i, upper + LW]
    dp = X[i, upper + LPHI]
    vv = V[i, upper + LV]
    vw = V[i, upper + LW]
    vp_ = V[i, upper + LPHI]
    if lower >= 0:
        dv -= X[i, lower + LV]
        dw -= X[i, lower + LW]
        dp -= X[i, lower + LPHI]
        vv -= V[i, lower + LV]
        vw -= V[i, lower + LW]
        vp_ -= V[i, lower + LPHI]
    r2 = width * width / 12.0
    fv = -kl * dv - cl * vv
    fw = -kv * dw - cv * vw
    mp = -(kv * dp + cv * vp_) * r2
    F[i, upper + LV] += fv
    F[i, upper + LW] += fw
    F[i, upper + LPHI] += mp
    if lower >= 0:
        F[i, lower + LV] -= fv
        F[i, lower + LW] -= fw
        F[i, lower + LPHI] -= mp


@ti.func
def fastener(X: ti.template(), V: ti.template(), F: ti.template(), i, rail, slab, sig, b, kz, cz, ky, cy, kr,
             ow: ti.template(), ov: ti.template(), ophi: ti.template()):
    """Rail (w, v, phi at offsets ow, ov, ophi of ``rail``) on the slab's rail seat at lateral sig * b."""
    ws = X[i, slab + LW] + sig * b * X[i, slab + LPHI]
    vws = V[i, slab + LW] + sig * b * V[i, slab + LPHI]
    fz = -kz * (X[i, rail + ow] - ws) - cz * (V[i, rail + ow] - vws)
    fy = -ky * (X[i, rail + ov] - X[i, slab + LV]) - cy * (V[i, rail + ov] - V[i, slab + LV])
    mx = -kr * (X[i, rail + ophi] - X[i, slab + LPHI])
    F[i, rail + ow] += fz
    F[i, rail + ov] += fy
    F[i, rail + ophi] += mx
    F[i, slab + LW] -= fz
    F[i, slab + LV] -= fy
    F[i, slab + LPHI] -= mx + sig * b * fz


@ti.func
def track_forces(tp: ti.template(), X: ti.template(), V: ti.template(), F: ti.template(), i, head):
    """Internal forces of the window and of the free-field cross-section, added to F.

    One pass over the window's logical slots j (rear to front); parameters are loaded once."""
    n = ti.cast(tp[TP["n_nodes"]], ti.i32)
    s = tp[TP["fastener_spacing_m"]]
    E = tp[TP["rail_young_Pa"]]
    EIv = E * tp[TP["rail_I_vertical_m4"]]
    EIl = E * tp[TP["rail_I_lateral_m4"]]
    kt_rail = tp[TP["rail_shear_modulus_Pa"]] * tp[TP["rail_torsion_J_m4"]] / s
    kfz = tp[TP["fastener_vertical_N_per_m"]]
    cfz = tp[TP["fastener_vertical_Ns_per_m"]]
    kfy = tp[TP["fastener_lateral_N_per_m"]]
    cfy = tp[TP["fastener_lateral_Ns_per_m"]]
    kfr = tp[TP["fastener_roll_Nm_per_rad"]]
    bseat = tp[TP["rail_seat_half_span_m"]]
    kmz = tp[TP["mortar_vertical_N_per_m"]]
    cmz = tp[TP["mortar_vertical_Ns_per_m"]]
    kmy = tp[TP["mortar_lateral_N_per_m"]]
    cmy = tp[TP["mortar_lateral_Ns_per_m"]]
    wm = tp[TP["mortar_width_m"]]
    ksz = tp[TP["subgrade_vertical_N_per_m"]]
    csz = tp[TP["subgrade_vertical_Ns_per_m"]]
    ksy = tp[TP["subgrade_lateral_N_per_m"]]
    csy = tp[TP["subgrade_lateral_Ns_per_m"]]
    wsg = tp[TP["subgrade_width_m"]]
    EIs = tp[TP["slab_bending_EI_Nm2"]] / (s * s * s)
    kts = tp[TP["slab_torsion_GJ_Nm2"]] / s
    EIb = tp[TP["base_bending_EI_Nm2"]] / (s * s * s)
    ktb = tp[TP["base_torsion_GJ_Nm2"]] / s
    o_rail = FF_END
    o_slab = FF_END + 2 * n * RAIL_NODE_DOF
    o_base = o_slab + n * LAYER_NODE_DOF
    p_prev = -1
    p_prev2 = -1
    p = head
    for j in range(n):
        if j > 0:
            p_prev2 = p_prev
            p_prev = p
            p = p + 1
            if p >= n:
                p -= n
        sl = o_slab + p * LAYER_NODE_DOF
        bs = o_base + p * LAYER_NODE_DOF
        for side in range(2):
            sig = 1.0 - 2.0 * side
            r = o_rail + (side * n + p) * RAIL_NODE_DOF
            if j > 0:
                ra = o_rail + (side * n + p_prev) * RAIL_NODE_DOF
                beam_element(X, V, F, i, ra, r, RW, RTW, EIv, s)
                beam_element(X, V, F, i, ra, r, RV, RTV, EIl, s)
                m = kt_rail * (X[i, r + RPHI] - X[i, ra + RPHI])
                F[i, ra + RPHI] += m
                F[i, r + RPHI] -= m
            fastener(X, V, F, i, r, sl, sig, bseat, kfz, cfz, kfy, cfy, kfr, RW, RV, RPHI)
        layer_between(X, V, F, i, sl, bs, kmz, cmz, kmy, cmy, wm)
        layer_between(X, V, F, i, bs, -1, ksz, csz, ksy, csy, wsg)
        if j > 0:
            a = o_slab + p_prev * LAYER_NODE_DOF
            m = kts * (X[i, sl + LPHI] - X[i, a + LPHI])
            F[i, a + LPHI] += m
            F[i, sl + LPHI] -= m
            a = o_base + p_prev * LAYER_NODE_DOF
            m = ktb * (X[i, bs + LPHI] - X[i, a + LPHI])
            F[i, a + LPHI] += m
            F[i, bs + LPHI] -= m
        if j > 1:
            # bending of slab and base: moment at the middle node (prev) of (prev2, prev, p)
            for L in ti.static(range(2)):
                o = o_slab
                k = EIs
                if ti.static(L == 1):
                    o = o_base
                    k = EIb
                a = o + p_prev2 * LAYER_NODE_DOF
                b = o + p_prev * LAYER_NODE_DOF
                c = o + p * LAYER_NODE_DOF
                mom = k * (X[i, a + LW] - 2.0 * X[i, b + LW] + X[i, c + LW])
                F[i, a + LW] -= mom
                F[i, b + LW] += 2.0 * mom
                F[i, c + LW] -= mom
    # free-field cross-section: the same fasteners and layers, no longitudinal coupling; its rail
    # groups are (v, w, phi)
    ffs = FREE_FIELD + FF_SLAB
    ffb = FREE_FIELD + FF_BASE
    for side in range(2):
        sig = 1.0 - 2.0 * side
        fastener(X, V, F, i, FREE_FIELD + FF_RAIL_L + 3 * side, ffs, sig, bseat, kfz, cfz, kfy, cfy, kfr, 1, 0, 2)
    layer_between(X, V, F, i, ffs, ffb, kmz, cmz, kmy, cmy, wm)
    layer_between(X, V, F, i, ffb, -1, ksz, csz, ksy, csy, wsg)
