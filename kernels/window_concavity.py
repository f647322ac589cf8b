"""The tracked contact search's certificate: the local-vertical gap is concave over a window.

Wheel sample k's trace point (kernels.contact.scan_sample; seed Eqs. 1-2) lies at (px_k, pz_k)
in the rail's local frame, and its local-vertical gap is g_k = f(px_k) - pz_k, f the rail's
cubic Hermite. If every second difference g_{k+1} - 2 g_k + g_{k-1} inside a window is <= 0,
the samples' gaps are a concave sequence there: its penetrating samples (g > 0) are one run, one
zone, and beyond the samples ranked the gaps fall at least linearly,
g_{b+j} <= g_b + j (g_b - g_{b-1}). :func:`window_concavity` bounds those second differences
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
"""

import taichi as ti

from kernels.contact_tables import PF, PI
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
def concave_run(tf: ti.template(), tin: ti.template(), k_from, k_last, k_mid, px_mid, d_min, d_max, c_mid, alz,
                asg, ly, cg, D, ry, rz):
    """window_concavity's bound per block of CONCAVITY_BLOCK centres (the block's own wheel and rail
    maxima; the trace points of its samples lie within the spacing bounds d_min, d_max from that of
    sample k_mid, px_mid) and the run of consecutive blocks at or below 0 around the block of centre k_mid:
    the run's largest bound (1e30 where k_mid's block is above 0), its first and last centre."""
    nw = tin[PI["n_wheel"]]
    nr = tin[PI["n_rail"]]
    ow = tin[PI["w_rmq"]]
    orr = tin[PI["r_rmq"]]
    n_blocks = (k_last - k_from - 2) // CONCAVITY_BLOCK + 1
    blk_mid = (k_mid - k_from - 1) // CONCAVITY_BLOCK
    run_lo = 0
    run_hi = n_blocks - 1
    run_max = -1.0e30
    for blk in range(n_blocks):
        c_lo = k_from + 1 + blk * CONCAVITY_BLOCK
        c_hi = ti.min(c_lo + CONCAVITY_BLOCK - 1, k_last - 1)
        x_lo, x_hi = trace_span(px_mid, k_mid, c_lo - 1, c_hi + 1, d_min, d_max)
        i0, i1 = rail_cells(tf, tin, x_lo, x_hi)
        local = ti.Vector([0.0] * 3)     # the block's rail f'' max, |f'| max, wheel D2 h max
        for q in range(3):
            off, n, n_ch, ch, a0, a1 = orr, nr - 1, N_RAIL_CHANNELS, R_F2_MAX, i0, i1
            if q == 1:
                ch = R_F1_ABS
            elif q == 2:
                off, n, n_ch, ch, a0, a1 = ow, nw, N_WHEEL_CHANNELS, W_D2H, c_lo, c_hi
            local[q] = range_max(tf, off, n, n_ch, ch, a0, a1)
        f2_max, f1_max, d2h_max = local[0], local[1], local[2]
        c_dev = f1_max * (alz * cg + ly * asg) / D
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
def window_concavity(tf: ti.template(), tin: ti.template(), k_from, k_last, k_mid, px_mid, sweep, sigma, lx,
                     ly, lz, cg, sg):
    """An upper bound on g_{k+1} - 2 g_k + g_{k-1} for k_from < k < k_last (module docstring) and
    the least rates at which the vertical and the normal line of a window sample enter the rail
    (h'(lam) >= rate, h as in kernels.contact.normal_penetration_bound): a sample lying g > 0 under
    the rail penetrates it by at most g / rate along either, its foot within ``sweep`` of its trace
    point where g / rate <= sweep. px_mid: the trace point of sample k_mid (rail local x). The
    bound is 1e30 where it is not formed (the yaw terms' root too small, the trace points not
    strictly increasing along the window, or those of the run, widened by ``sweep``, not inside the
    rail's samples), a rate 0 where none is positive.

    The window's centres k are bounded in blocks of CONCAVITY_BLOCK, each with the wheel's and the
    rail's maxima over its own samples (concave_run), so that a wheel arc and a rail arc far apart
    along the window are not paired; the small yaw terms and the spacing bounds use the window's
    maxima. The bound returned is that of the run of blocks at or below 0 around centre k_mid,
    with the run's first and last sample (its centres' neighbours; the whole window where every
    block is concave): a window reaching the flange root may still be concave around a tread
    zone. The rates are those of the run's samples.

    Rates: the vertical line (sin g, cos g) enters at cos g - S |sin g|, S the rail's largest
    |slope| there; the wheel normal u = (u_x, u_z) (kernels.contact.normal_metric) has
    |u_x| <= cos g (|l_z| / D + E0y + T l_y / sqrt(1 + T^2)) + |sin g| and
    u_z >= cos g (l_y / D - E0z - T |l_z|) / sqrt(1 + T^2) - |sin g| (|l_z| / D + E0y + T l_y),
    T the window's largest |wheel slope|, and enters at u_z - S |u_x|."""
    nw = tin[PI["n_wheel"]]
    nr = tin[PI["n_rail"]]
    ow = tin[PI["w_rmq"]]
    orr = tin[PI["r_rmq"]]
    h = tf[PF["wheel_dx"]]
    # the window's maxima, from one call site in a loop (Taichi inlines every call: front-end time):
    # |D2 h|, |D2 slope| over the centres, |slope| over the samples, |D slope|, |D h| over the pairs
    wide = ti.Vector([0.0] * 5)
    for q in range(5):
        off, n, n_ch, ch, i0, i1 = ow, nw, N_WHEEL_CHANNELS, W_D2H_ABS, k_from + 1, k_last - 1
        if q == 1:
            ch = W_D2SLOPE_ABS
        elif q == 2:
            ch, i0, i1 = W_SLOPE_ABS, k_from, k_last
        elif q == 3:
            ch, i0 = W_DSLOPE_ABS, k_from
        elif q == 4:
            ch, i0 = W_DH_ABS, k_from
        wide[q] = range_max(tf, off, n, n_ch, ch, i0, i1)
    d2h_abs, d2t, t_max, dt, dh = wide[0], wide[1], wide[2], wide[3], wide[4]
    bound = 1.0e30
    rate_v = 0.0
    rate_n = 0.0
    c_first = k_from + 1
    c_last = k_last - 1
    lx2 = lx * lx
    D = 1.0 - lx2
    s2_min = 1.0 - lx2 * (1.0 + t_max * t_max)
    if s2_min >= S_SQUARED_MIN:
        s_min = ti.sqrt(s2_min)
        alz = ti.abs(lz)
        asg = ti.abs(sg)
        yaw_root = lx2 * (1.0 + t_max * t_max) / (1.0 + s_min)        # >= |s - 1|
        yaw_curv = lx2 / s_min + lx2 * lx2 * t_max * t_max / (s2_min * s_min)   # >= |s''|
        e0y = (alz * yaw_root + t_max * lx2 * ly) / D
        e1y = (alz * lx2 * t_max / s_min + lx2 * ly) / D
        e2y = alz * yaw_curv / D
        e0z = (ly * yaw_root + t_max * lx2 * alz) / D
        e1z = (ly * lx2 * t_max / s_min + lx2 * alz) / D
        e2z = ly * yaw_curv / D
        r_max = tf[PF["wheel_radius_max"]]
        ry = r_max * (e1y * d2t + e2y * dt * dt) + e0y * d2h_abs + 2.0 * dh * e1y * dt
        rz = r_max * (e1z * d2t + e2z * dt * dt) + e0z * d2h_abs + 2.0 * dh * e1z * dt
        # the trace points' spacing along the rail: h (cos g l_y + s sin g l_z) + D h c_px + error
        spacing = h * (cg * ly + sigma * sg * lz)
        spacing_err = (dh * (cg * alz + asg * ly) / D + cg * (dh * e0y + r_max * e1y * dt)
                       + asg * (dh * e0z + r_max * e1z * dt))
        d_min = spacing - spacing_err
        d_max = spacing + spacing_err
        c_mid = (sigma * lz * sg + ly * cg) / D
        if d_min > 0.0 and c_mid > 0.0:
            bound, c_first, c_last = concave_run(tf, tin, k_from, k_last, k_mid, px_mid, d_min, d_max, c_mid,
                                                 alz, asg, ly, cg, D, ry, rz)
        # the rates over the run's samples and their rail span; the span inside the rail's samples
        # (every penetrating sample of the run counts: its line's foot lies within sweep)
        x_lo, x_hi = trace_span(px_mid, k_mid, c_first - 1, c_last + 1, d_min, d_max)
        x_lo -= sweep
        x_hi += sweep
        rx0 = tf[PF["rail_x0"]]
        if x_lo <= rx0 or x_hi >= rx0 + (nr - 1) * tf[PF["rail_dx"]]:
            bound = 1.0e30
        j0, j1 = rail_cells(tf, tin, x_lo, x_hi)
        s_max = range_max(tf, orr, nr - 1, N_RAIL_CHANNELS, R_F1_ABS, j0, j1)
        t_max = range_max(tf, ow, nw, N_WHEEL_CHANNELS, W_SLOPE_ABS, c_first - 1, c_last + 1)
        q_max = ti.sqrt(1.0 + t_max * t_max)
        ny_max = alz / D + e0y + t_max * ly
        ux_max = cg * (alz / D + e0y + t_max * ly / q_max) + asg
        uz_min = cg * (ly / D - e0z - t_max * alz) / q_max - asg * ny_max
        rate_v = ti.max(cg - s_max * asg, 0.0)
        rate_n = ti.max(uz_min - s_max * ux_max, 0.0)
    return bound, rate_v, rate_n, c_first - 1, c_last + 1
