"""Plain NumPy implementation of the contact search (seed Eqs. 1–5) and normal contact (Eqs. 6–9).

An independent second implementation of what :mod:`kernels.contact` does in Taichi, written
array-first (all profile samples of one wheel at once) instead of as a serial scan. The tests
use it to cross-check the Taichi search, the benchmarks as a baseline. It reads the same
:class:`kernels.contact_tables.ContactTables` but not the packed arrays.

The algorithm, shared by both implementations (the Taichi docstrings refer here):

1. **Contact trace** (seed Eqs. 1–2). For each wheel sample (axle coordinate d, rolling radius
   r, profile slope t = dr/dd) the point of its rolling circle whose surface normal is normal to
   the track axis X: rho_x = t l_x, rho_y = (-t l_x^2 l_y + l_z s)/(1 - l_x^2),
   rho_z = (-t l_x^2 l_z - l_y s)/(1 - l_x^2), s = sqrt(1 - l_x^2 (1 + t^2)), with the axle
   direction (l_x, l_y, l_z) = (-cos(phi) sin(psi), cos(phi) cos(psi), sin(phi)). Trace point
   P = O + d l + r rho; outward wheel normal n_w = (rho - t l) / sqrt(1 + t^2) (n_w,x = 0).
2. **Vertical search**: the rail surface on the vertical line through P (Newton in the rail's
   local frame on its cubic-Hermite profile, 2 iterations from the local-vertical gap, converged
   to 1e-16 m since the cant tilts the line by only 1/40); vertical penetration delta_z > 0
   when the rail surface lies above P; Delta Z = -delta_z (Eq. 5).
3. **Zones** (segment search): maximal runs of samples with Delta Z < 0. Model 1 keeps only the
   sample of largest delta_z over the whole wheel (single point); Models 2–4 keep one contact per
   zone (at most MAX_CONTACTS, in order of lateral position).
4. **Normal search** (Eq. 3, Models 3–4): the rail surface along -n_w from P (Newton, 3
   iterations from delta_z n_c,z, converged to 1e-17 m); the zone's contact is its sample of largest normal
   penetration. Models 1–2 take the sample of largest delta_z.
5. **Refinement**: a parabola through the chosen sample and its neighbours in the model's
   metric gives the sub-sample offset s in [-1/2, 1/2]; delta_z and delta_n are each evaluated
   on their own parabola at s; geometry (position, normal, rolling radius) is interpolated
   linearly in the sample index; segment labels are those of the nearest sample, curvatures the
   more convex of the two samples around the contact (at an arc joint: the side that can carry it).
6. **Compression** (Eq. 4 / Eq. 3): delta = delta_z / cos(theta) (Models 1–2, theta the contact
   angle in the track frame) or delta = delta_n (Models 3–4).
7. **Stiffness**: empirical K = G^(-3/2), G = 3.86e-8 r^-0.115 (Eq. 7, r = rolling radius at the
   contact) for Models 1–3; Hertz (Eq. 8, see :mod:`kernels.hertz`) for Model 4. F_N = K delta^1.5.
8. **Patch curvature** (default; off with the seed's curvature reading or
   ``Assembly(patch_curvature=False)``): the lateral curvatures entering Hertz's B are each
   profile's curvature averaged over the patch width with the weight 1 - (y/b)^2 (Hertz's line
   load across the patch), b projected on the profile abscissa; two passes, the first with b
   from the point curvatures of step 5. The ellipse and Model 4's K then follow the contact
   continuously across an arc joint (with point curvatures K jumps there: 9.1e10 -> 1.2e11 at
   the LMA's 1:40 / R450 tangent point, a force step of 30 % at unchanged compression). Where
   the averaged B would fall below a quarter of the point value (the patch reaching a conformal
   part of the pair, where Hertz does not hold) it is held at that floor.
"""

from __future__ import annotations

import math

import numpy as np

from kernels import hertz
from kernels.contact_tables import MAX_CONTACTS, NEWTON_NORMAL, NEWTON_VERTICAL, S, ContactTables

