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

from kernels.layout import (FF_BASE, FF_SLAB, FREE_FIELD, LPHI, LV, LW, RAIL_NODE_DOF, RPHI, RTV, RTW, RV, RW, TP,
                            base_offset, free_field_rail_offset, rail_offset, slab_offset)

#: the state-vector layout of kernels.layout: the very same functions, compiled for the kernels
rail_dof = ti.func(rail_offset)
slab_dof = ti.func(slab_offset)
base_dof = ti.func(base_offset)
free_field_rail_dof = ti.func(free_field_rail_offset)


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
    ff = free_field_rail_dof(side)       # a (v, w, phi) group
    return (w + X[i, ff + LW], v + X[i, ff + LV], phi + X[i, ff + LPHI],
            dw + V[i, ff + LW], dv + V[i, ff + LV], dphi + V[i, ff + LPHI])


@ti.func
def add_rail_load(tp: ti.template(), F: ti.template(), i, side, head, x_rear, x, fy, fz, mx):
    """Point load (lateral fy, vertical fz, torsional mx) at x on a rail, by shape functions (Eq. 20)."""
    s = tp[TP["fastener_spacing_m"]]
    a, b, n1, n2, n3, n4, xi = element_at(tp, side, head, x_rear, x)
    F[i, a + RW] = F[i, a + RW] + n1 * fz
    F[i, a + RTW] = F[i, a + RTW] + s * n2 * fz
    F[i, b + RW] = F[i, b + RW] + n3 * fz
    F[i, b + RTW] = F[i, b + RTW] + s * n4 * fz
    F[i, a + RV] = F[i, a + RV] + n1 * fy
    F[i, a + RTV] = F[i, a + RTV] + s * n2 * fy
    F[i, b + RV] = F[i, b + RV] + n3 * fy
    F[i, b + RTV] = F[i, b + RTV] + s * n4 * fy
    F[i, a + RPHI] = F[i, a + RPHI] + (1.0 - xi) * mx
    F[i, b + RPHI] = F[i, b + RPHI] + xi * mx


# ------------------------------------------------------------------------------ force laws
@ti.func
def fastener_law(w, v, phi, dw, dv, xs, vs, sig, fp):
    """Fastener: vertical and lateral spring-dampers and a roll spring between a rail (vertical w,
    lateral v, roll phi; rates dw, dv) and the slab's rail seat at lateral sig * b (slab group
    (v, w, phi) xs, rates vs); fp = (k_z, c_z, k_y, c_y, k_roll, b) (module docstring).

    Returns the force on the rail (fz, fy), its roll moment mx, and the roll moment the slab
    receives with the opposite sign, mx + sig b fz (the vertical force acts at the seat)."""
    b = fp[5]
    ws = xs[LW] + sig * b * xs[LPHI]
    vws = vs[LW] + sig * b * vs[LPHI]
    fz = -fp[0] * (w - ws) - fp[1] * (dw - vws)
    fy = -fp[2] * (v - xs[LV]) - fp[3] * (dv - vs[LV])
    mx = -fp[4] * (phi - xs[LPHI])
    return fz, fy, mx, mx + sig * b * fz


@ti.func
def layer_forces(dx, dv, kv, cv, kl, cl, width):
    """Lateral force, vertical force and roll moment of a distributed spring-damper layer (CA
    mortar, subgrade) for the relative (v, w, phi) displacement dx and velocity dv of its upper
    side; roll stiffness of a layer of width W: k_v W^2 / 12 (module docstring)."""
    r2 = width * width / 12.0
    return (-kl * dx[LV] - cl * dv[LV], -kv * dx[LW] - cv * dv[LW], -(kv * dx[LPHI] + cv * dv[LPHI]) * r2)


