"""The tracked contact search's certificate: the local-vertical gap is concave over a window.

Wheel sample k's trace point (kernels.contact.scan_sample; seed Eqs. 1-2) lies at (px_k, pz_k)
in the rail's local frame, and its local-vertical gap is g_k = f(px_k) - pz_k, f the rail's
cubic Hermite. If every second difference g_{k+1} - 2 g_k + g_{k-1} inside a window is <= 0,
the samples' gaps are a concave sequence there: its penetrating samples (g > 0) are one run, one
zone, and beyond the samples ranked the gaps fall at least linearly,
g_{b+j} <= g_b + j (g_b - g_{b-1}) (with a bound B <= 0 on the second differences, by
B j (j + 1) / 2 more). :func:`window_concavity` bounds those second differences
from above, exactly in the sense of the samples the kernels evaluate (no continuous profile
enters): with Taylor's theorem for f (C1, piecewise cubic),

    D2 g_k <= f'(px_k) D2 px_k - D2 pz_k + 1/2 max f'' (dpx_+^2 + dpx_-^2),

and with r = r0 + h_k, rho = N / D (yaw l_x, roll and cant through l_y, l_z, cos g, sin g)
split into its yaw-free part (l_z / D, -l_y / D) and e_y(t), e_z(t) = O(l_x^2),

    D2 px_k = c_px D2 h_k + sigma cos g D2(r e_y) + sin g D2(r e_z),   c_px = (sigma l_z cos g - l_y sin g) / D,
    D2 pz_k = c_pz D2 h_k - sigma sin g D2(r e_y) + cos g D2(r e_z),   c_pz = (-sigma l_z sin g - l_y cos g) / D,

(sigma: the wheel's side, +1 left, -1 right) so D2 g_k <= c_k D2 h_k + (|f'| cos g + sin g) R_y + (|f'| sin g
+ cos g) R_z + 1/2 max f'' (dpx_+^2 + dpx_-^2) with c_k = f' c_px - c_pz and R the bounds on
|D2(r e)| from the product rule D2(ab) = a D2 b + b D2 a + D+a D+b + D-a D-b and Taylor for e(t):
|D2(r e)| <= r_max (E1 |D2 t| + E2 max|D t|^2) + E0 |D2 h| + 2 max|D h| E1 max|D t|, E0, E1,
E2 the bounds on |e|, |e'|, |e''| for |t| up to the window's largest wheel slope. Every
profile quantity is its maximum (kernels.window_bounds' sparse tables) over the window, or for
the first and the last term over a block of CONCAVITY_BLOCK centres (concave_run); the pieces
are maximised one by one, which bounds their sum's maximum.

The profile maxima depend on the window and on where its trace points lie on the rail, not on the
pose itself: :func:`window_maxima` takes them once, when a full scan sets the warm window, over the
rail cells the trace points may reach while the window stays warm (the motion bound of
kernels.contact.warm_window: every trace point within ``motion`` of where it lay then), and keeps
them in the window's record; :func:`window_concavity` forms the bound at each step from those and
the pose's own terms.
"""

import taichi as ti

from kernels.contact_tables import CB, CERT_BLOCKS, N_CERT_BLOCK, PF, PI, WF
from kernels.window_bounds import (N_RAIL_CHANNELS, N_WHEEL_CHANNELS, R_F1_ABS, R_F2_MAX, W_D2H, W_D2H_ABS,
                                   W_D2SLOPE_ABS, W_DH_ABS, W_DSLOPE_ABS, W_SLOPE_ABS)

#: the least s^2 = 1 - l_x^2 (1 + t^2) (s: the square root in the trace point's yaw terms) the
#: bound is formed for (below it the certificate is refused)
S_SQUARED_MIN = 0.25
#: second differences bounded together (window_concavity): each block of this many centres gets
#: its own wheel and rail maxima
CONCAVITY_BLOCK = 8