#: step 8 (patch-averaged curvatures): passes and the floor on B as a fraction of the point value
PATCH_PASSES = 2
PATCH_B_FLOOR = 0.25


def _hermite(tab: ContactTables, x):
    """Rail profile height and slope at local x (m), cubic Hermite; linear beyond the ends."""
    r = tab.rail
    x0 = r.x_mm[0] * 1e-3
    dx = r.step_mm * 1e-3
    z = r.h_mm * 1e-3
    dz = r.slope
    n = z.size
    u = (x - x0) / dx
    i = np.clip(np.floor(u).astype(np.int64), 0, n - 2)
    t = u - i
    inside = (u >= 0.0) & (u <= n - 1)
    tc = np.clip(t, 0.0, 1.0)
    t2, t3 = tc * tc, tc * tc * tc
    f = ((2 * t3 - 3 * t2 + 1) * z[i] + (t3 - 2 * t2 + tc) * dx * dz[i]
         + (-2 * t3 + 3 * t2) * z[i + 1] + (t3 - t2) * dx * dz[i + 1])
    fp = ((6 * t2 - 6 * tc) * z[i] + (3 * t2 - 4 * tc + 1) * dx * dz[i]
          + (-6 * t2 + 6 * tc) * z[i + 1] + (3 * t2 - 2 * tc) * dx * dz[i + 1]) / dx
    # linear extension outside the sampled span
    lo = u < 0.0
    hi = u > n - 1
    f = np.where(lo, z[0] + dz[0] * (x - x0), f)
    fp = np.where(lo, dz[0], fp)
    f = np.where(hi, z[-1] + dz[-1] * (x - (x0 + (n - 1) * dx)), f)
    fp = np.where(hi, dz[-1], fp)
    return f, fp, inside


def _rail_frame(tab: ContactTables, state, side):
    sigma = 1.0 if side == 0 else -1.0
    k = "l" if side == 0 else "r"
    gam = tab.assembly.cant_rad + state[S[f"rail_{k}_dgamma"]]
    return sigma, state[S[f"rail_{k}_dy"]], state[S[f"rail_{k}_dz"]], math.cos(gam), math.sin(gam)


def _to_local(tab, frame, Y, Z):
    sigma, dY, dZ, cg, sg = frame
    Yt = sigma * (Y - dY) - tab.rail_y0
    Zt = Z - dZ - tab.rail_z0
    return Yt * cg + Zt * sg, -Yt * sg + Zt * cg


def _dir_to_local(frame, vY, vZ):
    sigma, _, _, cg, sg = frame
    return sigma * vY * cg + vZ * sg, -sigma * vY * sg + vZ * cg


def _line_to_rail(tab, px, pz, ux, uz, lam, iters):
    """Newton for lam: the point p + lam u (local frame) on the rail surface."""
    for _ in range(iters):
        f, fp, _ = _hermite(tab, px + lam * ux)
        g = pz + lam * uz - f
        gp = uz - fp * ux
        lam = lam - g / gp
    _, _, inside = _hermite(tab, px + lam * ux)
    return lam, px + lam * ux, inside


def _wheel_samples(tab: ContactTables, side):
    w = tab.wheel
    sigma = 1.0 if side == 0 else -1.0
    x = w.x_mm * 1e-3
    d = sigma * (tab.assembly.rolling_half_span_m + x)
    r = tab.assembly.nominal_radius_m + w.h_mm * 1e-3
    t = sigma * w.slope
    return x, d, r, t


def _trace(state, tab, d, r, t):
    """Trace points (Y, Z) and wheel outward normals (nY, nZ) in the track frame, plus n_x check."""
    phi, psi = state[S["roll"]], state[S["yaw"]]
    lx = -math.cos(phi) * math.sin(psi)
    ly = math.cos(phi) * math.cos(psi)
    lz = math.sin(phi)
    D = 1.0 - lx * lx
    s = np.sqrt(np.maximum(1.0 - lx * lx * (1.0 + t * t), 0.0))
    rho_y = (-t * lx * lx * ly + lz * s) / D
    rho_z = (-t * lx * lx * lz - ly * s) / D
    Y = state[S["y"]] + d * ly + r * rho_y
    Z = tab.assembly.nominal_radius_m + state[S["z"]] + d * lz + r * rho_z
    q = np.sqrt(1.0 + t * t)
    nY = (rho_y - t * ly) / q
    nZ = (rho_z - t * lz) / q
    return Y, Z, nY, nZ