@ti.func
def beam_end_forces(ua, ta, ub, tb, EI, s):
    """End forces of a Hermite beam element (f1, f2 at a; f3, f4 at b) for end deflections u and
    slopes t: F = K_e u, K_e = EI / s^3 [[12, 6, -12, 6], [6, 4, -6, 2], ...] in (u, s t)."""
    k = EI / (s * s * s)
    tas = ta * s
    tbs = tb * s
    f1 = k * (12.0 * ua + 6.0 * tas - 12.0 * ub + 6.0 * tbs)
    f2 = k * (6.0 * ua + 4.0 * tas - 6.0 * ub + 2.0 * tbs)
    f4 = k * (6.0 * ua + 2.0 * tas - 6.0 * ub + 4.0 * tbs)
    return f1, f2, -f1, f4


# ------------------------------------------------------------------------------ node groups
@ti.func
def load_rail_node(A: ti.template(), i, r):
    """The (w, w', v, v', phi) group at offset r of row i of A."""
    return ti.Vector([A[i, r + RW], A[i, r + RTW], A[i, r + RV], A[i, r + RTV], A[i, r + RPHI]])


@ti.func
def load_layer_node(A: ti.template(), i, o):
    """The (v, w, phi) group at offset o of row i of A (slab, base and free-field groups)."""
    return ti.Vector([A[i, o + LV], A[i, o + LW], A[i, o + LPHI]])


@ti.func
def store_node(F: ti.template(), i, n, q, f_rail_l, f_rail_r, f_slab, f_base):
    """Write the finished forces of window node q (all but the slab and base vertical ones)."""
    for side in ti.static(range(2)):
        r = rail_dof(n, side, q)
        fr = f_rail_l
        if ti.static(side == 1):
            fr = f_rail_r
        for d in ti.static(range(RAIL_NODE_DOF)):
            F[i, r + d] = fr[d]
    sl = slab_dof(n, q)
    bs = base_dof(n, q)
    F[i, sl + LV] = f_slab[LV]
    F[i, sl + LPHI] = f_slab[LPHI]
    F[i, bs + LV] = f_base[LV]
    F[i, bs + LPHI] = f_base[LPHI]


# ------------------------------------------------------------------------------ window stages
@ti.func
def rail_element(g_prev, f_node, x_prev, x_node, EIv, EIl, kt_rail, s):
    """Rail element (prev, p): vertical and lateral Hermite bending, linear torsion; its end
    forces taken off the force groups of prev (g_prev) and p (f_node), which it returns."""
    for plane in ti.static(range(2)):
        dw = ti.static(RW if plane == 0 else RV)
        dt = ti.static(RTW if plane == 0 else RTV)
        EI = EIv
        if ti.static(plane == 1):
            EI = EIl
        f1, f2, f3, f4 = beam_end_forces(x_prev[dw], x_prev[dt], x_node[dw], x_node[dt], EI, s)
        g_prev[dw] -= f1
        g_prev[dt] -= f2 * s
        f_node[dw] -= f3
        f_node[dt] -= f4 * s
    m = kt_rail * (x_node[RPHI] - x_prev[RPHI])
    g_prev[RPHI] += m
    f_node[RPHI] -= m
    return g_prev, f_node


@ti.func
def rail_node(X: ti.template(), V: ti.template(), F: ti.template(), i, r, j, sig, g_prev, x_prev, xs, vs, fs,
              EIv, EIl, kt_rail, s, fp):
    """One rail at window node p (DOFs from r): element (prev, p) unless p is the rear node, then
    p's fastener on the slab's rail seat at lateral sig * b. Returns p's displacements, p's forces
    so far, prev's forces and the slab node's forces."""
    xr = load_rail_node(X, i, r)
    vr = load_rail_node(V, i, r)
    fr = load_rail_node(F, i, r)
    if j > 0:
        g_prev, fr = rail_element(g_prev, fr, x_prev, xr, EIv, EIl, kt_rail, s)
    fz, fy, mx, m_seat = fastener_law(xr[RW], xr[RV], xr[RPHI], vr[RW], vr[RV], xs, vs, sig, fp)
    fr[RW] += fz
    fr[RV] += fy
    fr[RPHI] += mx
    fs[LW] -= fz
    fs[LV] -= fy
    fs[LPHI] -= m_seat
    return xr, fr, g_prev, fs


