"""Wheel-rail contact as Taichi functions: trace, searches, penetration, stiffness, creep forces.

The algorithm (contact trace, vertical and normal search, segment search, refinement, Eqs. 1–9)
is described once in :mod:`kernels.contact_numpy`, the independent NumPy twin used by the tests;
this module follows it step by step (patch-averaged Hertz curvatures included: ``patch_curvature``),
as a serial scan over the wheel samples inside whatever parallel loop the caller runs (one case per
iteration). The scan prunes work that provably cannot change its result (``scan_block_bound``,
``normal_penetration_bound``): the same bits as the plain scan, ``build_tables(fast_scan=False)``. In the
batch kernel it also starts warm (``warm_window``): only the samples near the last full scan's
contacts are scanned while a bound on the motion since (``pose_change_bound``) proves that none
outside can touch; the same bits again. With coarse zones (the fast search) a zone's inside is
ranked at the ends of blocks that provably penetrate throughout and its deepest sample found by a
climb and a branch and bound (``block_test``, ``zone_deepest``; docs/design.md, the contact
searches). With tracked zones, a warm window whose local-vertical gap is provably concave
(kernels.window_concavity) holds one zone, whose deepest sample is found from the last step's
choice by ranking its neighbours until the gap's fall bounds every other sample below it
(``zone_track``); the same bits again.
On top of it come the tangential forces:

* creepages from the wheelset's motion: the velocity of the wheel material point at the contact,
  v_O + omega x (P - O) with omega = (V / r_spin) l + roll rate e_X + yaw rate e_Z (r_spin: the
  assembly's spin radius, by default the nominal radius), minus the rail's
  velocity, resolved on (e_X, t2, n_c) and divided by V; spin = omega . n_c / V;
* Kalker's linear theory (docs/physics.md §7.2): F_x = -f11 xi_x, F_y = -f22 xi_y - f23 xi_sp,
  M_z = f23 xi_y - f33 xi_sp, f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23,
  f33 = G (ab)^2 C33, C_ij from a/b (:mod:`kernels.hertz`);
* Shen–Hedrick–Elkins saturation (§7.3) scaling F_x, F_y and M_z alike;
* the patch force on the wheel F = N n_c + F_x e_X + F_y t2 (seed Eq. 11) and its moment about
  the wheelset centre (P - O) x F + M_z n_c, summed over patches and wheels (seed Eqs. 10, 15);
  the rail receives the opposite force at the contact point (seed Eq. 19).

Packed tables: ``tf`` (float64) and ``tin`` (int32) from
:func:`kernels.contact_tables.build_tables`; slot indices are compile-time constants.
Outputs per contact go to ``out[i_case, side, slot, field]`` (fields
:data:`kernels.contact_tables.CONTACT_FIELDS`).
"""


import numpy as np
import taichi as ti

from kernels import creep_law
from kernels import kik_piotrowski_ti as kp
from kernels import runtime
from kernels.window_concavity import CONCAVITY_BLOCK, block_rate, window_concavity, window_maxima
from kernels.contact_tables import (C, CREEP_LAW_FIELDS, MAX_CONTACTS, MODELS, N_CONTACT_FIELDS, N_STATE, N_TOTAL,
                                    N_WARM, NEWTON_NORMAL, NEWTON_VERTICAL, PF, PI, S, SCAN_BLOCK, WF, ContactTables)

#: local-vertical gap (m) beyond which a wheel sample is not searched further. The local-vertical
#: and the track-vertical gap of a point have the same sign (both lines leave the point upward and
#: meet the same surface), so a sample with local gap below -SKIP_GAP cannot be penetrating.
SKIP_GAP = 1e-5
#: lateral margin (m) of the scanned wheel-sample range around the rail's span
SCAN_MARGIN = 1.0e-2
#: block skipping of the scan (scan_block_bound): safety factor on the bound, slack (m), and the
#: largest |lx|, |lz| (about yaw and roll, rad) for which it is used
SCAN_SAFETY = 1.5
SCAN_SLACK = 5.0e-6
FAST_SCAN_MAX_ANGLE = 2.0e-2
#: warm start of the scan (warm_window): a full scan's window holds the samples whose trace point
#: may lie closer than WARM_WINDOW (m) to the rail; a narrower window holds fewer samples but is
#: renewed by a full scan more often (30 um: 10 % fewer samples per search than 50 or 20 um)
WARM_WINDOW = 3.0e-5
#: patch-averaged curvatures (patch_curvature): passes of the patch width / curvature iteration, and
#: the floor on the averaged B as a fraction of the point value (a patch reaching a conformal
#: part of the profile pair, B <= 0, is held there instead: Hertz does not describe it)
PATCH_PASSES = 2
PATCH_B_FLOOR = 0.25
#: margin (m) on normal_penetration_bound for the residual of the scan's normal Newton solves
NORMAL_BOUND_SLACK = 1.0e-12
#: coarse zones (segment_search): most coarse blocks one zone records (more: the zone is ranked
#: sample by sample after all); the bound on how far the ranking measure may rise inside a block
#: above its ends is the gap's (scan_block_bound, its slack SCAN_SLACK replaced by MEASURE_SLACK, m)
ZONE_BLOCKS = 16
MEASURE_SLACK = 1.0e-7
#: the tracked search (zone_track): most samples it ranks before it leaves the window to the scan;
#: how far (m) the span of the window's trace points on the rail is widened for the feet of their
#: penetration lines (a sample under the rail by g reaches its foot within g / rate, checked)
TRACK_MAX_SAMPLES = 24
TRACK_SWEEP = 1.0e-3
#: columns of the penetration table of a contact's sample and its neighbours (sample_penetrations,
#: read by refine_contact): vertical and normal penetration, the rail local x of each line's foot
PEN_V, PEN_N, PEN_XV, PEN_XN = range(4)


# ------------------------------------------------------------------------------ profile lookups
@ti.func
def rail_profile_at(tf: ti.template(), n, x0, dx, oc, x):
    """Rail height and slope at local x (m): the cubic Hermite on the samples' heights and slopes,
    evaluated from its per-cell coefficients (kernels.window_bounds.hermite_coefficients, at tf[oc]),
    linear beyond the sampled span.

    Table values (sample count, origin, step, coefficient offset) are passed in, hoisted by the caller."""
    inv_dx = 1.0 / dx
    u = (x - x0) * inv_dx
    inside = 0
    i = 0
    if u > n - 1:
        i = n - 1                  # its row: the last sample's height and slope, no curvature
    elif u >= 0.0:
        inside = 1
        i = ti.min(ti.cast(ti.floor(u), ti.i32), n - 2)
    t = u - i
    c0 = tf[oc + 4 * i]
    c1 = tf[oc + 4 * i + 1]
    c2 = tf[oc + 4 * i + 2]
    c3 = tf[oc + 4 * i + 3]
    if u < 0.0:
        c2 = 0.0
        c3 = 0.0
    f = c0 + t * (c1 + t * (c2 + t * c3))
    fp = (c1 + t * (2.0 * c2 + 3.0 * t * c3)) * inv_dx
    return f, fp, inside


@ti.func
def rail_span_flag(n, x0, dx, x):
    """The ``inside`` flag of rail_profile_at at x, without evaluating the profile."""
    u = (x - x0) * (1.0 / dx)
    inside = 1
    if u < 0.0 or u > n - 1:
        inside = 0
    return inside


@ti.func
def rail_profile(tf: ti.template(), tin: ti.template(), x):
    return rail_profile_at(tf, tin[PI["n_rail"]], tf[PF["rail_x0"]], tf[PF["rail_dx"]], tin[PI["r_coef"]], x)


@ti.func
def newton_to_rail(tf: ti.template(), n, x0, dx, oc, px, pz, ux, uz, lam0, iters):
    """Newton for lam: p + lam u (rail local frame) on the rail surface (hoisted table values)."""
    lam = lam0
    for _ in range(iters):
        f, fp, _ins = rail_profile_at(tf, n, x0, dx, oc, px + lam * ux)
        lam = lam - (pz + lam * uz - f) / (uz - fp * ux)
    return lam, px + lam * ux, rail_span_flag(n, x0, dx, px + lam * ux)


@ti.func
def line_to_rail(tf: ti.template(), tin: ti.template(), px, pz, ux, uz, lam0, iters):
    """Newton for lam: p + lam u (rail local frame) on the rail surface."""
    return newton_to_rail(tf, tin[PI["n_rail"]], tf[PF["rail_x0"]], tf[PF["rail_dx"]], tin[PI["r_coef"]], px, pz,
                          ux, uz, lam0, iters)


@ti.func
def wheel_sample(tf: ti.template(), tin: ti.template(), k, sigma):
    """Profile x (m), axle coordinate d, rolling radius r and slope t = dr/dd of wheel sample k."""
    x = tf[PF["wheel_x0"]] + k * tf[PF["wheel_dx"]]
    d = sigma * (tf[PF["b0"]] + x)
    r = tf[PF["r0"]] + tf[tin[PI["w_h"]] + k]
    t = sigma * tf[tin[PI["w_slope"]] + k]
    return x, d, r, t


@ti.func
def trace_point(tf: ti.template(), d, r, t, Yw, Zw, lx, ly, lz):
    """Contact-trace point and outward wheel normal in the track frame (seed Eqs. 1–2)."""
    D = 1.0 - lx * lx
    s = ti.sqrt(ti.max(1.0 - lx * lx * (1.0 + t * t), 0.0))
    rho_x = t * lx
    inv_D = 1.0 / D
    rho_y = (-t * lx * lx * ly + lz * s) * inv_D
    rho_z = (-t * lx * lx * lz - ly * s) * inv_D
    X = d * lx + r * rho_x
    Y = Yw + d * ly + r * rho_y
    Z = tf[PF["r0"]] + Zw + d * lz + r * rho_z
    inv_q = 1.0 / ti.sqrt(1.0 + t * t)
    return X, Y, Z, (rho_y - t * ly) * inv_q, (rho_z - t * lz) * inv_q


@ti.func
def to_rail_frame(tf: ti.template(), Y, Z, sigma, rdY, rdZ, cg, sg):
    """A track-frame point (Y, Z) of wheel side sigma in its rail's local frame (x along the
    profile, z up), the rail displaced by (rdY, rdZ) and rolled to the angle of (cg, sg)."""
    Yt = sigma * (Y - rdY) - tf[PF["rail_y0"]]
    Zt = Z - rdZ - tf[PF["rail_z0"]]
    return Yt * cg + Zt * sg, -Yt * sg + Zt * cg


@ti.func
def parabola_offset(m_prev, m0, m_next):
    s = 0.0
    den = m_prev - 2.0 * m0 + m_next
    if den < 0.0:
        s = ti.min(ti.max(0.5 * (m_prev - m_next) / den, -0.5), 0.5)
    return s


@ti.func
def on_parabola(m_prev, m0, m_next, s):
    return m0 + 0.5 * s * (m_next - m_prev) + 0.5 * s * s * (m_next - 2.0 * m0 + m_prev)


@ti.func
def hertz_lookup(tf: ti.template(), tin: ti.template(), cos_th):
    """(g, m, n, S) of the Hertz ellipse at cos(theta) (:mod:`kernels.hertz`)."""
    nh = tin[PI["n_hertz"]]
    th = ti.acos(ti.min(ti.max(cos_th, 0.0), 1.0))
    u = ti.min(ti.max((th - tf[PF["hertz_th0"]]) / tf[PF["hertz_dth"]], 0.0), nh - 1.000001)
    i = ti.cast(ti.floor(u), ti.i32)
    w = u - i
    og = tin[PI["h_g"]]
    om = tin[PI["h_m"]]
    on = tin[PI["h_n"]]
    os_ = tin[PI["h_s"]]
    g = tf[og + i] * (1.0 - w) + tf[og + i + 1] * w
    m = tf[om + i] * (1.0 - w) + tf[om + i + 1] * w
    n = tf[on + i] * (1.0 - w) + tf[on + i + 1] * w
    sf = tf[os_ + i] * (1.0 - w) + tf[os_ + i + 1] * w
    return g, m, n, sf