def _penetrations(tab, frame, Y, Z, nY, nZ, newton_iterations=None):
    """Vertical penetration, normal penetration, their rail local x, and validity, per sample.
    ``newton_iterations``: (vertical, normal) Newton iterations; None: NEWTON_VERTICAL, NEWTON_NORMAL
    (steps 2 and 4), what the kernels use."""
    it_v, it_n = newton_iterations if newton_iterations is not None else (NEWTON_VERTICAL, NEWTON_NORMAL)
    px, pz = _to_local(tab, frame, Y, Z)
    vx, vz = _dir_to_local(frame, 0.0, 1.0)
    f0, _, _ = _hermite(tab, px)
    lam_v, xv, in_v = _line_to_rail(tab, px, pz, vx, vz, f0 - pz, it_v)
    ux, uz = _dir_to_local(frame, -nY, -nZ)
    lam_n, xn, in_n = _line_to_rail(tab, px, pz, ux, uz, lam_v * (-nZ), it_n)
    return lam_v, lam_n, xv, xn, in_v, in_n


def _parabola(m_prev, m0, m_next):
    den = m_prev - 2.0 * m0 + m_next
    if den < 0.0:
        s = 0.5 * (m_prev - m_next) / den
        return min(max(s, -0.5), 0.5)
    return 0.0


def _on_parabola(m_prev, m0, m_next, s):
    return m0 + 0.5 * s * (m_next - m_prev) + 0.5 * s * s * (m_next - 2.0 * m0 + m_prev)


def search_wheel(tab: ContactTables, state, side: int, model: int, newton_iterations=None) -> list[dict]:
    """All contacts of one wheel: a list of dicts (SI), at most MAX_CONTACTS. ``newton_iterations``
    (vertical, normal): more than the kernels' (None) to check how far their solves are converged."""
    if model not in (1, 2, 3, 4):
        raise ValueError(f"unknown contact model {model}")
    frame = _rail_frame(tab, state, side)
    xw, d, r, t = _wheel_samples(tab, side)
    Y, Z, nY, nZ = _trace(state, tab, d, r, t)
    lam_v, lam_n, xv, xn, in_v, _ = _penetrations(tab, frame, Y, Z, nY, nZ, newton_iterations)
    pen = in_v & (lam_v > 0.0)
    n = xw.size
    if model == 1:
        if not pen.any():
            return []
        cand = np.where(pen, lam_v, -np.inf)
        picks = [int(np.argmax(cand))]
    else:
        padded = np.concatenate([[False], pen, [False]])
        starts = np.nonzero(~padded[:-1] & padded[1:])[0]
        ends = np.nonzero(padded[:-1] & ~padded[1:])[0]
        metric = lam_v if model == 2 else lam_n
        picks = []
        for a, b in zip(starts[:MAX_CONTACTS], ends[:MAX_CONTACTS]):
            picks.append(a + int(np.argmax(metric[a:b])))
    metric = lam_v if model <= 2 else lam_n
    fb = tab.wheel.flange_boundary_x
    flange_x = fb * 1e-3 if fb is not None else -1.0
    out = []
    for k in picks:
        if 0 < k < n - 1:
            s = _parabola(metric[k - 1], metric[k], metric[k + 1])
            dz = _on_parabola(lam_v[k - 1], lam_v[k], lam_v[k + 1], s)
            dn = _on_parabola(lam_n[k - 1], lam_n[k], lam_n[k + 1], s)
        else:
            s, dz, dn = 0.0, lam_v[k], lam_n[k]
        j = k + (1 if s >= 0 else -1)
        j = min(max(j, 0), n - 1)
        w_ = abs(s)
        lerp = lambda a: a[k] * (1.0 - w_) + a[j] * w_  # noqa: E731
        Yc, Zc, nYc, nZc, rc, tc = lerp(Y), lerp(Z), lerp(nY), lerp(nZ), lerp(r), lerp(t)
        nn = math.hypot(nYc, nZc)
        ncY, ncZ = -nYc / nn, -nZc / nn                    # contact normal, rail -> wheel
        sigma = frame[0]
        theta = math.atan2(-sigma * ncY, ncZ)
        kn = k if w_ < 0.5 else j
        x_rail = lerp(xn) if model >= 3 else lerp(xv)
        out.append(dict(
            index=k, offset=s, x_wheel=lerp(xw), rolling_radius=rc, contact_angle=theta,
            delta_vertical=dz, delta_normal=dn, pos_y=Yc, pos_z=Zc, normal_y=ncY, normal_z=ncZ,
            slope=tc, wheel_curvature=_wheel_curvature(tab, k, j), wheel_segment=int(tab.wheel.segment[kn]),
            x_rail=x_rail, zone=1 if lerp(xw) < flange_x else 0,
        ))
        _normal_contact(tab, out[-1], model)
    return out