@ti.func
def range_max(tf: ti.template(), off, n, n_ch, ch, i0, i1):
    """Maximum of channel ``ch`` over entries [i0, i1] of the sparse table at tf[off]
    (kernels.window_bounds.sparse_max_table; i0 <= i1 inside [0, n))."""
    length = i1 - i0 + 1
    j = 0
    span = 1
    while 2 * span <= length:
        span *= 2
        j += 1
    a = tf[off + ((j * n) + i0) * n_ch + ch]
    b = tf[off + ((j * n) + i1 - span + 1) * n_ch + ch]
    return ti.max(a, b)


@ti.func
def rail_cells(tf: ti.template(), tin: ti.template(), x_lo, x_hi):
    """The rail cells (kernels.window_bounds.rail_channels) that hold the rail local span [x_lo, x_hi]."""
    nr = tin[PI["n_rail"]]
    rx0 = tf[PF["rail_x0"]]
    rdx = tf[PF["rail_dx"]]
    i0 = ti.min(ti.max(ti.cast(ti.floor((x_lo - rx0) / rdx), ti.i32), 0), nr - 2)
    i1 = ti.min(ti.max(ti.cast(ti.floor((x_hi - rx0) / rdx), ti.i32), 0), nr - 2)
    return i0, i1


@ti.func
def trace_span(px_mid, k_mid, j_lo, j_hi, d_min, d_max):
    """Where the trace points (rail local x) of samples j_lo .. j_hi lie, from that of sample k_mid
    and the bounds d_min, d_max on the spacing of consecutive ones (j_lo <= j_hi)."""
    x_lo = px_mid + (j_lo - k_mid) * d_max
    if j_lo >= k_mid:
        x_lo = px_mid + (j_lo - k_mid) * d_min
    x_hi = px_mid + (j_hi - k_mid) * d_min
    if j_hi >= k_mid:
        x_hi = px_mid + (j_hi - k_mid) * d_max
    return x_lo, x_hi


@ti.func
def wheel_window_maxima(tf: ti.template(), tin: ti.template(), k_from, k_last):
    """The window's wheel maxima: |D2 h|, |D2 slope| over the centres, |slope| over the samples,
    |D slope|, |D h| over the pairs (one call site in a loop: Taichi inlines every call, and each
    adds front-end time)."""
    wide = ti.Vector([0.0] * 5)
    for q in range(5):
        ch, i0, i1 = W_D2H_ABS, k_from + 1, k_last - 1
        if q == 1:
            ch = W_D2SLOPE_ABS
        elif q == 2:
            ch, i0, i1 = W_SLOPE_ABS, k_from, k_last
        elif q == 3:
            ch, i0 = W_DSLOPE_ABS, k_from
        elif q == 4:
            ch, i0 = W_DH_ABS, k_from
        wide[q] = range_max(tf, tin[PI["w_rmq"]], tin[PI["n_wheel"]], N_WHEEL_CHANNELS, ch, i0, i1)
    return wide


@ti.func
def pose_terms(tf: ti.template(), wide, sigma, lx, ly, lz, cg, sg):
    """The pose's terms of the bound (module docstring) from the window's wheel maxima ``wide``:
    whether they are formed (s^2 >= S_SQUARED_MIN over the window's slopes), 1 / D, |l_z|, |sin g|, the
    bounds R_y, R_z on the yaw terms' second differences, E0y, E0z, the trace points' spacing
    bounds d_min, d_max along the rail and the main coefficient c_mid."""
    d2h_abs, d2t, t_max, dt, dh = wide[0], wide[1], wide[2], wide[3], wide[4]
    h = tf[PF["wheel_dx"]]
    r_max = tf[PF["wheel_radius_max"]]
    lx2 = lx * lx
    inv_D = 1.0 / (1.0 - lx2)
    alz = ti.abs(lz)
    asg = ti.abs(sg)
    s2_min = 1.0 - lx2 * (1.0 + t_max * t_max)
    formed = s2_min >= S_SQUARED_MIN
    s2_min = ti.max(s2_min, S_SQUARED_MIN)
    s_min = ti.sqrt(s2_min)
    yaw_root = lx2 * (1.0 + t_max * t_max) / (1.0 + s_min)        # >= |s - 1|
    yaw_curv = lx2 / s_min + lx2 * lx2 * t_max * t_max / (s2_min * s_min)   # >= |s''|
    e0y = (alz * yaw_root + t_max * lx2 * ly) * inv_D
    e1y = (alz * lx2 * t_max / s_min + lx2 * ly) * inv_D
    e2y = alz * yaw_curv * inv_D
    e0z = (ly * yaw_root + t_max * lx2 * alz) * inv_D
    e1z = (ly * lx2 * t_max / s_min + lx2 * alz) * inv_D
    e2z = ly * yaw_curv * inv_D
    ry = r_max * (e1y * d2t + e2y * dt * dt) + e0y * d2h_abs + 2.0 * dh * e1y * dt
    rz = r_max * (e1z * d2t + e2z * dt * dt) + e0z * d2h_abs + 2.0 * dh * e1z * dt
    # the trace points' spacing along the rail: h (cos g l_y + s sin g l_z) + D h c_px + error
    spacing = h * (cg * ly + sigma * sg * lz)
    spacing_err = (dh * (cg * alz + asg * ly) * inv_D + cg * (dh * e0y + r_max * e1y * dt)
                   + asg * (dh * e0z + r_max * e1z * dt))
    c_mid = (sigma * lz * sg + ly * cg) * inv_D
    return formed, inv_D, alz, asg, ry, rz, e0y, e0z, spacing - spacing_err, spacing + spacing_err, c_mid