@ti.func
def kalker_lookup(tf: ti.template(), tin: ti.template(), a_over_b):
    nk = tin[PI["n_kalker"]]
    q = ti.log(a_over_b)
    u = ti.min(ti.max((q - tf[PF["kalker_q0"]]) / tf[PF["kalker_dq"]], 0.0), nk - 1.000001)
    i = ti.cast(ti.floor(u), ti.i32)
    w = u - i
    o = tin[PI["k_c"]]
    c11 = tf[o + 4 * i + 0] * (1.0 - w) + tf[o + 4 * (i + 1) + 0] * w
    c22 = tf[o + 4 * i + 1] * (1.0 - w) + tf[o + 4 * (i + 1) + 1] * w
    c23 = tf[o + 4 * i + 2] * (1.0 - w) + tf[o + 4 * (i + 1) + 2] * w
    c33 = tf[o + 4 * i + 3] * (1.0 - w) + tf[o + 4 * (i + 1) + 3] * w
    return c11, c22, c23, c33


@ti.func
def she_factor(f_lin, mu_n):
    """Shen–Hedrick–Elkins: saturated over linear tangential force magnitude (docs/physics.md §7.3)."""
    eps = 1.0
    if f_lin > 0.0:
        if mu_n <= 0.0:
            eps = 0.0
        else:
            beta = f_lin / mu_n
            f_sat = mu_n
            if beta <= 3.0:
                f_sat = mu_n * (beta - beta * beta / 3.0 + beta * beta * beta / 27.0)
            eps = f_sat / f_lin
    return eps


@ti.func
def scan_sample(tf: ti.template(), k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s,
                ry0, rz0, nr, rx0, rdx, o_rc):
    """Trace point of wheel sample k in the rail's local frame and the rail height under it
    (table values hoisted by the caller): slope t, rho_y, rho_z, px, pz, rail height f0, inside."""
    xw = wx0 + k * wdx
    d = sigma * (b0 + xw)
    r = r0 + tf[o_h + k]
    t = sigma * tf[o_s + k]
    s_ = ti.sqrt(ti.max(1.0 - lx * lx * (1.0 + t * t), 0.0))
    inv_D = 1.0 / D                # loop-invariant in the scan: LLVM hoists it
    rho_y = (-t * lx * lx * ly + lz * s_) * inv_D
    rho_z = (-t * lx * lx * lz - ly * s_) * inv_D
    Y = Yw + d * ly + r * rho_y
    Z = r0 + Zw + d * lz + r * rho_z
    Yt = sigma * (Y - rdY) - ry0
    Zt = Z - rdZ - rz0
    px = Yt * cg + Zt * sg
    pz = -Yt * sg + Zt * cg
    f0, _fp, in0 = rail_profile_at(tf, nr, rx0, rdx, o_rc, px)
    return t, rho_y, rho_z, px, pz, f0, in0


@ti.func
def vertical_penetration(tf: ti.template(), nr, rx0, rdx, o_rc, px, pz, f0, in0, cg, sg, iters):
    """Vertical penetration of a scanned sample and whether it lies over the rail. Samples well
    clear of the rail (local-vertical gap f0 - pz below -SKIP_GAP) cannot penetrate: their Newton
    iterations are skipped and the gap estimate serves the wheel-lift measure."""
    lam_v = f0 - pz
    in_v = in0
    if lam_v > -SKIP_GAP:
        lam_v, _xv, in_v = newton_to_rail(tf, nr, rx0, rdx, o_rc, px, pz, sg, cg, f0 - pz, iters)
    return lam_v, in_v


@ti.func
def scan_block_bound(tf: ti.template(), tin: ti.template(), k, t_k, px_a, px_b, coupling, lx2, r0, wdx, nr, rx0, rdx,
                     o_dz):
    """How far the local-vertical gap g of wheel samples k .. k + SCAN_BLOCK can rise above the
    larger of its two end values (m).

    g(x) = f_r(px(x)) - pz(x) along the wheel abscissa x. For any function on an interval of
    length h, max(g) <= max(g(a), g(b)) + h TV(g') / 4, TV the total variation of the derivative
    (kinks included: the 1:40 / 1:15 tread joint). The trace point moves with the wheel slope t
    (seed Eqs. 1-2): px' <= 1 + |t| c, and px'', pz'' follow t' (c = |lz| + |sin g| + 0.01: roll
    and cant coupling). rho depends on t only through lx^2 terms (yaw), which add
    r lx^2 (TV(t') + max|t'| TV(t)). Altogether
        TV(g') <= TV(f_r') (1 + |t|max c) + |f_r'|max TV(t) c + TV(t) (1 + c)
                  + 2 r lx^2 (TV(t') + max|t'| TV(t)),
    TV(t), TV(t') over the block's samples and TV(f_r') over its rail span from cumulative tables
    (kernels.contact_tables); safety factor SCAN_SAFETY and slack SCAN_SLACK on top.
    """
    nw = tin[PI["n_wheel"]]
    o_wtv = tin[PI["w_tv_cum"]]
    o_rtv = tin[PI["r_tv_cum"]]
    j0 = ti.max(k - 1, 0)
    j1 = ti.min(k + SCAN_BLOCK + 1, nw - 1)
    tv_w = tf[o_wtv + j1] - tf[o_wtv + j0]
    o_wc = tin[PI["w_curv_tv_cum"]]
    tv_c = tf[o_wc + j1] - tf[o_wc + j0]
    q2 = 1.0 + t_k * t_k
    curv_max = ti.abs(tf[tin[PI["w_kappa"]] + k]) * q2 * ti.sqrt(q2) + tv_c
    lo = ti.min(px_a, px_b)
    hi = ti.max(px_a, px_b)
    i0 = ti.min(ti.max(ti.cast(ti.floor((lo - rx0) / rdx), ti.i32) - 1, 0), nr - 1)
    i1 = ti.min(ti.max(ti.cast(ti.floor((hi - rx0) / rdx), ti.i32) + 2, 0), nr - 1)
    tv_r = tf[o_rtv + i1] - tf[o_rtv + i0]
    slope_r = ti.abs(tf[o_dz + i0]) + tv_r
    slope_w = ti.abs(t_k) + tv_w
    r_max = r0 + 0.05
    tv = (tv_r * (1.0 + slope_w * coupling) + slope_r * tv_w * coupling + tv_w * (1.0 + coupling)
          + 2.0 * r_max * lx2 * (tv_c + curv_max * tv_w))
    return SCAN_SAFETY * 0.25 * SCAN_BLOCK * wdx * tv + SCAN_SLACK


@ti.func
def normal_contact(tf: ti.template(), tin: ti.template(), model, rc, delta, A, B):
    """Stiffness K (Eq. 8 for Model 4, Eq. 7 otherwise), normal force N = K delta^1.5 (Eq. 6) and
    the Hertz semi-axes a (rolling) and b (lateral) for the relative curvatures A, B."""
    E = tf[PF["young"]]
    nu = tf[PF["poisson"]]
    g, mcoef, ncoef, sf = hertz_lookup(tf, tin, ti.abs(B - A) / (A + B))
    K = 0.0
    if model == 4:
        K = np.pi * E / (3.0 * (1.0 - nu * nu)) * sf / ti.sqrt(A + B)
    else:
        G = tf[PF["emp_coef"]] * ti.pow(rc, tf[PF["emp_exp"]])
        K = 1.0 / (G * ti.sqrt(G))
    N = K * delta * ti.sqrt(delta)
    c0 = ti.pow(3.0 * N * (1.0 - nu * nu) / (2.0 * E * (A + B)), 1.0 / 3.0)
    a = ncoef * c0
    b = mcoef * c0
    if A < B:
        a = mcoef * c0
        b = ncoef * c0
    return K, N, a, b


@ti.func
def curvature_moments_at(tf: ti.template(), o_mom, o_kappa, n, x0, dx, x):
    """Integrals of kappa, kappa x and kappa x^2 (x in m) from the profile's first cell edge to x,
    x clamped to the sampled span (tables from kernels.contact_tables.curvature_moments_cumulative)."""
    e0 = x0 - 0.5 * dx
    u = ti.min(ti.max((x - e0) / dx, 0.0), ti.cast(n, ti.f64))
    xx = e0 + u * dx
    i = ti.min(ti.cast(ti.floor(u), ti.i32), n - 1)
    xl = e0 + i * dx
    kap = tf[o_kappa + i]
    m0 = tf[o_mom + 3 * i] + kap * (xx - xl)
    m1 = tf[o_mom + 3 * i + 1] + kap * (xx * xx - xl * xl) * 0.5
    m2 = tf[o_mom + 3 * i + 2] + kap * (xx * xx * xx - xl * xl * xl) / 3.0
    return m0, m1, m2


@ti.func
def patch_curvature(tf: ti.template(), o_mom, o_kappa, n, x0, dx, xc, half):
    """Mean curvature of a profile over a contact patch, weighted by the patch's load.

    Hertz's pressure p0 sqrt(1 - x^2/a^2 - y^2/b^2) integrates across the rolling direction to a
    line load proportional to 1 - (y/b)^2, so the patch [xc - half, xc + half] (half: the lateral
    semi-axis b projected on the profile abscissa) averages the curvature with that weight. Inside
    one arc this is the arc's curvature; across an arc joint it moves continuously from one arc to
    the other as the contact crosses, where the point value (and with it the Hertz K) jumps.
    """
    a0, a1, a2 = curvature_moments_at(tf, o_mom, o_kappa, n, x0, dx, xc - half)
    b0, b1, b2 = curvature_moments_at(tf, o_mom, o_kappa, n, x0, dx, xc + half)
    i0 = b0 - a0
    i1 = b1 - a1
    i2 = b2 - a2
    num = i0 - (i2 - 2.0 * xc * i1 + xc * xc * i0) / (half * half)
    e0 = x0 - 0.5 * dx
    e1 = e0 + n * dx
    ul = (ti.max(xc - half, e0) - xc) / half
    uh = (ti.min(xc + half, e1) - xc) / half
    den = half * ((uh - uh * uh * uh / 3.0) - (ul - ul * ul * ul / 3.0))
    return num / ti.max(den, 1e-12 * half)


@ti.func
def normal_penetration_bound(tf: ti.template(), tin: ti.template(), gap, px, ux, uz, nr, rx0, rdx, o_dz):
    """An upper bound (m) on the normal penetration of a sample lying the local-vertical distance
    ``gap`` > 0 under the rail surface z = f(x) (rail local frame), or 1e30 where none is cheap.

    Along p + lam u, h(lam) = p_z + lam u_z - f(p_x + lam u_x) starts at -gap and, while
    |f'| <= S on the strip swept, grows at least at the rate u_z - S |u_x|: the surface is met at
    lam <= gap / (u_z - S |u_x|). S is the sample slope plus the total variation of the Hermite
    slope (kernels.contact_tables) over the strip up to lam_cap = 2 gap / u_z; the bound is used
    only where the rate is at least u_z / 2 (tread-like contacts), so that it lies inside the strip.
    """
    ub = 1.0e30
    if uz > 0.0:
        lam_cap = 2.0 * gap / uz
        reach = lam_cap * ti.abs(ux)
        o_rtv = tin[PI["r_tv_cum"]]
        i0 = ti.min(ti.max(ti.cast(ti.floor((px - reach - rx0) / rdx), ti.i32) - 1, 0), nr - 1)
        i1 = ti.min(ti.max(ti.cast(ti.floor((px + reach - rx0) / rdx), ti.i32) + 2, 0), nr - 1)
        slope_max = ti.abs(tf[o_dz + i0]) + (tf[o_rtv + i1] - tf[o_rtv + i0])
        rate = uz - slope_max * ti.abs(ux)
        if rate >= 0.5 * uz:
            ub = gap / rate           # <= lam_cap: the strip bounds the slope all the way
    return ub