def _wheel_curvature(tab, k, j):
    """The more convex of the wheel samples k and j around the contact (step 5: at an arc joint
    the admissible side), after the seed's sign reading where it is asked for."""
    kw = tab.wheel.curvature_per_m[[k, j]]
    if tab.assembly.seed_curvature_signs:
        kw = np.abs(kw)
    return float(kw.max())


def _rail_curvature(tab, x_rail):
    """The more convex of the two rail samples bracketing x_rail."""
    r = tab.rail
    u = (x_rail - r.x_mm[0] * 1e-3) / (r.step_mm * 1e-3)
    i0 = int(min(max(math.floor(u), 0), r.x_mm.size - 1))
    return float(max(r.curvature_per_m[i0], r.curvature_per_m[min(i0 + 1, r.x_mm.size - 1)]))


def _rail_sample(tab, x_rail):
    r = tab.rail
    u = (x_rail - r.x_mm[0] * 1e-3) / (r.step_mm * 1e-3)
    return int(min(max(math.floor(u + 0.5), 0), r.x_mm.size - 1))


def _normal_contact(tab: ContactTables, c: dict, model: int) -> None:
    """Add delta, K, normal force and the Hertz ellipse to contact ``c`` (in place)."""
    asm = tab.assembly
    ir = _rail_sample(tab, c["x_rail"])
    c["rail_curvature"] = _rail_curvature(tab, c["x_rail"])
    c["rail_segment"] = int(tab.rail.segment[ir])
    if model <= 2:
        delta = c["delta_vertical"] / math.cos(c["contact_angle"])      # seed Eq. (4)
    else:
        delta = c["delta_normal"]                                       # seed Eq. (3)
    delta = max(delta, 0.0)
    A = 0.5 / (c["rolling_radius"] * math.sqrt(1.0 + c["slope"] ** 2))  # 1/(2 R_wx), R_wx = r / cos(delta_w)
    B_point = max(0.5 * (c["wheel_curvature"] + c["rail_curvature"]), 1e-3 * A)
    B = B_point
    K, N, a, b = _hertz_contact(tab, model, c["rolling_radius"], delta, A, B)
    if asm.patch_curvature and not asm.seed_curvature_signs:
        # step 8: curvatures averaged over the patch, its width from the previous pass
        sr = float(tab.rail.slope[ir])
        for _ in range(PATCH_PASSES):
            half_w = max(b / math.sqrt(1.0 + c["slope"] ** 2), tab.wheel.step_mm * 1e-3)
            half_r = max(b / math.sqrt(1.0 + sr * sr), tab.rail.step_mm * 1e-3)
            kw = _patch_mean(tab.wheel, c["x_wheel"], half_w)
            kr = _patch_mean(tab.rail, c["x_rail"], half_r)
            B = max(0.5 * (kw + kr), PATCH_B_FLOOR * B_point)
            K, N, a, b = _hertz_contact(tab, model, c["rolling_radius"], delta, A, B)
        c.update(wheel_curvature=kw, rail_curvature=kr)
    c.update(delta=delta, k=K, normal_force=N, semi_axis_rolling=a, semi_axis_lateral=b,
             curvature_A=A, curvature_B=B)