@ti.func
def window_maxima(tf: ti.template(), tin: ti.template(), warm: ti.template(), i_case, side, k_from, k_last,
                  k_ref, px_ref, motion, sweep, sigma, lx, ly, lz, cg, sg):
    """Record the certificate's profile maxima for the warm window [k_from, k_last] just set in
    ``warm[i_case, side]`` (kernels.contact_tables.WARM_FIELDS), at the pose of its full scan:
    the window's wheel maxima, and per block of CONCAVITY_BLOCK centres (CERT_BLOCK_FIELDS) the
    wheel's, and the rail's over the cells its trace points may reach while they stay within
    ``motion`` of where they lie now (trace_span from sample k_ref's, px_ref, with this pose's
    spacing bounds), and within ``motion`` + ``sweep`` for the penetration lines' feet. No
    certificate (0 blocks) where this pose's terms are not formed or the window has more than
    CERT_BLOCKS blocks."""
    nw = tin[PI["n_wheel"]]
    nr = tin[PI["n_rail"]]
    rx0 = tf[PF["rail_x0"]]
    rx1 = rx0 + (nr - 1) * tf[PF["rail_dx"]]
    wide = wheel_window_maxima(tf, tin, k_from, k_last)
    for q in ti.static(range(5)):
        warm[i_case, side, WF["cert_d2h_abs"] + q] = wide[q]
    formed, _D, _alz, _asg, _ry, _rz, _e0y, _e0z, d_min, d_max, _c = pose_terms(tf, wide, sigma, lx, ly, lz, cg, sg)
    n_blocks = (k_last - k_from - 2) // CONCAVITY_BLOCK + 1
    if not formed or d_min <= 0.0 or n_blocks > CERT_BLOCKS or k_last < k_from + 2:
        n_blocks = 0
    warm[i_case, side, WF["cert_blocks"]] = n_blocks
    for blk in range(n_blocks):
        c_lo = k_from + 1 + blk * CONCAVITY_BLOCK
        c_hi = ti.min(c_lo + CONCAVITY_BLOCK - 1, k_last - 1)
        x_lo, x_hi = trace_span(px_ref, k_ref, c_lo - 1, c_hi + 1, d_min, d_max)
        i0, i1 = rail_cells(tf, tin, x_lo - motion, x_hi + motion)
        j0, j1 = rail_cells(tf, tin, x_lo - motion - sweep, x_hi + motion + sweep)
        o = WF["cert_block0"] + blk * N_CERT_BLOCK
        for q in range(5):
            off, n, n_ch, ch, a0, a1 = tin[PI["r_rmq"]], nr - 1, N_RAIL_CHANNELS, R_F2_MAX, i0, i1
            slot = CB["f2_max"]
            if q == 1:
                ch, slot = R_F1_ABS, CB["f1_max"]
            elif q == 2:
                ch, a0, a1, slot = R_F1_ABS, j0, j1, CB["f1_swept_max"]
            elif q == 3:
                off, n, n_ch, ch, a0, a1 = tin[PI["w_rmq"]], nw, N_WHEEL_CHANNELS, W_D2H, c_lo, c_hi
                slot = CB["d2h_max"]
            elif q == 4:
                off, n, n_ch, ch, a0, a1 = tin[PI["w_rmq"]], nw, N_WHEEL_CHANNELS, W_SLOPE_ABS, c_lo - 1, c_hi + 1
                slot = CB["slope_max"]
            warm[i_case, side, o + slot] = range_max(tf, off, n, n_ch, ch, a0, a1)
        if not (x_lo - motion - sweep > rx0 and x_hi + motion + sweep < rx1):
            warm[i_case, side, o + CB["f2_max"]] = 1.0e30        # no certificate for the block
        t_blk = warm[i_case, side, o + CB["slope_max"]]
        warm[i_case, side, o + CB["slope_inv_q"]] = 1.0 / ti.sqrt(1.0 + t_blk * t_blk)