@ti.func
def layer_torsion(g_prev, f_node, x_prev, x_node, kt):
    """Torsion (k_t = GJ / s) between consecutive slab or base nodes prev and p."""
    m = kt * (x_node[LPHI] - x_prev[LPHI])
    g_prev[LPHI] += m
    f_node[LPHI] -= m
    return g_prev, f_node


@ti.func
def free_field_forces(X: ti.template(), V: ti.template(), F: ti.template(), i, fp, kmz, cmz, kmy, cmy, wm,
                      ksz, csz, ksy, csy, wsg):
    """The free-field cross-section: the same fastener and layer laws as a window node, no
    longitudinal coupling; its rail groups are (v, w, phi)."""
    ffs = FREE_FIELD + FF_SLAB
    ffb = FREE_FIELD + FF_BASE
    xs = load_layer_node(X, i, ffs)
    vs = load_layer_node(V, i, ffs)
    for side in range(2):
        sig = 1.0 - 2.0 * side
        r = free_field_rail_dof(side)
        fz, fy, mx, m_seat = fastener_law(X[i, r + LW], X[i, r + LV], X[i, r + LPHI], V[i, r + LW],
                                          V[i, r + LV], xs, vs, sig, fp)
        F[i, r + LW] = F[i, r + LW] + fz
        F[i, r + LV] = F[i, r + LV] + fy
        F[i, r + LPHI] = F[i, r + LPHI] + mx
        F[i, ffs + LW] = F[i, ffs + LW] - fz
        F[i, ffs + LV] = F[i, ffs + LV] - fy
        F[i, ffs + LPHI] = F[i, ffs + LPHI] - m_seat
    xb = load_layer_node(X, i, ffb)
    vb = load_layer_node(V, i, ffb)
    fv, fw, mp = layer_forces(xs - xb, vs - vb, kmz, cmz, kmy, cmy, wm)       # CA mortar
    F[i, ffs + LV] = F[i, ffs + LV] + fv
    F[i, ffs + LW] = F[i, ffs + LW] + fw
    F[i, ffs + LPHI] = F[i, ffs + LPHI] + mp
    F[i, ffb + LV] = F[i, ffb + LV] - fv
    F[i, ffb + LW] = F[i, ffb + LW] - fw
    F[i, ffb + LPHI] = F[i, ffb + LPHI] - mp
    fv, fw, mp = layer_forces(xb, vb, ksz, csz, ksy, csy, wsg)                # subgrade
    F[i, ffb + LV] = F[i, ffb + LV] + fv
    F[i, ffb + LW] = F[i, ffb + LW] + fw
    F[i, ffb + LPHI] = F[i, ffb + LPHI] + mp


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
    fp = ti.Vector([tp[TP["fastener_vertical_N_per_m"]], tp[TP["fastener_vertical_Ns_per_m"]],
                    tp[TP["fastener_lateral_N_per_m"]], tp[TP["fastener_lateral_Ns_per_m"]],
                    tp[TP["fastener_roll_Nm_per_rad"]], tp[TP["rail_seat_half_span_m"]]])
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
    # One sweep rear to front. The forces of node p are summed in registers (loaded from F on
    # first touch, stored once complete) in exactly the order of a DOF-by-DOF accumulation in F:
    # element (prev, p) first, then p's fastener and layers; p's own rail, roll and lateral DOFs
    # are complete after element (p, next), the vertical DOFs of slab and base after the bending
    # stencil (p, next, next2).
    zero5 = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0])
    zero3 = ti.Vector([0.0, 0.0, 0.0])
    f_rail_l = zero5        # rail force accumulators of node p (w, w', v, v', phi)
    f_rail_r = zero5
    g_rail_l = zero5        # ... of node prev
    g_rail_r = zero5
    g_slab = zero3
    g_base = zero3
    x_rail_l = zero5        # displacements of node prev
    x_rail_r = zero5
    x_slab = zero3
    x_base = zero3
    w2_slab = 0.0           # vertical slab / base force and displacement of node prev2
    w2_base = 0.0
    xw2_slab = 0.0
    xw2_base = 0.0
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
        sl = slab_dof(n, p)
        bs = base_dof(n, p)
        xs = load_layer_node(X, i, sl)
        vs = load_layer_node(V, i, sl)
        xb = load_layer_node(X, i, bs)
        vb = load_layer_node(V, i, bs)
        fs = load_layer_node(F, i, sl)
        fb = load_layer_node(F, i, bs)
        # both rails: element (prev, p), then p's fastener on the rail seat at lateral +b (left), -b
        x_new_l, f_rail_l, g_rail_l, fs = rail_node(X, V, F, i, rail_dof(n, 0, p), j, 1.0, g_rail_l, x_rail_l,
                                                    xs, vs, fs, EIv, EIl, kt_rail, s, fp)
        x_new_r, f_rail_r, g_rail_r, fs = rail_node(X, V, F, i, rail_dof(n, 1, p), j, -1.0, g_rail_r, x_rail_r,
                                                    xs, vs, fs, EIv, EIl, kt_rail, s, fp)
        # CA mortar between slab and base, subgrade under the base
        fv, fw, mp = layer_forces(xs - xb, vs - vb, kmz, cmz, kmy, cmy, wm)
        fs[LV] += fv
        fs[LW] += fw
        fs[LPHI] += mp
        fb[LV] -= fv
        fb[LW] -= fw
        fb[LPHI] -= mp
        fv, fw, mp = layer_forces(xb, vb, ksz, csz, ksy, csy, wsg)
        fb[LV] += fv
        fb[LW] += fw
        fb[LPHI] += mp
        if j > 0:
            g_slab, fs = layer_torsion(g_slab, fs, x_slab, xs, kts)
            g_base, fb = layer_torsion(g_base, fb, x_base, xb, ktb)
        if j > 1:
            # vertical bending of slab and base (finite differences): the moment at the middle
            # node (prev) of (prev2, prev, p)
            mom = EIs * (xw2_slab - 2.0 * x_slab[LW] + xs[LW])
            w2_slab -= mom
            g_slab[LW] += 2.0 * mom
            fs[LW] -= mom
            mom = EIb * (xw2_base - 2.0 * x_base[LW] + xb[LW])
            w2_base -= mom
            g_base[LW] += 2.0 * mom
            fb[LW] -= mom
            F[i, slab_dof(n, p_prev2) + LW] = w2_slab
            F[i, base_dof(n, p_prev2) + LW] = w2_base
        if j > 0:
            store_node(F, i, n, p_prev, g_rail_l, g_rail_r, g_slab, g_base)
        # shift: p becomes prev, prev becomes prev2
        w2_slab = g_slab[LW]
        w2_base = g_base[LW]
        xw2_slab = x_slab[LW]
        xw2_base = x_base[LW]
        g_rail_l = f_rail_l
        g_rail_r = f_rail_r
        g_slab = fs
        g_base = fb
        x_rail_l = x_new_l
        x_rail_r = x_new_r
        x_slab = xs
        x_base = xb
    store_node(F, i, n, p, g_rail_l, g_rail_r, g_slab, g_base)
    F[i, slab_dof(n, p) + LW] = g_slab[LW]
    F[i, base_dof(n, p) + LW] = g_base[LW]
    F[i, slab_dof(n, p_prev) + LW] = w2_slab
    F[i, base_dof(n, p_prev) + LW] = w2_base
    free_field_forces(X, V, F, i, fp, kmz, cmz, kmy, cmy, wm, ksz, csz, ksy, csy, wsg)