def _hertz_contact(tab: ContactTables, model: int, r, delta, A, B):
    """K (Eq. 8 for Model 4, Eq. 7 otherwise), N = K delta^1.5 (Eq. 6), semi-axes a (rolling), b (lateral)."""
    asm = tab.assembly
    cos_th = abs(B - A) / (A + B)
    g, mcoef, ncoef, Sf = (float(v) for v in hertz.lookup_hertz(tab.hertz_table, cos_th))
    E, nu = asm.young_Pa, asm.poisson
    if model == 4:
        K = math.pi * E / (3.0 * (1.0 - nu * nu)) * Sf / math.sqrt(A + B)         # seed Eq. (8)
    else:
        K = (asm.empirical_coef * r ** asm.empirical_exp) ** -1.5                  # seed Eq. (7)
    N = K * delta ** 1.5                                                            # seed Eq. (6)
    c0 = (3.0 * N * (1.0 - nu * nu) / (2.0 * E * (A + B))) ** (1.0 / 3.0)
    major, minor = mcoef * c0, ncoef * c0
    a, b = (major, minor) if A < B else (minor, major)
    return K, N, a, b


def _patch_mean(prof, xc, half):
    """Step 8: the profile's curvature averaged over [xc - half, xc + half] (m) with the weight
    1 - ((x - xc)/half)^2, each sample's curvature held on its cell; every cell's overlap with the
    patch integrated in closed form."""
    h = prof.step_mm * 1e-3
    x = prof.x_mm * 1e-3
    lo = np.clip(x - 0.5 * h, xc - half, xc + half)
    hi = np.clip(x + 0.5 * h, xc - half, xc + half)
    prim = lambda z: (z - xc) - (z - xc) ** 3 / (3.0 * half * half)  # noqa: E731  (antiderivative of the weight)
    w = prim(hi) - prim(lo)
    return float(np.sum(w * prof.curvature_per_m) / np.sum(w))


def search_states(tab: ContactTables, states: np.ndarray, models, newton_iterations=None) -> list[list[list[dict]]]:
    """Contacts for many wheelset states: result[i][side] is a list of contact dicts
    (``newton_iterations``: see :func:`search_wheel`)."""
    states = np.atleast_2d(states)
    models = np.broadcast_to(np.asarray(models, int), (states.shape[0],))
    return [[search_wheel(tab, st, side, int(m), newton_iterations) for side in (0, 1)]
            for st, m in zip(states, models)]


def vertical_gaps(tab: ContactTables, state, side: int) -> tuple[np.ndarray, np.ndarray]:
    """Wheel profile abscissa (m) and the vertical gap ΔZ = −δ_z (m, seed Eq. 5; negative where the
    wheel sample penetrates the rail) of every wheel sample of one wheel; +inf where the sample does
    not lie over the rail."""
    frame = _rail_frame(tab, state, side)
    xw, d, r, t = _wheel_samples(tab, side)
    Y, Z, nY, nZ = _trace(state, tab, d, r, t)
    lam_v, _, _, _, in_v, _ = _penetrations(tab, frame, Y, Z, nY, nZ)
    return xw, np.where(in_v, -lam_v, np.inf)


def placed_profiles(tab: ContactTables, state, side: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The rail profile and the wheel's contact trace (seed Eqs. 1–2) of one side in the track frame
    (m), placed as the search places them: rail Y, rail Z, wheel Y, wheel Z."""
    sigma, dY, dZ, cg, sg = _rail_frame(tab, state, side)
    xr, zr = tab.rail.x_mm * 1e-3, tab.rail.h_mm * 1e-3
    rail_y = dY + sigma * (tab.rail_y0 + xr * cg - zr * sg)
    rail_z = dZ + tab.rail_z0 + xr * sg + zr * cg
    _, d, r, t = _wheel_samples(tab, side)
    wheel_y, wheel_z, _, _ = _trace(state, tab, d, r, t)
    return rail_y, rail_z, wheel_y, wheel_z