@ti.func
def concave_run(warm: ti.template(), i_case, side, n_blocks, k_from, k_last, k_mid, d_min, d_max, c_mid, c_dev1,
                asg, cg, ry, rz):
    """window_concavity's bound per block of CONCAVITY_BLOCK centres (the block's own wheel and rail
    maxima, window_maxima's; c_dev1 |f'| bounds how far the main coefficient may deviate from
    c_mid) and the run of consecutive blocks at or below 0 around the block of centre k_mid: the
    run's largest bound (1e30 where k_mid's block is above 0), its first and last centre."""
    blk_mid = (k_mid - k_from - 1) // CONCAVITY_BLOCK
    run_lo = 0
    run_hi = n_blocks - 1
    run_max = -1.0e30
    for blk in range(n_blocks):
        o = WF["cert_block0"] + blk * N_CERT_BLOCK
        f2_max = warm[i_case, side, o + CB["f2_max"]]
        f1_max = warm[i_case, side, o + CB["f1_max"]]
        d2h_max = warm[i_case, side, o + CB["d2h_max"]]
        c_dev = f1_max * c_dev1
        main = d2h_max * (c_mid - c_dev)
        if d2h_max > 0.0:
            main = d2h_max * (c_mid + c_dev)
        rail = f2_max * d_min * d_min
        if f2_max > 0.0:
            rail = f2_max * d_max * d_max
        b_blk = main + rail + (f1_max * cg + asg) * ry + (f1_max * asg + cg) * rz
        if c_mid - c_dev <= 0.0:
            b_blk = 1.0e30
        if b_blk > 0.0 and blk < blk_mid:
            run_lo = blk + 1               # the run starts after this block
            run_max = -1.0e30
        elif b_blk > 0.0:
            run_hi = blk - 1               # and ends before this one
            break
        else:
            run_max = ti.max(run_max, b_blk)
    if run_hi < blk_mid:
        run_max = 1.0e30
    return (run_max, k_from + 1 + run_lo * CONCAVITY_BLOCK,
            ti.min(k_from + CONCAVITY_BLOCK * (run_hi + 1), k_last - 1))