@ti.func
def refine_contact(tf: ti.template(), tin: ti.template(), k, model, sigma, Yw, Zw, lx, ly, lz, pen):
    """Refine the contact at wheel sample k (kernels.contact_numpy, step 5): penetrations of
    samples k, k-1, k+1 (rows 1, 0, 2 of ``pen``: sample_penetrations' of k - 1, k, k + 1, clamped
    to the profile) give a parabola whose vertex, at offset s in [-0.5, 0.5] samples, is the
    contact; the geometry there is interpolated linearly between k and the neighbour j on the
    side of the vertex.

    Returns j, |s|, the vertical and normal penetrations at the vertex (dz, dn) and the
    interpolated geometry (x, r, t, X, Y, Z, nY, nZ, x_rail vertical, x_rail normal)."""
    nw = tin[PI["n_wheel"]]
    s = 0.0
    g_k = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    g_m = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    g_p = ti.Vector([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    for q in range(3):
        kk = ti.min(ti.max(k - 1 + q, 0), nw - 1)
        x, d, r, t = wheel_sample(tf, tin, kk, sigma)
        X, Y, Z, nY, nZ = trace_point(tf, d, r, t, Yw, Zw, lx, ly, lz)
        geo = ti.Vector([x, r, t, X, Y, Z, nY, nZ, pen[q, PEN_XV], pen[q, PEN_XN]])
        if q == 1:
            g_k = geo
        elif q == 0:
            g_m = geo
        else:
            g_p = geo
    lvm, lv0, lvp = pen[0, PEN_V], pen[1, PEN_V], pen[2, PEN_V]
    lnm, ln0, lnp = pen[0, PEN_N], pen[1, PEN_N], pen[2, PEN_N]
    if k > 0 and k < nw - 1:
        if model <= 2:
            s = parabola_offset(lvm, lv0, lvp)
        else:
            s = parabola_offset(lnm, ln0, lnp)
    # the neighbour on the side of the parabola's vertex (its geometry is one of the two above)
    j = k + 1
    g_j = g_p
    if s < 0.0:
        j = k - 1
        g_j = g_m
    if j < 0 or j > nw - 1:
        j = ti.min(ti.max(j, 0), nw - 1)
        g_j = g_k
    dz = lv0
    dn = ln0
    if k > 0 and k < nw - 1:
        dz = on_parabola(lvm, lv0, lvp, s)
        dn = on_parabola(lnm, ln0, lnp, s)
    w = ti.abs(s)
    return j, w, dz, dn, g_k * (1.0 - w) + g_j * w


@ti.func
def point_curvatures(tf: ti.template(), tin: ti.template(), k, j, x_rail):
    """Wheel and rail curvatures at the contact: the more convex of the two samples around it on
    each profile. Inside an arc both are the same; at a joint the nearest sample may lie on an arc
    that cannot carry the contact there (a concave wheel arc tighter than the rail crown: B < 0,
    no Hertz ellipse), while the admissible side of the joint is the more convex one."""
    nr = tin[PI["n_rail"]]
    ir0 = ti.min(ti.max(ti.cast(ti.floor((x_rail - tf[PF["rail_x0"]]) / tf[PF["rail_dx"]]), ti.i32), 0), nr - 1)
    ir1 = ti.min(ir0 + 1, nr - 1)
    kappa_r = ti.max(tf[tin[PI["r_kappa"]] + ir0], tf[tin[PI["r_kappa"]] + ir1])
    kw_k = tf[tin[PI["w_kappa"]] + k]
    kw_j = tf[tin[PI["w_kappa"]] + j]
    if tf[PF["seed_signs"]] > 0.5:
        kw_k = ti.abs(kw_k)
        kw_j = ti.abs(kw_j)
    return ti.max(kw_k, kw_j), kappa_r


@ti.func
def normal_stage(tf: ti.template(), tin: ti.template(), model, dz, dn, theta, rc, tc, xc, x_rail, ir, kappa_w,
                 kappa_r):
    """Normal contact: compression (Eq. 4 for Models 1-2 / Eq. 3), relative curvatures, stiffness
    (Eq. 7 / Eq. 8), force (Eq. 6) and the Hertz semi-axes; with patch averaging on, the
    curvatures are averaged over the patch (patch_curvature), its width from the previous pass.

    Returns delta, K, N, a, b and the curvatures used."""
    delta = dn
    if model <= 2:
        delta = dz / ti.cos(theta)
    delta = ti.max(delta, 0.0)
    A = 0.5 / (rc * ti.sqrt(1.0 + tc * tc))
    B_point = ti.max(0.5 * (kappa_w + kappa_r), 1e-3 * A)
    K, N, a, b = normal_contact(tf, tin, model, rc, delta, A, B_point)
    if tf[PF["patch_curvature"]] > 0.5:
        sr = tf[tin[PI["r_dz"]] + ir]
        for _ in ti.static(range(PATCH_PASSES)):
            half_w = ti.max(b / ti.sqrt(1.0 + tc * tc), tf[PF["wheel_dx"]])
            half_r = ti.max(b / ti.sqrt(1.0 + sr * sr), tf[PF["rail_dx"]])
            kappa_w = patch_curvature(tf, tin[PI["w_kmom"]], tin[PI["w_kappa"]], tin[PI["n_wheel"]],
                                      tf[PF["wheel_x0"]], tf[PF["wheel_dx"]], xc, half_w)
            kappa_r = patch_curvature(tf, tin[PI["r_kmom"]], tin[PI["r_kappa"]], tin[PI["n_rail"]],
                                      tf[PF["rail_x0"]], tf[PF["rail_dx"]], x_rail, half_r)
            B = ti.max(0.5 * (kappa_w + kappa_r), PATCH_B_FLOOR * B_point)
            K, N, a, b = normal_contact(tf, tin, model, rc, delta, A, B)
    return delta, K, N, a, b, kappa_w, kappa_r


# ------------------------------------------------------------------ Model 5 (Kik-Piotrowski)
#: Model 5's node vector (model5_node): virtual interpenetration g, foot of the normal on the rail
#: (Y, Z), rolling-direction radius R = r / cos(delta_w), trace X, wheel x, rolling radius, rail
#: local x of the foot, unit normal rail -> wheel (Y, Z), in the zone (1/0)
M5_G, M5_FY, M5_FZ, M5_R, M5_X, M5_XW, M5_RR, M5_XR, M5_NY, M5_NZ, M5_ZONE = range(11)
#: Model 5's patch sums (model5_interval): load and displacement sums of KP's closed form, their
#: load-weighted node quantities (foot Y, Z, trace X, wheel x, rolling radius, rail x, normal Y, Z),
#: patch area, lowest and highest arc position of the patch; for FASTSIM's linear law on the strips
#: (kernels.creep_law.strip_law) the sums of a^2 ds, a^3 ds, a^2 s ds, a^2 s^2 ds (a the strip's
#: half-length, s its arc position) and the load-weighted arc position's sum
M5_LOAD, M5_DISP, M5_AREA, M5_SMIN, M5_SMAX = 0, 1, 10, 11, 12
M5_A2, M5_A3, M5_A2S, M5_A2SS, M5_LS = 13, 14, 15, 16, 17
M5_N_SUMS = 18
M5_WEIGHTED = (M5_FY, M5_FZ, M5_X, M5_XW, M5_RR, M5_XR, M5_NY, M5_NZ)
#: where the load-weighted sum of each node quantity lies in the patch sums
M5_SUM = {q: 2 + i for i, q in enumerate(M5_WEIGHTED)}
#: most wheel samples a Model 5 zone is walked over on each side of its deepest sample
M5_MAX_SAMPLES = 400


@ti.func
def model5_node(tf: ti.template(), tin: ti.template(), kk, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg, back,
                ncY0, ncZ0, g_near):
    """Wheel sample kk for Model 5 (kernels.kik_piotrowski.wheel_patches): with the wheel withdrawn
    by ``back`` = (1 - EPSILON) delta along the zone's contact normal (ncY0, ncZ0), its normal
    penetration g (KP's virtual interpenetration; -1 where the normal misses the rail) and the foot
    of that normal on the rail surface; and whether it lies in the zone (vertical penetration > 0
    at the full approach, seed Eq. 5; solved only where g <= 0). The normal solve starts from
    ``g_near``, the neighbouring sample's g (at most a few micrometres off), or where that is -1
    from the vertical penetration as in the contact search. Returns the M5_* vector."""
    x, d, r, t = wheel_sample(tf, tin, kk, sigma)
    X, Y, Z, nY, nZ = trace_point(tf, d, r, t, Yw, Zw, lx, ly, lz)
    Yb = Y + back * ncY0
    Zb = Z + back * ncZ0
    px, pz = to_rail_frame(tf, Yb, Zb, sigma, rdY, rdZ, cg, sg)
    lam0 = g_near
    if g_near < -0.5:
        f0, _fp, _ins = rail_profile(tf, tin, px)
        lam_bv, _xbv, _in_bv = line_to_rail(tf, tin, px, pz, sg, cg, f0 - pz, NEWTON_VERTICAL)
        lam0 = lam_bv * (-nZ)
    lam_b, xn_b, in_b = line_to_rail(tf, tin, px, pz, -sigma * nY * cg - nZ * sg, sigma * nY * sg - nZ * cg,
                                     lam0, NEWTON_NORMAL)
    g = lam_b
    if in_b == 0:
        g = -1.0
    zone = 1.0                     # g > 0: inside the rail withdrawn, so at the full approach too
    if g <= 0.0:
        zone = 0.0
        px, pz = to_rail_frame(tf, Y, Z, sigma, rdY, rdZ, cg, sg)
        f0, _fp, _ins = rail_profile(tf, tin, px)
        lam_v, _xv, in_v = line_to_rail(tf, tin, px, pz, sg, cg, f0 - pz, NEWTON_VERTICAL)
        if in_v == 1 and lam_v > 0.0:
            zone = 1.0
    q = ti.sqrt(nY * nY + nZ * nZ)
    return ti.Vector([g, Yb - lam_b * nY, Zb - lam_b * nZ, r * ti.sqrt(1.0 + t * t), X, x, r, xn_b,
                      -nY / q, -nZ / q, zone])


@ti.func
def model5_g(p, q, s_p, s_q, s_o, g_o):
    """Coefficients of g(tau) = g_p + b tau + c tau^2 on the interval p -> q (tau in [0, 1]): the
    parabola through the node before p (arc position s_o, g_o) and p, q; linear where that node's
    normal missed the rail (g_o = -1). Parabolic, the strips reproduce the NumPy reference's g on
    0.05 mm samples from the kernels' 0.2 mm ones (docs/physics.md §13)."""
    d1 = q[M5_G] - p[M5_G]
    c = 0.0
    t_o = (s_o - s_p) / (s_q - s_p)
    if g_o > -0.5 and t_o < -1.0e-3:
        c = (g_o - p[M5_G] - d1 * t_o) / (t_o * t_o - t_o)
    return d1 - c, c


@ti.func
def model5_root(g0, b, c):
    """The tau in [0, 1] where g0 + b tau + c tau^2 changes sign (one end positive, one not)."""
    g1 = g0 + b + c
    tau = g0 / (g0 - g1)                     # the chord's root
    if ti.abs(c) > 1.0e-9 * (ti.abs(b) + ti.abs(g0)):
        disc = b * b - 4.0 * c * g0
        if disc >= 0.0:
            sq = ti.sqrt(disc)
            r1 = (-b + sq) / (2.0 * c)
            r2 = (-b - sq) / (2.0 * c)
            if r1 >= 0.0 and r1 <= 1.0:
                tau = r1
            elif r2 >= 0.0 and r2 <= 1.0:
                tau = r2
    return tau


@ti.func
def model5_interval(acc, p, q, s_p, s_q, s_ref, s_o, g_o):
    """Add the strips between two neighbouring nodes p, q (arc positions s_p, s_q) to the patch sums
    ``acc``: the part where g (model5_g: the parabola through the node before p, p and q) is
    positive, cut into strips of at most STRIP_WIDTH_M; the other node quantities of a strip are
    interpolated linearly (kernels.kik_piotrowski_ti)."""
    gp = p[M5_G]
    gq = q[M5_G]
    if gp > 0.0 or gq > 0.0:
        b, c = model5_g(p, q, s_p, s_q, s_o, g_o)
        t0 = 0.0
        t1 = 1.0
        if gp <= 0.0:
            t0 = model5_root(gp, b, c)
        if gq <= 0.0:
            t1 = model5_root(gp, b, c)
        length = ti.abs(s_q - s_p) * (t1 - t0)
        n = ti.max(ti.cast(ti.ceil(length / kp.STRIP_WIDTH_M), ti.i32), 1)
        ds = length / n
        for i in range(n):
            tau = t0 + (t1 - t0) * (i + 0.5) / n
            v = p * (1.0 - tau) + q * tau
            g = gp + (b + c * tau) * tau
            sc = s_p + (s_q - s_p) * tau
            a, load, disp = kp.strip_terms(g, v[M5_R], sc - s_ref, ds)
            acc[M5_LOAD] += load
            acc[M5_DISP] += disp
            for m in ti.static(range(len(M5_WEIGHTED))):
                acc[M5_SUM[M5_WEIGHTED[m]]] += load * v[M5_WEIGHTED[m]]
            acc[M5_AREA] += 2.0 * a * ds
            a2 = a * a * ds
            acc[M5_A2] += a2
            acc[M5_A3] += a2 * a
            acc[M5_A2S] += a2 * sc
            acc[M5_A2SS] += a2 * sc * sc
            acc[M5_LS] += load * sc
        acc[M5_SMIN] = ti.min(acc[M5_SMIN], ti.min(s_p + (s_q - s_p) * t0, s_p + (s_q - s_p) * t1))
        acc[M5_SMAX] = ti.max(acc[M5_SMAX], ti.max(s_p + (s_q - s_p) * t0, s_p + (s_q - s_p) * t1))
    return acc


@ti.func
def model5_chord(p, q):
    """Distance between the rail feet of two nodes (the arc length between them, as a chord)."""
    return ti.sqrt((q[M5_FY] - p[M5_FY]) ** 2 + (q[M5_FZ] - p[M5_FZ]) ** 2)


@ti.func
def model5_patch(tf: ti.template(), tin: ti.template(), k, j, w, delta, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ,
                 cg, sg):
    """Model 5's patch of the zone whose deepest sample is k (kernels.kik_piotrowski.wheel_patches,
    docs/physics.md §13): the wheel withdrawn by (1 - EPSILON) delta along the contact normal at k,
    the zone's samples walked outward from k until the first one outside the zone, strips between
    neighbouring samples along the rail surface (arc length: chords between the feet), the
    geometric contact point at the refined contact (fraction w toward sample j). Returns the sums
    (M5_LOAD ...) for KP's closed form and the patch's load-weighted quantities."""
    nw = tin[PI["n_wheel"]]
    _x, d, r, t = wheel_sample(tf, tin, k, sigma)
    _X, _Y, _Z, nY, nZ = trace_point(tf, d, r, t, Yw, Zw, lx, ly, lz)
    qn = ti.sqrt(nY * nY + nZ * nZ)
    back = (1.0 - kp.EPSILON) * delta
    ncY0 = -nY / qn
    ncZ0 = -nZ / qn
    node_k = model5_node(tf, tin, k, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg, back, ncY0, ncZ0, -1.0)
    node_m = model5_node(tf, tin, ti.max(k - 1, 0), sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg, back, ncY0, ncZ0,
                         node_k[M5_G])
    node_p = model5_node(tf, tin, ti.min(k + 1, nw - 1), sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg, back, ncY0,
                         ncZ0, node_k[M5_G])
    s_ref = w * model5_chord(node_k, node_p)
    if j < k:
        s_ref = -w * model5_chord(node_k, node_m)
    acc = ti.Vector([0.0] * M5_N_SUMS)
    acc[M5_SMIN] = 1.0e30
    acc[M5_SMAX] = -1.0e30
    for h in ti.static(range(2)):
        dirn = 2 * h - 1
        prev = node_k
        s_prev = 0.0
        # the node behind: the other neighbour of k
        g_o = node_p[M5_G]
        s_o = model5_chord(node_k, node_p)
        if dirn > 0:
            g_o = node_m[M5_G]
            s_o = -model5_chord(node_k, node_m)
        kk = k
        going = 1
        steps = 0
        while going == 1:
            kk += dirn
            steps += 1
            if kk < 0 or kk > nw - 1 or steps > M5_MAX_SAMPLES:
                going = 0
            else:
                cur = node_p
                if dirn < 0:
                    cur = node_m
                if steps > 1:
                    cur = model5_node(tf, tin, kk, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg, back, ncY0, ncZ0,
                                      prev[M5_G])
                s_cur = s_prev + dirn * model5_chord(prev, cur)
                acc = model5_interval(acc, prev, cur, s_prev, s_cur, s_ref, s_o, g_o)
                if cur[M5_ZONE] < 0.5 and cur[M5_G] <= 0.0:
                    going = 0
                g_o = prev[M5_G]
                s_o = s_prev
                prev = cur
                s_prev = s_cur
    return acc


@ti.func
def model5_normal(tf: ti.template(), tin: ti.template(), k, j, w, delta, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ,
                  cg, sg, theta, Xc, Yc, Zc, xc, rc, x_rail):
    """Model 5's normal contact of a zone (docs/physics.md §13): N from KP's closed form, the
    equivalent stiffness K = N / delta^1.5, the equivalent ellipse (a, b), the load-weighted
    contact point and angle (contact angle of the resultant) and the patch's linear creep law,
    FASTSIM's on its strips (model5_law). Where the virtual patch is empty, N = 0, the law is
    zero and the geometry given (theta, Xc ...) is kept."""
    acc = model5_patch(tf, tin, k, j, w, delta, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg)
    N = kp.closed_form_force(tf[PF["young"]], tf[PF["poisson"]], delta, acc[M5_LOAD], acc[M5_DISP])
    K = 0.0
    a = 0.0
    b = 0.0
    law = ti.Vector([0.0] * creep_law.N_LAW)
    if N > 0.0:
        K = N / ti.pow(delta, 1.5)
        a, b = kp.equivalent_ellipse(acc[M5_AREA], acc[M5_SMAX] - acc[M5_SMIN])
        L = acc[M5_LOAD]
        theta = ti.atan2(-sigma * acc[M5_SUM[M5_NY]], acc[M5_SUM[M5_NZ]])
        Xc = acc[M5_SUM[M5_X]] / L
        Yc = acc[M5_SUM[M5_FY]] / L
        Zc = acc[M5_SUM[M5_FZ]] / L
        xc = acc[M5_SUM[M5_XW]] / L
        rc = acc[M5_SUM[M5_RR]] / L
        x_rail = acc[M5_SUM[M5_XR]] / L
        law = model5_law(tf, tin, acc, a, b, sigma)
    return K, N, a, b, theta, Xc, Yc, Zc, xc, rc, x_rail, law


@ti.func
def model5_law(tf: ti.template(), tin: ti.template(), acc, a, b, sigma):
    """FASTSIM's linear creep law on a Model 5 patch's strips (kernels.creep_law.strip_law), about
    its load-weighted point: the strips' offsets y = sigma (s - s_load) along the contact frame's
    t2 (s, the arc position, runs with the wheel profile's x: t2 on wheel sigma = +1, -t2 on the
    other), Kalker's flexibilities on the equivalent ellipse (a, b), as the NumPy reference's
    FASTSIM (fragility.profiles.model5_contact)."""
    c11, c22, c23, _c33 = kalker_lookup(tf, tin, a / b)
    L1, L2, L3 = creep_law.flexibilities(tf[PF["shear_modulus"]], a, b, c11, c22, c23)
    s_load = acc[M5_LS] / acc[M5_LOAD]
    s2 = acc[M5_A2]
    s2y = sigma * (acc[M5_A2S] - s_load * s2)
    s2yy = acc[M5_A2SS] - 2.0 * s_load * acc[M5_A2S] + s_load * s_load * s2
    return creep_law.strip_law(L1, L2, L3, 0.5 * acc[M5_AREA], s2, acc[M5_A3], s2y, ti.max(s2yy, 0.0))


@ti.func
def creepages(tf: ti.template(), Xc, Yc, Zc, ncY, ncZ, Yw, Zw, lx, ly, lz, vY, vZ, vphi, vpsi, V, rvY, rvZ):
    """Longitudinal, lateral and spin creepage (module docstring): the velocity of the wheel
    material point at the contact, v_O + omega x (P - O), minus the rail's, resolved on
    (e_X, t2 = (0, ncZ, -ncY)) and divided by max(V, speed_min); spin = omega . n_c / max(V,
    speed_min). Above speed_min these are Kalker's creepages; below it the slip velocities over
    speed_min (a regularised Coulomb law in a static solve, whose steady state at V -> 0 is
    sliding at mu N; the batch kernel takes the slip velocities back, times max(V, speed_min),
    for the standstill law of kernels.tangential)."""
    r0 = tf[PF["r0"]]
    px = Xc
    py = Yc - Yw
    pz = Zc - (r0 + Zw)
    Om = V / tf[PF["spin_radius"]]
    wx = Om * lx + vphi
    wy = Om * ly
    wz = Om * lz + vpsi
    dvx = V + (wy * pz - wz * py)
    dvy = vY + (wz * px - wx * pz) - rvY
    dvz = vZ + (wx * py - wy * px) - rvZ
    t2y = ncZ
    t2z = -ncY
    Vc = ti.max(V, tf[PF["speed_min"]])
    xi_x = dvx / Vc
    xi_y = (dvy * t2y + dvz * t2z) / Vc
    xi_sp = (wy * ncY + wz * ncZ) / Vc
    return xi_x, xi_y, xi_sp


@ti.func
def kalker_coefficients(tf: ti.template(), tin: ti.template(), a, b):
    """Kalker's creep coefficients of a patch with semi-axes a (rolling) and b (lateral),
    docs/physics.md §7.2: f11 = G a b C11, f22 = G a b C22, f23 = G (ab)^1.5 C23, f33 = G (ab)^2 C33."""
    Gs = tf[PF["shear_modulus"]]
    c11, c22, c23, c33 = kalker_lookup(tf, tin, a / b)
    ab = a * b
    return Gs * ab * c11, Gs * ab * c22, Gs * ab * ti.sqrt(ab) * c23, Gs * ab * ab * c33


@ti.func
def patch_law(tf: ti.template(), tin: ti.template(), N, a, b):
    """The linear creep law of a Hertz patch (Models 1-4): Kalker's (kernels.creep_law.kalker_law);
    zero where the patch carries nothing."""
    law = ti.Vector([0.0] * creep_law.N_LAW)
    if N > 0.0 and b > 0.0:
        f11, f22, f23, f33 = kalker_coefficients(tf, tin, a, b)
        law = creep_law.kalker_law(a, f11, f22, f23, f33)
    return law


@ti.func
def creep_forces(tf: ti.template(), N, law, xi_x, xi_y, xi_sp):
    """The patch's linear law (Models 1-4 Kalker's, F_x = -f11 xi_x, F_y = -f22 xi_y - f23 xi_sp,
    M_z = f23 xi_y - f33 xi_sp; Model 5 FASTSIM's on its strips, kernels.creep_law), scaled by the
    Shen-Hedrick-Elkins saturation (module docstring)."""
    fx = 0.0
    fy = 0.0
    mz = 0.0
    if N > 0.0:
        fx, fy, mz = creep_law.steady_forces(law, xi_x, xi_y, xi_sp)
        eps = she_factor(ti.sqrt(fx * fx + fy * fy), tf[PF["friction"]] * N)
        fx *= eps
        fy *= eps
        mz *= eps
    return fx, fy, mz


@ti.func
def nearest_sample(x, x0, dx, n):
    """Index of the profile sample nearest to x (profile abscissa, m), clamped to [0, n - 1]."""
    i = ti.cast(ti.floor((x - x0) / dx + 0.5), ti.i32)
    return ti.min(ti.max(i, 0), n - 1)


@ti.func
def write_contact(tf: ti.template(), tin: ti.template(), out: ti.template(), i_case, side, slot, k, pen,
                  model, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg,
                  vY, vZ, vphi, vpsi, V, rvY, rvZ, quasi_static_creep):
    """Refine the contact at wheel sample k (``pen``: the penetrations of k - 1, k, k + 1,
    refine_contact) and write all its quantities (see module docstring): refine -> contact frame
    -> normal contact -> creep -> store. ``quasi_static_creep`` 0 (the batch kernel, whose
    tangential law kernels.tangential replaces them from the creepages) leaves the creep forces
    zero."""
    # --- refine: the contact point between samples k and j, its geometry gc
    j, w, dz, dn, gc = refine_contact(tf, tin, k, model, sigma, Yw, Zw, lx, ly, lz, pen)
    xc = gc[0]
    rc = gc[1]
    tc = gc[2]
    Xc = gc[3]
    Yc = gc[4]
    Zc = gc[5]
    # contact normal n_c = (0, ncY, ncZ) into the rail, the contact angle, the sample nearest
    nn = ti.sqrt(gc[6] * gc[6] + gc[7] * gc[7])
    ncY = -gc[6] / nn
    ncZ = -gc[7] / nn
    theta = ti.atan2(-sigma * ncY, ncZ)
    kn = k
    if w >= 0.5:
        kn = j
    x_rail = gc[8]
    if model >= 3:
        x_rail = gc[9]
    # rail sample nearest to the rail contact point
    ir = nearest_sample(x_rail, tf[PF["rail_x0"]], tf[PF["rail_dx"]], tin[PI["n_rail"]])
    # --- normal contact
    kappa_w, kappa_r = point_curvatures(tf, tin, k, j, x_rail)
    delta = 0.0
    K = 0.0
    N = 0.0
    a = 0.0
    b = 0.0
    law = ti.Vector([0.0] * creep_law.N_LAW)
    if model == 5:
        # Kik-Piotrowski on the zone: its force, equivalent ellipse, load-weighted point and angle,
        # FASTSIM's linear law on its strips
        delta = ti.max(dn, 0.0)
        K, N, a, b, theta, Xc, Yc, Zc, xc, rc, x_rail, law = model5_normal(tf, tin, k, j, w, delta, sigma, Yw, Zw,
                                                                           lx, ly, lz, rdY, rdZ, cg, sg, theta, Xc,
                                                                           Yc, Zc, xc, rc, x_rail)
        ncY = -sigma * ti.sin(theta)
        ncZ = ti.cos(theta)
        ir = nearest_sample(x_rail, tf[PF["rail_x0"]], tf[PF["rail_dx"]], tin[PI["n_rail"]])
        kn = nearest_sample(xc, tf[PF["wheel_x0"]], tf[PF["wheel_dx"]], tin[PI["n_wheel"]])
    else:
        delta, K, N, a, b, kappa_w, kappa_r = normal_stage(tf, tin, model, dz, dn, theta, rc, tc, xc, x_rail, ir,
                                                           kappa_w, kappa_r)
        law = patch_law(tf, tin, N, a, b)
    # --- creep: the patch's linear law + Shen-Hedrick-Elkins, quasi-static (the static solve; the
    # batch kernel sets fx, fy, mz and the forces by kernels.tangential's law, from these creepages);
    # the patch force on the wheel F = N n_c + F_x e_X + F_y t2
    xi_x, xi_y, xi_sp = creepages(tf, Xc, Yc, Zc, ncY, ncZ, Yw, Zw, lx, ly, lz, vY, vZ, vphi, vpsi, V, rvY, rvZ)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    if quasi_static_creep == 1:
        fx, fy, mz = creep_forces(tf, N, law, xi_x, xi_y, xi_sp)
    t2y = ncZ
    t2z = -ncY
    FX = fx
    FY = N * ncY + fy * t2y
    FZ = N * ncZ + fy * t2z
    # --- store
    zone = 0
    if xc < tf[PF["flange_x"]]:
        zone = 1
    out[i_case, side, slot, C["x_wheel"]] = xc
    out[i_case, side, slot, C["rolling_radius"]] = rc
    out[i_case, side, slot, C["contact_angle"]] = theta
    out[i_case, side, slot, C["delta"]] = delta
    out[i_case, side, slot, C["delta_vertical"]] = dz
    out[i_case, side, slot, C["delta_normal"]] = dn
    out[i_case, side, slot, C["k"]] = K
    out[i_case, side, slot, C["normal_force"]] = N
    out[i_case, side, slot, C["zone"]] = zone
    out[i_case, side, slot, C["wheel_segment"]] = tin[tin[PI["w_seg"]] + kn]
    out[i_case, side, slot, C["rail_segment"]] = tin[tin[PI["r_seg"]] + ir]
    out[i_case, side, slot, C["wheel_curvature"]] = kappa_w
    out[i_case, side, slot, C["rail_curvature"]] = kappa_r
    out[i_case, side, slot, C["semi_axis_rolling"]] = a
    out[i_case, side, slot, C["semi_axis_lateral"]] = b
    out[i_case, side, slot, C["creep_x"]] = xi_x
    out[i_case, side, slot, C["creep_y"]] = xi_y
    out[i_case, side, slot, C["creep_spin"]] = xi_sp
    out[i_case, side, slot, C["fx"]] = fx
    out[i_case, side, slot, C["fy"]] = fy
    out[i_case, side, slot, C["mz"]] = mz
    out[i_case, side, slot, C["force_x"]] = FX
    out[i_case, side, slot, C["force_y"]] = FY
    out[i_case, side, slot, C["force_z"]] = FZ
    out[i_case, side, slot, C["pos_x"]] = Xc
    out[i_case, side, slot, C["pos_y"]] = Yc
    out[i_case, side, slot, C["pos_z"]] = Zc
    out[i_case, side, slot, C["x_rail"]] = x_rail
    for q in ti.static(range(creep_law.N_LAW)):
        out[i_case, side, slot, C[CREEP_LAW_FIELDS[q]]] = law[q]


@ti.func
def normal_metric(tf: ti.template(), tin: ti.template(), t, rho_y, rho_z, ly, lz, sigma, cg, sg, px, pz, f0, lam_v,
                  prune, in_zone, best, nr, rx0, rdx, o_rc, o_dz, iters):
    """Normal penetration of a penetrating scanned sample, by which Models 3-4 rank a zone's
    samples (Eq. 3): Newton along the wheel normal (rail local frame) from the vertical estimate.
    A sample whose normal penetration provably stays below the zone's best so far cannot be its
    contact: its Newton solve is skipped (normal_penetration_bound) and -1e30 returned."""
    metric = -1.0e30
    inv_q = 1.0 / ti.sqrt(1.0 + t * t)
    nY = (rho_y - t * ly) * inv_q
    nZ = (rho_z - t * lz) * inv_q
    ux = -sigma * nY * cg - nZ * sg
    uz = sigma * nY * sg - nZ * cg
    if prune and in_zone == 1 and normal_penetration_bound(tf, tin, f0 - pz, px, ux, uz, nr, rx0, rdx,
                                                           o_dz) < best - NORMAL_BOUND_SLACK:
        metric = -1.0e30
    else:
        lam_n, _xn, _in_n = newton_to_rail(tf, nr, rx0, rdx, o_rc, px, pz, ux, uz, lam_v * (-nZ), iters)
        metric = lam_n
    return metric


@ti.func
def largest_vertical_penetration(tf: ti.template(), k_lo, k_hi, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg,
                                 wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, iters):
    """Largest vertical penetration over the wheel samples k_lo .. k_hi - 1 lying over the rail
    (negative: the smallest wheel-rail gap, the wheel-lift measure), every sample evaluated."""
    lam_max = -1.0e30
    for k in range(k_lo, k_hi):
        _t, _ry, _rz, px, pz, f0, in0 = scan_sample(tf, k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg,
                                                    wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
        lam_v, in_v = vertical_penetration(tf, nr, rx0, rdx, o_rc, px, pz, f0, in0, cg, sg, iters)
        if in_v == 1 and lam_v > lam_max:
            lam_max = lam_v
    return lam_max


@ti.func
def clearance_lower_bound(tf: ti.template(), tin: ti.template(), gap, x_a, x_b, nr, rx0, rdx, o_dz):
    """A lower bound (m) on the distance from the rail surface z = f(x) (rail local frame) of
    points lying at least ``gap`` > 0 above it (local vertical) with abscissae in [x_a, x_b].

    The nearest surface point lies within ``gap`` of the point, so inside [x_a - gap, x_b + gap],
    where |f'| <= S (sample slope plus the total variation of the Hermite slope,
    kernels.contact_tables); a cone of slope S through the foot of the vertical keeps the
    surface at distance >= gap / sqrt(1 + S^2)."""
    o_rtv = tin[PI["r_tv_cum"]]
    i0 = ti.min(ti.max(ti.cast(ti.floor((x_a - gap - rx0) / rdx), ti.i32) - 1, 0), nr - 1)
    i1 = ti.min(ti.max(ti.cast(ti.floor((x_b + gap - rx0) / rdx), ti.i32) + 2, 0), nr - 1)
    slope = ti.abs(tf[o_dz + i0]) + (tf[o_rtv + i1] - tf[o_rtv + i0])
    return gap / ti.sqrt(1.0 + slope * slope)


@ti.func
def pose_change_bound(tf: ti.template(), tin: ti.template(), warm: ti.template(), i_case, side, Yw, Zw, phi, psi,
                      rdY, rdZ, rdg):
    """How far the trace point of any wheel sample can have moved since the full scan recorded in
    ``warm`` (m), in the rail's frame.

    The trace point of sample k (scan_sample) is Y = Y_w + d l_y + r rho_y, Z = r0 + Z_w + d l_z +
    r rho_z with rho = N / D, N_y = -t l_x^2 l_y + l_z s, N_z = -t l_x^2 l_z - l_y s,
    s = sqrt(1 - l_x^2 (1 + t^2)), D = 1 - l_x^2 and l = (-cos(phi) sin(psi), cos(phi) cos(psi),
    sin(phi)). Along the straight path between the two poses every partial derivative is bounded
    by the larger of the two poses' angles (|d l_x| <= m_psi |d phi| + |d psi|, |d l_y| <= m_phi
    |d phi| + m_psi |d psi|, |d l_z| <= |d phi|, |d s| <= (1 + t^2) m_lx |d l_x| / s_min, ...),
    with |t|, |d| and r at their largest over the wheel's samples (kernels.contact_tables). In
    the rail's frame, rotated by the rail roll, |dp| <= |dY - d dY_r| + |dZ - d dZ_r| + |q| |d gamma|,
    where dY - d dY_r holds the wheelset's lateral motion relative to its rail
    (|q| bounded by the rail span plus SCAN_MARGIN and 0.1 m). Safety factor SCAN_SAFETY on top.
    Returns 1e30 where the bound does not hold (s_min^2 < 1/4)."""
    d_phi = ti.abs(phi - warm[i_case, side, WF["roll"]])
    d_psi = ti.abs(psi - warm[i_case, side, WF["yaw"]])
    m_phi = ti.max(ti.abs(phi), ti.abs(warm[i_case, side, WF["roll"]]))
    m_psi = ti.max(ti.abs(psi), ti.abs(warm[i_case, side, WF["yaw"]]))
    t_max = tf[PF["wheel_slope_max"]]
    d_lx = m_psi * d_phi + d_psi
    d_ly = m_phi * d_phi + m_psi * d_psi
    d_lz = d_phi
    s2_min = 1.0 - m_psi * m_psi * (1.0 + t_max * t_max)
    dp = 1.0e30
    if s2_min >= 0.25:
        s_min = ti.sqrt(s2_min)
        d_min = 1.0 - m_psi * m_psi
        d_s = (1.0 + t_max * t_max) * m_psi * d_lx / s_min
        d_d = 2.0 * m_psi * d_lx
        dn_y = t_max * (2.0 * m_psi * d_lx + m_psi * m_psi * d_ly) + d_lz + m_phi * d_s
        dn_z = t_max * (2.0 * m_psi * m_phi * d_lx + m_psi * m_psi * d_lz) + d_ly + d_s
        n_y = t_max * m_psi * m_psi + m_phi
        n_z = t_max * m_psi * m_psi * m_phi + 1.0
        d_rho_y = dn_y / d_min + n_y * d_d / (d_min * d_min)
        d_rho_z = dn_z / d_min + n_z * d_d / (d_min * d_min)
        lever = tf[PF["wheel_lever_max"]]
        radius = tf[PF["wheel_radius_max"]]
        # the wheelset's motion relative to its rail (both move with the track and the ground)
        d_y = (ti.abs((Yw - warm[i_case, side, WF["y"]]) - (rdY - warm[i_case, side, WF["rail_dy"]]))
               + lever * d_ly + radius * d_rho_y)
        d_z = (ti.abs((Zw - warm[i_case, side, WF["z"]]) - (rdZ - warm[i_case, side, WF["rail_dz"]]))
               + lever * d_lz + radius * d_rho_z)
        nr = tin[PI["n_rail"]]
        rx0 = tf[PF["rail_x0"]]
        q_max = ti.max(ti.abs(rx0), ti.abs(rx0 + (nr - 1) * tf[PF["rail_dx"]])) + SCAN_MARGIN + 0.1
        dp = d_y + d_z + q_max * ti.abs(rdg - warm[i_case, side, WF["rail_dgamma"]])
        dp = SCAN_SAFETY * dp
    return dp


@ti.func
def warm_window(tf: ti.template(), tin: ti.template(), warm: ti.template(), i_case, side, k_lo, k_hi, fast,
                Yw, Zw, phi, psi, rdY, rdZ, rdg):
    """The wheel samples [k_from, k_to) to scan and whether they are a warm window.

    A full scan (warm_record) keeps the hull of the samples whose trace point may lie closer than
    WARM_WINDOW to the rail surface (clearance_lower_bound). While the trace points have moved less
    than WARM_WINDOW since (pose_change_bound), every sample outside that hull is still clear of
    the rail, and above it (its distance, at least WARM_WINDOW at the full scan, has shrunk by less
    than the motion), so the plain scan would find none of them penetrating. Scanning the hull
    alone gives the same zones and the same chosen samples; a window without a contact is scanned
    in full again, for the lift measure (wheel_contacts). (Until 2026-12-22 the motion allowed was
    WARM_WINDOW - SKIP_GAP, keeping every outside sample SKIP_GAP clear, which the zones do not
    need: the same contacts, a full scan in 16 searches instead of one in 11.) (The distance, not
    the vertical gap, is what a small motion cannot change by more than itself: on the rail's
    gauge face, slopes up to 20, the vertical gap moves 20 times the lateral motion.) Samples
    outside the earlier scan range lay SCAN_MARGIN beyond the rail span, far more than
    WARM_WINDOW, and cannot have come over it."""
    k_from = k_lo
    k_to = k_hi
    is_warm = 0
    if fast and tf[PF["warm_start"]] > 0.5 and warm[i_case, side, WF["valid"]] > 0.5:
        dp = pose_change_bound(tf, tin, warm, i_case, side, Yw, Zw, phi, psi, rdY, rdZ, rdg)
        if dp < WARM_WINDOW:
            k_from = ti.max(ti.cast(warm[i_case, side, WF["k_first"]], ti.i32), k_lo)
            k_to = ti.min(ti.cast(warm[i_case, side, WF["k_last"]], ti.i32) + 1, k_hi)
            is_warm = 1
    return k_from, k_to, is_warm


@ti.func
def warm_record(warm: ti.template(), i_case, side, near_lo, near_hi, Yw, Zw, phi, psi, rdY, rdZ, rdg):
    """Record a full scan's pose and its window [near_lo, near_hi] (none: the record is invalid)."""
    warm[i_case, side, WF["valid"]] = 0.0
    if near_lo <= near_hi:
        warm[i_case, side, WF["valid"]] = 1.0
        warm[i_case, side, WF["y"]] = Yw
        warm[i_case, side, WF["z"]] = Zw
        warm[i_case, side, WF["roll"]] = phi
        warm[i_case, side, WF["yaw"]] = psi
        warm[i_case, side, WF["rail_dy"]] = rdY
        warm[i_case, side, WF["rail_dz"]] = rdZ
        warm[i_case, side, WF["rail_dgamma"]] = rdg
        warm[i_case, side, WF["k_first"]] = near_lo
        warm[i_case, side, WF["k_last"]] = near_hi


#: block_test's verdicts on a block of SCAN_BLOCK samples
BLOCK_OPEN, BLOCK_CLEAR, BLOCK_INSIDE = 0, 1, 2


@ti.func
def scan_constants(tf: ti.template(), tin: ti.template()):
    """The table values of the scan's hot loop, loaded once: wheel x0, dx, b0, r0, wheel height and
    slope offsets, rail sample count, x0, dx, Hermite coefficient and slope offsets, rail placement
    (y0, z0), and the ranking solves' Newton iterations (vertical, normal)."""
    return (tf[PF["wheel_x0"]], tf[PF["wheel_dx"]], tf[PF["b0"]], tf[PF["r0"]], tin[PI["w_h"]], tin[PI["w_slope"]],
            tin[PI["n_rail"]], tf[PF["rail_x0"]], tf[PF["rail_dx"]], tin[PI["r_coef"]], tin[PI["r_dz"]],
            tf[PF["rail_y0"]], tf[PF["rail_z0"]], NEWTON_VERTICAL, NEWTON_NORMAL)


@ti.func
def block_test(tf: ti.template(), tin: ti.template(), k, px, pz, f0, in0, t, coarse, track_near, near_lo, near_hi,
               sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx,
               o_rc, o_dz):
    """The block of wheel samples k .. kb = k + SCAN_BLOCK, whose first sample is (px, pz, f0, in0, t):
    its far end kb (scan_sample's values, kept by the caller for the next step), the gap's bound
    on it (scan_block_bound) and the verdict: BLOCK_CLEAR where no sample can touch (the local-
    vertical gap stays below -SKIP_GAP), BLOCK_INSIDE (with ``coarse``) where every sample
    penetrates (it stays above 0; the vertical penetration has the gap's sign), else BLOCK_OPEN;
    with ``track_near`` the warm window [near_lo, near_hi] widened by the samples it may hold."""
    kb = k + SCAN_BLOCK
    c_t, c_ry, c_rz, c_px, c_pz, c_f0, c_in = scan_sample(tf, kb, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg,
                                                          wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
    excess = scan_block_bound(tf, tin, k, t, px, c_px, ti.abs(lz) + ti.abs(sg) + 0.01, lx * lx, r0, wdx, nr, rx0,
                              rdx, o_dz)
    top = ti.max(f0 - pz, c_f0 - c_pz) + excess
    verdict = BLOCK_OPEN
    if top < -SKIP_GAP:
        verdict = BLOCK_CLEAR
        if track_near and clearance_lower_bound(tf, tin, -top, ti.min(px, c_px), ti.max(px, c_px), nr, rx0, rdx,
                                                o_dz) < WARM_WINDOW:
            near_lo = ti.min(near_lo, k + 1)
            near_hi = ti.max(near_hi, kb - 1)
    elif coarse and in0 == 1 and c_in == 1 and ti.min(f0 - pz, c_f0 - c_pz) - excess > 0.0:
        verdict = BLOCK_INSIDE
        if track_near:
            near_lo = ti.min(near_lo, k)
            near_hi = ti.max(near_hi, kb - 1)
    return c_t, c_ry, c_rz, c_px, c_pz, c_f0, c_in, excess, verdict, near_lo, near_hi


@ti.func
def sample_measure(tf: ti.template(), tin: ti.template(), k, model, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg,
                   wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n):
    """The scan's ranking measure of wheel sample k (vertical penetration for Models 1-2, normal
    for 3-4, Newton iterations it_v, it_n), or -1e30 where the sample does not penetrate,
    its local-vertical gap f0 - pz (positive: under the rail surface) and its trace point's rail
    local x."""
    t, rho_y, rho_z, px, pz, f0, in0 = scan_sample(tf, k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx,
                                                   b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
    lam_v, in_v = vertical_penetration(tf, nr, rx0, rdx, o_rc, px, pz, f0, in0, cg, sg, it_v)
    metric = -1.0e30
    if in_v == 1 and lam_v > 0.0:
        metric = lam_v
        if model >= 3:
            metric = normal_metric(tf, tin, t, rho_y, rho_z, ly, lz, sigma, cg, sg, px, pz, f0, lam_v, False, 0,
                                   0.0, nr, rx0, rdx, o_rc, o_dz, it_n)
    return metric, f0 - pz, px


@ti.func
def sample_penetrations(tf: ti.template(), k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h,
                        o_s, ry0, rz0, nr, rx0, rdx, o_rc):
    """Wheel sample k's vertical and normal penetrations solved in full (NEWTON_VERTICAL,
    NEWTON_NORMAL iterations, as refine_contact takes them), the rail local x of each line's foot,
    its local-vertical gap and whether the vertical foot lies over the rail's samples; a row of
    the penetration table refine_contact reads (PEN_V, PEN_N, PEN_XV, PEN_XN)."""
    t, rho_y, rho_z, px, pz, f0, _in0 = scan_sample(tf, k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx,
                                                    b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
    lam_v, xv, in_v = newton_to_rail(tf, nr, rx0, rdx, o_rc, px, pz, sg, cg, f0 - pz, NEWTON_VERTICAL)
    inv_q = 1.0 / ti.sqrt(1.0 + t * t)
    nY = (rho_y - t * ly) * inv_q
    nZ = (rho_z - t * lz) * inv_q
    ux = -sigma * nY * cg - nZ * sg
    uz = sigma * nY * sg - nZ * cg
    lam_n, xn, _in_n = newton_to_rail(tf, nr, rx0, rdx, o_rc, px, pz, ux, uz, lam_v * (-nZ), NEWTON_NORMAL)
    return ti.Vector([lam_v, lam_n, xv, xn]), f0 - pz, in_v


@ti.func
def penetration_table(tf: ti.template(), tin: ti.template(), k, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg):
    """refine_contact's table: sample_penetrations of wheel samples k - 1, k, k + 1 (clamped to
    the profile), a row each."""
    wx0, wdx, b0, r0, o_h, o_s, nr, rx0, rdx, o_rc, _o_dz, ry0, rz0, _it_v, _it_n = scan_constants(tf, tin)
    pen = ti.Matrix([[0.0] * 4 for _ in range(3)])
    for q in range(3):
        kq = ti.min(ti.max(k - 1 + q, 0), tin[PI["n_wheel"]] - 1)
        row, _g, _in = sample_penetrations(tf, kq, sigma, Yw, Zw, lx, ly, lz, 1.0 - lx * lx, rdY, rdZ, cg, sg, wx0,
                                           wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
        for c in ti.static(range(4)):
            pen[q, c] = row[c]
    return pen


@ti.func
def zone_climb(tf: ti.template(), tin: ti.template(), k0, m0, z_lo, z_hi, model, sigma, Yw, Zw, lx, ly, lz, D,
               rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n):
    """From sample k0 (measure m0) of the zone [z_lo, z_hi], step to the deeper neighbour while
    the measure grows (both neighbours probed first; ties go to the lower sample): a local
    maximum, the start of zone_deepest's bound test. Returns it, its measure and the range of
    samples ranked on the way. (One call of sample_measure in a loop: Taichi inlines every call,
    and the front end's time grows with them.)"""
    k = k0
    m = m0
    v_lo = k0
    v_hi = k0
    ml = -1.0e30
    phase = 0                      # 0: probe k0 - 1, 1: probe k0 + 1, 2: walk
    step = 0
    kn = k0 - 1
    walking = True
    while walking:
        mn = -1.0e30
        if kn >= z_lo and kn <= z_hi:
            mn, _g, _px = sample_measure(tf, tin, kn, model, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0,
                                         wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n)
            v_lo = ti.min(v_lo, kn)
            v_hi = ti.max(v_hi, kn)
        if phase == 0:
            ml = mn
            phase = 1
            kn = k0 + 1
        elif phase == 1:
            if ml > m and ml >= mn:
                step = -1
                m = ml
            elif mn > m:
                step = 1
                m = mn
            k = k0 + step
            kn = k + step
            phase = 2
            walking = step != 0
        elif mn > m:
            k = kn
            m = mn
            kn = k + step
        else:
            walking = False
    return k, m, v_lo, v_hi


@ti.func
def zone_deepest(tf: ti.template(), tin: ti.template(), k0, m0, z_lo, z_hi, cand_k, cand_m, cand_e, n_cand, model,
                 sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx,
                 o_rc, o_dz, it_v, it_n):
    """The deepest sample of a zone [z_lo, z_hi] whose coarse blocks were ranked at their ends
    only (segment_search): cand_k[j], cand_m[j], cand_e[j] (j < n_cand) are each coarse block's
    first sample, the larger measure of its two ends and the gap's bound on its rise inside
    (scan_block_bound). A branch and bound: climb from the deepest ranked sample k0 (zone_climb),
    then rank the inner samples of every block whose ends plus its bound reach above the deepest so
    far (samples the climb ranked are not ranked again), in the zone's order. n_cand > ZONE_BLOCKS
    (too many blocks to record): every sample of the zone is ranked. Returns the sample, its
    measure and the number of samples ranked here."""
    k, m, v_lo, v_hi = zone_climb(tf, tin, k0, m0, z_lo, z_hi, model, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg,
                                  sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n)
    n_ranked = v_hi - v_lo             # the samples the climb ranked, k0 not counted
    overflow = n_cand > ZONE_BLOCKS
    j = 0
    for kk in range(z_lo, z_hi + 1):
        need = overflow
        if not overflow:
            while j < n_cand and cand_k[j] + SCAN_BLOCK <= kk:
                j += 1
            if j < n_cand and kk > cand_k[j] and (kk < v_lo or kk > v_hi):
                need = cand_m[j] + cand_e[j] - SCAN_SLACK + MEASURE_SLACK > m
        if need:
            n_ranked += 1
            mk, _g, _px = sample_measure(tf, tin, kk, model, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0,
                                         wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n)
            if mk > m or (mk == m and kk < k):
                k = kk
                m = mk
    return k, m, n_ranked


@ti.func
def fall_bounds(warm: ti.template(), i_case, side, k_from, model, terms, k_end, k_stop, step, g_end, fall, bound,
                best):
    """Whether no sample beyond k_end (step +1: up to k_stop, -1: down to it) of a concave run can
    rank above ``best`` (zone_track): with the gap's last fall g_end - g_prev = ``fall`` <= 0 and
    every second difference <= ``bound`` <= 0, the sample j steps beyond has
    g <= G_j = g_end + j fall + bound j (j + 1) / 2, falling with j, and a sample g under the rail
    penetrates by at most g / rate (its foot within TRACK_SWEEP where g / rate <= TRACK_SWEEP),
    the rate of its certificate block (kernels.window_concavity.block_rate). Each block is tested
    at its first sample beyond k_end, until G <= 0 (none beyond penetrates) or k_stop."""
    proved = True
    j = 1
    searching = True
    while searching:
        k = k_end + step * j
        G = g_end + j * fall + 0.5 * bound * j * (j + 1)
        if G <= 0.0:
            searching = False
        else:
            rate = block_rate(warm, i_case, side, k_from, k, model, terms)
            if not (rate > 0.0 and G / rate + MEASURE_SLACK < best and G / rate <= TRACK_SWEEP):
                proved = False
                searching = False
            elif (k - k_stop) * step >= 0:
                searching = False
            else:
                # the first sample of the next block that way (sample k_from + 1 + 8 b starts block b)
                blk = ti.max((k - k_from - 1) // CONCAVITY_BLOCK, 0)
                k_next = k_from + blk * CONCAVITY_BLOCK
                if step > 0:
                    k_next = k_from + 1 + (blk + 1) * CONCAVITY_BLOCK
                if (k_next - k_stop) * step > 0:
                    searching = False
                j = (k_next - k_end) * step
    return proved


@ti.func
def zone_track(tf: ti.template(), tin: ti.template(), warm: ti.template(), i_case, side, k0, k_from, k_to, model,
               sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc,
               o_dz, it_v, it_n):
    """The tracked search of a warm window [k_from, k_to): its one zone's deepest sample, found from
    sample k0 (the last search's choice) without scanning the window, where that is provable.

    kernels.window_concavity bounds the second differences of the samples' local-vertical gap g
    over the window's concave run [s_from, s_last] around k0 (the whole window, or the part of it a
    flange root leaves), from the profile maxima recorded with the window in ``warm[i_case,
    side]`` (wheel_contacts; [k_from, k_to) must be that record's window); at or below 0 the gaps
    are concave there, so its penetrating samples are one run, and right of the ranked run [a, b]
    they fall at least as g_{b+j} <= g_b + j (g_b - g_{b-1}) + bound j (j + 1) / 2 (left alike).
    k0 and its neighbours are ranked first (solved in full: ``pen``, their penetration table for
    refine_contact), then samples outwards (sample_measure, the scan's measure), the side still
    open first, until on both sides the gap falls and fall_bounds shows every sample beyond below
    the best. Ties go to the lower sample, as in the scan, so the choice is the scan's.
    Returns 1 and the sample, or 0 where no such proof was found within TRACK_MAX_SAMPLES (the
    caller scans the window), the samples ranked, the concave run [s_from, s_last] (where it is
    not the whole window, the caller must show that no sample of the rest penetrates:
    wheel_contacts scans it) and ``pen`` (rows k0 - 1, k0, k0 + 1; the sample returned is >= 0
    only where it was filled)."""
    k_last = k_to - 1
    n_eval = 0
    a = k0 - 1                     # the ranked run [a, b]
    b = k0 + 1
    g_a, g_a1, g_b, g_b1 = 0.0, 0.0, 0.0, 0.0     # the gaps at a, a + 1, b - 1 and b
    best = -1.0e30
    best_k = -1
    pen = ti.Matrix([[0.0] * 4 for _ in range(3)])
    # the certificate, from the profile maxima recorded with the window
    bound, s_from, s_last, terms = window_concavity(tf, tin, warm, i_case, side, k_from, k_last, k0, sigma, lx, ly,
                                                    lz, cg, sg)
    state = 2                      # 0: ranking, 1: proved, 2: no proof
    if bound <= 0.0:
        state = 0
        # k0 and its neighbours (lying in the run: k0's block is in it), solved in full: where k0
        # stays the choice, they are the penetrations its refinement needs (pen)
        g3 = ti.Vector([0.0, 0.0, 0.0])
        for q in range(3):
            row, g3[q], in_v = sample_penetrations(tf, k0 - 1 + q, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg,
                                                   wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc)
            for c in ti.static(range(4)):
                pen[q, c] = row[c]
            m = -1.0e30
            if in_v == 1 and row[PEN_V] > 0.0:
                m = row[PEN_V]
                if model >= 3:
                    m = row[PEN_N]
            if m > best:
                best = m
                best_k = k0 - 1 + q
        n_eval = 3
        g_a, g_a1, g_b1, g_b = g3[0], g3[1], g3[1], g3[2]
    while state == 0:
        open_r = b < s_last
        if open_r and g_b <= g_b1:
            open_r = not fall_bounds(warm, i_case, side, k_from, model, terms, b, s_last, 1, g_b,
                                     g_b - g_b1, bound, best)
        open_l = a > s_from
        if open_l and g_a <= g_a1:
            open_l = not fall_bounds(warm, i_case, side, k_from, model, terms, a, s_from, -1, g_a,
                                     g_a - g_a1, bound, best)
        if not open_r and not open_l:
            state = 2
            if best > 0.0:
                state = 1
        elif b - a + 1 >= TRACK_MAX_SAMPLES:
            state = 2
        else:
            kn = a - 1
            if open_r:
                kn = b + 1
            m, g, _px = sample_measure(tf, tin, kn, model, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg, sg, wx0, wdx,
                                       b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n)
            n_eval += 1
            if m > best or (m == best and kn < best_k):
                best = m
                best_k = kn
            if kn == b + 1:
                g_b1 = g_b
                g_b = g
                b = kn
            else:
                g_a1 = g_a
                g_a = g
                a = kn
    found = 0
    if state == 1:
        found = 1
    return found, best_k, n_eval, s_from, s_last, pen


@ti.func
def segment_search(tf: ti.template(), tin: ti.template(), out: ti.template(), i_case, side, model, k_from, k_to,
                   fast, prune, track_near, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg):
    """Pass 1 of the contact search over the wheel samples [k_from, k_to): the segment search.

    Zones are runs of penetrating samples; each zone's chosen sample (Models 2-4: the deepest by
    the model's measure; Model 1: one contact, the deepest of all) is parked in
    out[..., "x_wheel"]. With ``fast``, blocks of SCAN_BLOCK samples that provably cannot touch
    (scan_block_bound) are skipped; with coarse zones on as well (tables' coarse_zones), blocks
    that provably lie wholly inside a zone (every local-vertical gap positive, by the same bound)
    are ranked at their ends only and the zone's deepest sample is found by zone_deepest (a climb
    and a branch and bound over the blocks).
    Returns the number of zones, the largest vertical penetration over the samples scanned (the
    wheel-lift measure), with ``track_near`` the first and last sample that may lie closer than
    WARM_WINDOW to the rail (the warm window; first > last: none), and the number of wheel samples
    evaluated (each trace point computed, a block test's far end once, and those zone_deepest
    ranks)."""
    n_found = 0
    in_zone = 0
    best = -1.0e30                 # the current zone's deepest ranked sample, its measure
    best_k = -1
    z_lo = 0                       # the current zone's first and last sample
    z_hi = 0
    z_coarse = 0                   # 1: some of the zone's samples were not ranked
    # the zone's coarse blocks (zone_deepest): first sample, larger end measure, the gap's bound
    cand_k = ti.Vector([0] * ZONE_BLOCKS, ti.i32)
    cand_m = ti.Vector([0.0] * ZONE_BLOCKS, ti.f64)
    cand_e = ti.Vector([0.0] * ZONE_BLOCKS, ti.f64)
    n_cand = 0
    n_scanned = 0                  # wheel samples evaluated (a block test's far end once)
    after_inside = False           # sample k ends the coarse block before it
    excess = 0.0
    deepest = -1.0e30              # Model 1: the deepest sample of all zones
    deepest_k = -1
    lam_max = -1.0e30
    near_lo = k_to
    near_hi = k_from - 1
    wx0, wdx, b0, r0, o_h, o_s, nr, rx0, rdx, o_rc, o_dz, ry0, rz0, it_v, it_n = scan_constants(tf, tin)
    D = 1.0 - lx * lx
    coarse = fast and tf[PF["coarse_zones"]] > 0.5
    skip_to = k_from
    c_k = -1                       # the sample cached from the last block test
    c_t, c_ry, c_rz, c_px, c_pz, c_f0, c_in = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0
    for k in range(k_from, k_to + 1):
        # k == k_to closes the last zone
        pen = False
        inside = False
        ends_block = after_inside
        after_inside = False
        active = k < k_to and k >= skip_to
        if active:
            t, rho_y, rho_z, px, pz, f0, in0 = c_t, c_ry, c_rz, c_px, c_pz, c_f0, c_in
            if k != c_k:
                n_scanned += 1
                t, rho_y, rho_z, px, pz, f0, in0 = scan_sample(tf, k, sigma, Yw, Zw, lx, ly, lz, D, rdY, rdZ, cg,
                                                               sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0,
                                                               rdx, o_rc)
            if fast and (k - k_from) % SCAN_BLOCK == 0 and k + SCAN_BLOCK < k_to:
                c_t, c_ry, c_rz, c_px, c_pz, c_f0, c_in, excess, cls, near_lo, near_hi = block_test(
                    tf, tin, k, px, pz, f0, in0, t, coarse, track_near, near_lo, near_hi, sigma, Yw, Zw, lx, ly, lz,
                    D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz)
                c_k = k + SCAN_BLOCK
                n_scanned += 1
                if cls != BLOCK_OPEN:
                    skip_to = c_k
                inside = cls == BLOCK_INSIDE
            if track_near and (f0 - pz > -WARM_WINDOW or clearance_lower_bound(tf, tin, pz - f0, px, px, nr, rx0,
                                                                                 rdx, o_dz) < WARM_WINDOW):
                near_lo = ti.min(near_lo, k)
                near_hi = ti.max(near_hi, k)
            lam_v, in_v = vertical_penetration(tf, nr, rx0, rdx, o_rc, px, pz, f0, in0, cg, sg, it_v)
            if in_v == 1 and lam_v > lam_max:
                lam_max = lam_v
            pen = in_v == 1 and lam_v > 0.0
            if pen:
                if in_zone == 0:
                    best = -1.0e30
                    best_k = -1
                    z_lo = k
                    z_coarse = 0
                    n_cand = 0
                metric = lam_v
                if model >= 3:
                    # a coarse block's ends are ranked in full: they bound its inside
                    metric = normal_metric(tf, tin, t, rho_y, rho_z, ly, lz, sigma, cg, sg, px, pz, f0, lam_v,
                                           prune and not (inside or ends_block), in_zone, best, nr, rx0, rdx, o_rc,
                                           o_dz, it_n)
                if metric > best:
                    best = metric
                    best_k = k
                if ends_block and n_cand >= 1 and n_cand <= ZONE_BLOCKS:
                    cand_m[n_cand - 1] = ti.max(cand_m[n_cand - 1], metric)
                in_zone = 1
                z_hi = k
                if inside:
                    z_hi = k + SCAN_BLOCK - 1
                    z_coarse = 1
                    after_inside = True
                    if n_cand < ZONE_BLOCKS:
                        cand_k[n_cand] = k
                        cand_m[n_cand] = metric
                        cand_e[n_cand] = excess
                    n_cand += 1
        if not pen and in_zone == 1 and (active or k == k_to):
            # the zone ends before sample k
            in_zone = 0
            if z_coarse == 1:
                best_k, best, n_more = zone_deepest(
                    tf, tin, best_k, best, z_lo, z_hi, cand_k, cand_m, cand_e, n_cand, model, sigma, Yw, Zw, lx, ly,
                    lz, D, rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz, it_v, it_n)
                n_scanned += n_more
            if model != 1 and n_found < MAX_CONTACTS:
                out[i_case, side, n_found, C["x_wheel"]] = best_k
                n_found += 1
            elif model == 1 and best > deepest:
                deepest = best
                deepest_k = best_k
    if model == 1 and deepest_k >= 0:
        out[i_case, side, 0, C["x_wheel"]] = deepest_k
        n_found = 1
    return n_found, lam_max, near_lo, near_hi, n_scanned


@ti.func
def wheel_contacts(tf: ti.template(), tin: ti.template(), out: ti.template(), warm: ti.template(), i_case, side,
                   model, Yw, Zw, phi, psi, vY, vZ, vphi, vpsi, V, rdY, rdZ, rdg, rvY, rvZ, quasi_static_creep):
    """Find and evaluate every contact of one wheel (``quasi_static_creep``: see write_contact).

    ``warm[i_case, side]``: the warm-start record (kernels.contact_tables.WARM_FIELDS) this call
    reads and renews; a record with valid = 0 (all zeros) asks for a full scan.
    Returns (number of contacts written to ``out``, largest vertical penetration over the wheel
    samples lying over the rail — negative: the smallest vertical wheel-rail gap, i.e. wheel lift —,
    1 where a warm window alone was scanned, else 0, the wheel samples evaluated: segment_search's
    and the lift measure's).
    """
    sigma = 1.0 - 2.0 * side
    lx = -ti.cos(phi) * ti.sin(psi)
    ly = ti.cos(phi) * ti.cos(psi)
    lz = ti.sin(phi)
    gam = tf[PF["cant"]] + rdg
    cg = ti.cos(gam)
    sg = ti.sin(gam)
    nw = tin[PI["n_wheel"]]
    wx0, wdx, b0, r0, o_h, o_s, nr, rx0, rdx, o_rc, o_dz, ry0, rz0, it_v, _it_n = scan_constants(tf, tin)
    # only wheel samples lying over the rail can touch it: x_w = x_r + Y_r0 - b0 + sigma (dY - Y_w),
    # widened by SCAN_MARGIN for roll, yaw and cant (samples outside are never inside the rail span)
    shift = ry0 - b0 + sigma * (rdY - Yw)
    k_lo = ti.max(ti.cast(ti.floor((rx0 + shift - SCAN_MARGIN - wx0) / wdx), ti.i32), 0)
    k_hi = ti.min(ti.cast(ti.ceil((rx0 + (nr - 1) * rdx + shift + SCAN_MARGIN - wx0) / wdx), ti.i32) + 1, nw)
    # block skipping (see scan_block_bound) and the warm start: only for wheelsets within a few mrad
    # of the track axes; otherwise, and when no contact is found (the lift measure needs every
    # sample), the samples are scanned one by one
    prune = tf[PF["fast_scan"]] > 0.5
    fast = prune and ti.abs(lx) < FAST_SCAN_MAX_ANGLE and ti.abs(lz) < FAST_SCAN_MAX_ANGLE
    k_from, k_to, is_warm = warm_window(tf, tin, warm, i_case, side, k_lo, k_hi, fast, Yw, Zw, phi, psi,
                                        rdY, rdZ, rdg)
    n_found = 0
    lam_max = -1.0e30
    searching = 1
    n_scanned = 0
    # the tracked search (zone_track); where its concave run is not the whole window, the parts
    # beside it are scanned (part 0: left, 1: right) and must hold no zone, else the whole window is
    # scanned (part 2, the search without tracking)
    part = 2
    k_best = -1
    pen = ti.Matrix([[0.0] * 4 for _ in range(3)])    # the tracked choice's penetration table
    s_from = k_from
    s_last = k_to - 1
    k_prev = ti.cast(warm[i_case, side, WF["k_chosen"]], ti.i32)
    tracked = tf[PF["tracked_zones"]] > 0.5
    # the record's certificate tables hold for its window as recorded (not one the scan range clips)
    whole = (k_from == ti.cast(warm[i_case, side, WF["k_first"]], ti.i32)
             and k_to == ti.cast(warm[i_case, side, WF["k_last"]], ti.i32) + 1)
    if is_warm == 1 and tracked and whole and k_prev > k_from and k_prev < k_to - 1:
        found, k_best, n_t, s_from, s_last, pen = zone_track(tf, tin, warm, i_case, side, k_prev, k_from, k_to,
                                                             model, sigma, Yw, Zw, lx, ly, lz, 1.0 - lx * lx, rdY, rdZ,
                                                             cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0,
                                                             rdx, o_rc, o_dz, it_v, _it_n)
        n_scanned += n_t
        if found == 1:
            part = 0
            if s_from <= k_from and s_last >= k_to - 1:
                out[i_case, side, 0, C["x_wheel"]] = k_best
                n_found = 1
                searching = 0
    while searching == 1:
        p_from = k_from
        p_to = k_to
        if part == 0:
            p_to = s_from
        elif part == 1:
            p_from = s_last + 1
        n_found, lam_max, near_lo, near_hi, n_s = segment_search(tf, tin, out, i_case, side, model, p_from, p_to,
                                                                 fast, prune, is_warm == 0 and fast, sigma, Yw, Zw,
                                                                 lx, ly, lz, rdY, rdZ, cg, sg)
        n_scanned += n_s
        searching = 0
        if part < 2:
            if n_found > 0:
                part = 2           # a zone beside the concave run: scan the whole window
                searching = 1
            elif part == 0:
                part = 1
                searching = 1
            else:
                out[i_case, side, 0, C["x_wheel"]] = k_best
                n_found = 1
        elif is_warm == 0:
            warm_record(warm, i_case, side, near_lo, near_hi, Yw, Zw, phi, psi, rdY, rdZ, rdg)
            if tracked and near_lo <= near_hi:
                # the tracked search's certificate tables, valid while the window stays warm
                k_ref = (near_lo + near_hi) // 2
                _t, _ry, _rz, px_ref, _pz, _f0, _in = scan_sample(tf, k_ref, sigma, Yw, Zw, lx, ly, lz, 1.0 - lx * lx,
                                                                  rdY, rdZ, cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0,
                                                                  rz0, nr, rx0, rdx, o_rc)
                window_maxima(tf, tin, warm, i_case, side, near_lo, near_hi, k_ref, px_ref, WARM_WINDOW, TRACK_SWEEP,
                              sigma, lx, ly, lz, cg, sg)
        elif n_found == 0:
            # no contact in the window: the lift measure needs the full scan
            k_from = k_lo
            k_to = k_hi
            is_warm = 0
            searching = 1
    if fast and n_found == 0:
        # no contact: the lift measure is the largest gap over every sample, skipped ones included
        lam_max = largest_vertical_penetration(tf, k_lo, k_hi, sigma, Yw, Zw, lx, ly, lz, 1.0 - lx * lx, rdY, rdZ,
                                               cg, sg, wx0, wdx, b0, r0, o_h, o_s, ry0, rz0, nr, rx0, rdx, o_rc, o_dz,
                                               it_v)
        n_scanned += k_hi - k_lo
    # the sample chosen, where one zone was found: the tracked search's start at the next step
    warm[i_case, side, WF["k_chosen"]] = -1.0
    if n_found == 1:
        warm[i_case, side, WF["k_chosen"]] = out[i_case, side, 0, C["x_wheel"]]
    # pass 2: refine and evaluate each contact, from the penetrations of its sample and neighbours:
    # the tracked search's own where the contact lies at the last choice k_prev (zone_track solved
    # k_prev and its neighbours in full: k_best >= 0), solved here otherwise
    for slot in range(n_found):
        k = ti.cast(out[i_case, side, slot, C["x_wheel"]], ti.i32)
        if not (k_best >= 0 and k == k_prev):
            pen = penetration_table(tf, tin, k, sigma, Yw, Zw, lx, ly, lz, rdY, rdZ, cg, sg)
        write_contact(tf, tin, out, i_case, side, slot, k, pen, model, sigma, Yw, Zw,
                      lx, ly, lz, rdY, rdZ, cg, sg, vY, vZ, vphi, vpsi, V, rvY, rvZ, quasi_static_creep)
    return n_found, lam_max, is_warm, n_scanned


@ti.func
def accumulate_totals(out: ti.template(), totals: ti.template(), i_case, side, n, Yw, Zw, r0):
    """Sum the patch forces of one wheel into totals[i_case, side] and the wheelset row totals[i_case, 2]."""
    for slot in range(n):
        FX = out[i_case, side, slot, C["force_x"]]
        FY = out[i_case, side, slot, C["force_y"]]
        FZ = out[i_case, side, slot, C["force_z"]]
        px = out[i_case, side, slot, C["pos_x"]]
        py = out[i_case, side, slot, C["pos_y"]] - Yw
        pz = out[i_case, side, slot, C["pos_z"]] - (r0 + Zw)
        sigma = 1.0 - 2.0 * side
        th = out[i_case, side, slot, C["contact_angle"]]
        ncY = -sigma * ti.sin(th)
        ncZ = ti.cos(th)
        mz = out[i_case, side, slot, C["mz"]]
        # (P - O) x F + M_z n_c, n_c = (0, ncY, ncZ)
        MX = py * FZ - pz * FY
        MY = pz * FX - px * FZ + mz * ncY
        MZ = px * FY - py * FX + mz * ncZ
        vals = ti.Vector([FX, FY, FZ, MX, MY, MZ])
        for q in ti.static(range(N_TOTAL)):
            totals[i_case, side, q] = totals[i_case, side, q] + vals[q]
            totals[i_case, 2, q] = totals[i_case, 2, q] + vals[q]


@ti.kernel
def _static_contact_kernel(tf: ti.types.ndarray(dtype=ti.f64, ndim=1),
                           tin: ti.types.ndarray(dtype=ti.i32, ndim=1),
                           states: ti.types.ndarray(dtype=ti.f64, ndim=2),
                           models: ti.types.ndarray(dtype=ti.i32, ndim=1),
                           out: ti.types.ndarray(dtype=ti.f64, ndim=4),
                           counts: ti.types.ndarray(dtype=ti.i32, ndim=2),
                           totals: ti.types.ndarray(dtype=ti.f64, ndim=3),
                           warm: ti.types.ndarray(dtype=ti.f64, ndim=3)):
    for i_case in range(states.shape[0]):
        r0 = tf[PF["r0"]]
        for side in range(2):
            c = S["rail_l_dy"] + 3 * side      # dY, dZ, d_gamma of this side's rail
            v = S["rail_l_vy"] + 2 * side      # vY, vZ
            n, _lam_max, _warm, _scanned = wheel_contacts(tf, tin, out, warm, i_case, side, models[i_case],
                               states[i_case, S["y"]], states[i_case, S["z"]],
                               states[i_case, S["roll"]], states[i_case, S["yaw"]],
                               states[i_case, S["vy"]], states[i_case, S["vz"]],
                               states[i_case, S["vroll"]], states[i_case, S["vyaw"]],
                               states[i_case, S["speed"]],
                               states[i_case, c], states[i_case, c + 1], states[i_case, c + 2],
                               states[i_case, v], states[i_case, v + 1], 1)
            counts[i_case, side] = n
            accumulate_totals(out, totals, i_case, side, n, states[i_case, S["y"]], states[i_case, S["z"]], r0)


def solve_static(tables: ContactTables, states: np.ndarray, models) -> dict:
    """Contacts of many wheelset states at once (host boundary, NumPy in and out).

    Returns ``{"contacts": (n, 2, MAX_CONTACTS, N_CONTACT_FIELDS), "counts": (n, 2),
    "totals": (n, 3, 6)}``; totals rows are left wheel, right wheel, wheelset (force on the
    wheelset from the rails and moment about its centre, track frame).
    """
    runtime.init()
    states = np.ascontiguousarray(np.atleast_2d(states), dtype=np.float64)
    if states.shape[1] != N_STATE:
        raise ValueError(f"states must have {N_STATE} columns, got {states.shape[1]}")
    n = states.shape[0]
    models = np.ascontiguousarray(np.broadcast_to(np.asarray(models, np.int32), (n,)))
    if np.any(~np.isin(models, MODELS)):
        raise ValueError("contact model must be 1, 2, 3, 4 or 5")
    out = np.zeros((n, 2, MAX_CONTACTS, N_CONTACT_FIELDS))
    counts = np.zeros((n, 2), np.int32)
    totals = np.zeros((n, 3, N_TOTAL))
    # every state stands alone: a cleared warm-start record per wheel (a full scan each)
    warm = np.zeros((n, 2, N_WARM))
    _static_contact_kernel(tables.floats, tables.ints, states, models, out, counts, totals, warm)
    return {"contacts": out, "counts": counts, "totals": totals}