@ti.func
def window_concavity(tf: ti.template(), tin: ti.template(), warm: ti.template(), i_case, side, k_from, k_last,
                     k_mid, sigma, lx, ly, lz, cg, sg):
    """An upper bound on g_{k+1} - 2 g_k + g_{k-1} for k_from < k < k_last (module docstring), from
    the profile maxima window_maxima recorded with the warm window in ``warm[i_case, side]``, valid
    while the window is warm (its trace points within ``motion`` of where they lay); [k_from,
    k_last] must be that window. The bound is 1e30 where it is not formed (no certificate
    recorded, the yaw terms' root too small, the trace points not strictly increasing along the
    window, or k_mid's block reaching, widened by ``motion`` and ``sweep``, beyond the rail's
    samples).

    The window's centres k are bounded in blocks of CONCAVITY_BLOCK, each with the wheel's and the
    rail's maxima over its own samples (concave_run), so that a wheel arc and a rail arc far apart
    along the window are not paired; the small yaw terms and the spacing bounds use the window's
    maxima. The bound returned is that of the run of blocks at or below 0 around centre k_mid,
    with the run's first and last sample (its centres' neighbours; the whole window where every
    block is concave): a window reaching the flange root may still be concave around a tread
    zone. Also returned, the pose's terms of the penetration lines' rates (block_rate)."""
    wide = ti.Vector([0.0] * 5)
    for q in ti.static(range(5)):
        wide[q] = warm[i_case, side, WF["cert_d2h_abs"] + q]
    n_blocks = ti.cast(warm[i_case, side, WF["cert_blocks"]], ti.i32)
    bound = 1.0e30
    c_first = k_from + 1
    c_last = k_last - 1
    formed, inv_D, alz, asg, ry, rz, e0y, e0z, d_min, d_max, c_mid = pose_terms(tf, wide, sigma, lx, ly, lz, cg, sg)
    terms = ti.Vector([alz * inv_D + e0y, ly * inv_D - e0z, cg, asg, ly, alz])
    if formed and n_blocks > 0 and d_min > 0.0 and c_mid > 0.0:
        bound, c_first, c_last = concave_run(warm, i_case, side, n_blocks, k_from, k_last, k_mid, d_min, d_max,
                                             c_mid, (alz * cg + ly * asg) * inv_D, asg, cg, ry, rz)
    return bound, c_first - 1, c_last + 1, terms


@ti.func
def line_rates(terms, s_max, t_max, inv_q):
    """The least rates at which the vertical and the normal line of a sample enter the rail
    (h'(lam) >= rate, h as in kernels.contact.normal_penetration_bound), for samples of |wheel
    slope| <= t_max (inv_q = 1 / sqrt(1 + t_max^2)) whose lines' feet lie where the rail's |slope|
    <= s_max, from the pose terms window_concavity returns: a sample lying g > 0 under the rail
    penetrates it by at most g / rate along either.

    The vertical line (sin g, cos g) enters at cos g - S |sin g|, S the rail's largest |slope|
    there; the wheel normal u = (u_x, u_z) (kernels.contact.normal_metric) has
    |u_x| <= cos g (|l_z| / D + E0y + T l_y / sqrt(1 + T^2)) + |sin g| and
    u_z >= cos g (l_y / D - E0z - T |l_z|) / sqrt(1 + T^2) - |sin g| (|l_z| / D + E0y + T l_y),
    T the largest |wheel slope|, and enters at u_z - S |u_x|."""
    a_y, a_z, cg, asg, ly, alz = terms[0], terms[1], terms[2], terms[3], terms[4], terms[5]
    ny_max = a_y + t_max * ly
    ux_max = cg * (a_y + t_max * ly * inv_q) + asg
    uz_min = cg * (a_z - t_max * alz) * inv_q - asg * ny_max
    return ti.max(cg - s_max * asg, 0.0), ti.max(uz_min - s_max * ux_max, 0.0)


@ti.func
def block_rate(warm: ti.template(), i_case, side, k_from, k, model, terms):
    """The least rate at which the model's penetration line (vertical for Models 1-2, normal
    otherwise) of window sample k enters the rail (line_rates), from the maxima of k's certificate
    block (window_maxima: its samples' |slope|, and the rail's |slope| where their lines' feet may
    lie within the sweep)."""
    n_blocks = ti.cast(warm[i_case, side, WF["cert_blocks"]], ti.i32)
    blk = ti.min(ti.max((k - k_from - 1) // CONCAVITY_BLOCK, 0), n_blocks - 1)
    o = WF["cert_block0"] + blk * N_CERT_BLOCK
    rate_v, rate_n = line_rates(terms, warm[i_case, side, o + CB["f1_swept_max"]],
                                warm[i_case, side, o + CB["slope_max"]], warm[i_case, side, o + CB["slope_inv_q"]])
    rate = rate_v
    if model >= 3:
        rate = rate_n
    return rate
