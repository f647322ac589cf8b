"""Wheelset/track assembly and the packed read-only tables the contact kernels read.

Frames (track frame, SI): X along the track in the running direction, Y lateral to the left,
Z up; Z = 0 at the top of the (canted) rails in their nominal position. The wheelset centre
sits at (0, Y_w, r0 + Z_w); Y_w, Z_w, roll phi (left end up positive) and yaw psi (about +Z)
are its displacements.

Left (side 0) and right (side 1) are mirror images: the factor ``sigma`` is +1 left, -1 right.
A wheel profile point at profile coordinate x (negative toward the flange) lies at axle
coordinate d = sigma (b0 + x), b0 being the rolling-circle half-span
(back-to-back / 2 + distance from the inner face to the rolling circle, 676.5 + 70 mm for LMA).
A rail profile point (x_r, z_r) (x_r negative toward the gauge face) maps to
    Y = dY + sigma (Y_r0 + x_r cos(g) - z_r sin(g)),   Z = dZ + Z_r0 + x_r sin(g) + z_r cos(g)
with g = cant + d_gamma (rail cant plus the rail's extra roll toward the track centre). The rail
origin (Y_r0, Z_r0) places the gauge point, ``gauge_depth_mm`` below the rail top, at
Y = ±gauge/2 (docs/physics.md §0, §2).

Everything a kernel needs is packed into one float64 array and one int32 array (header of
named slots followed by the data blocks), so the kernels take two ndarrays, never recompile
when a profile changes, and keep no Python-side state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from kernels import hertz, profiles, window_bounds

# ---------------------------------------------------------------- state columns (per wheelset)
STATE_FIELDS = (
    "y", "z", "roll", "yaw",                      # wheelset displacements (m, rad)
    "vy", "vz", "vroll", "vyaw",                  # their rates (m/s, rad/s)
    "speed",                                      # forward speed V (m/s)
    "rail_l_dy", "rail_l_dz", "rail_l_dgamma",    # left rail displacement and extra roll
    "rail_r_dy", "rail_r_dz", "rail_r_dgamma",    # right rail
    "rail_l_vy", "rail_l_vz", "rail_r_vy", "rail_r_vz",  # rail velocities at the contact
)
S = {name: i for i, name in enumerate(STATE_FIELDS)}
N_STATE = len(STATE_FIELDS)

# ---------------------------------------------------------------- per-contact outputs
#: the patch's linear creep law (kernels.creep_law), the last fields of a contact: f11, f22 (N),
#: f23 (N m), f33 (N m^2), f13 (N m), f31 (N m), f32 (N m) and the relaxation length (m)
CREEP_LAW_FIELDS = ("creep_f11", "creep_f22", "creep_f23", "creep_f33", "creep_f13", "creep_f31", "creep_f32",
                    "relaxation_length")
CONTACT_FIELDS = (
    "x_wheel",            # lateral position on the wheel profile (m, from its rolling circle)
    "rolling_radius",     # m
    "contact_angle",      # rad, positive toward the flange
    "delta",              # normal compression used for the force (m)
    "delta_vertical",     # maximum vertical penetration delta_z (m)
    "delta_normal",       # maximum normal penetration (m)
    "k",                  # normal contact stiffness (N/m^1.5)
    "normal_force",       # N
    "zone",               # 0 tread, 1 flange
    "wheel_segment",      # index into the wheel profile's segment names
    "rail_segment",
    "wheel_curvature",    # signed 1/m (convex +) as used by Hertz
    "rail_curvature",
    "semi_axis_rolling",  # a (m)
    "semi_axis_lateral",  # b (m)
    "creep_x", "creep_y", "creep_spin",          # creepages (-, -, 1/m)
    "fx", "fy", "mz",     # tangential forces (N) and spin moment (N m) in the contact frame
    "force_x", "force_y", "force_z",             # total contact force on the wheel, track frame
    "pos_x", "pos_y", "pos_z",                   # contact point, track frame (m)
    "x_rail",             # lateral position on the rail profile (m)
) + CREEP_LAW_FIELDS
C = {name: i for i, name in enumerate(CONTACT_FIELDS)}
N_CONTACT_FIELDS = len(CONTACT_FIELDS)
MAX_CONTACTS = 4

#: per-wheel warm-start record of the contact search (kernels.contact.warm_window): whether it
#: holds a window, the pose of the full scan that set it (wheelset lateral, vertical, roll, yaw;
#: its rail's lateral, vertical and roll offsets), the window's first and last wheel sample,
#: the wheel sample the last search chose (-1: none, or more than one zone; kernels.contact.zone_track),
#: and the tracked search's certificate tables of the window (kernels.window_concavity.window_maxima,
#: set with the window): its wheel maxima (|D2 h|, |D2 slope|, |slope|, |D slope|, |D h|), its number
#: of blocks (0: no certificate), then CERT_BLOCK_FIELDS for each of up to CERT_BLOCKS blocks
WARM_FIELDS = ("valid", "y", "z", "roll", "yaw", "rail_dy", "rail_dz", "rail_dgamma", "k_first", "k_last",
               "k_chosen", "cert_d2h_abs", "cert_d2slope_abs", "cert_slope_abs", "cert_dslope_abs", "cert_dh_abs",
               "cert_blocks")
#: per block of the certificate: the rail's f'' max (1e30 where the span below, widened by the
#: tracked search's sweep, leaves the rail's samples: no certificate for the block) and |f'| max over
#: the cells its trace points may reach while the window is warm, |f'| max over those widened by the
#: sweep, the wheel's D2 h max over its centres, |slope| max T over its samples and 1 / sqrt(1 + T^2)
CERT_BLOCK_FIELDS = ("f2_max", "f1_max", "f1_swept_max", "d2h_max", "slope_max", "slope_inv_q")
CB = {name: i for i, name in enumerate(CERT_BLOCK_FIELDS)}
N_CERT_BLOCK = len(CERT_BLOCK_FIELDS)
CERT_BLOCKS = 16
WF = {name: i for i, name in enumerate(WARM_FIELDS)}
WF["cert_block0"] = len(WARM_FIELDS)
N_WARM = len(WARM_FIELDS) + CERT_BLOCKS * N_CERT_BLOCK

#: per-wheel and per-wheelset force/moment totals (track frame; moments about the wheelset centre)
TOTAL_FIELDS = ("fx", "fy", "fz", "mx", "my", "mz")
N_TOTAL = len(TOTAL_FIELDS)

# ---------------------------------------------------------------- packed table layout
FLOAT_SLOTS = (
    "r0", "b0", "rail_y0", "rail_z0", "cant", "young", "poisson", "shear_modulus", "friction",
    "emp_coef", "emp_exp", "seed_signs", "wheel_x0", "wheel_dx", "rail_x0", "rail_dx",
    "hertz_th0", "hertz_dth", "kalker_q0", "kalker_dq", "flange_x", "speed_min", "spin_radius",
    "fast_scan", "patch_curvature", "warm_start", "wheel_slope_max", "wheel_lever_max", "wheel_radius_max",
    "spin_fade_speed", "coarse_zones", "tracked_zones",
)
INT_SLOTS = (
    "n_wheel", "n_rail", "n_hertz", "n_kalker",
    "w_h", "w_slope", "w_kappa", "r_z", "r_dz", "r_kappa",
    "h_g", "h_m", "h_n", "h_s", "k_c",
    "w_seg", "w_flange", "r_seg", "w_tv_cum", "r_tv_cum",
    "w_curv_tv_cum", "w_kmom", "r_kmom", "w_rmq", "r_rmq", "r_coef",
)
PF = {name: i for i, name in enumerate(FLOAT_SLOTS)}
PI = {name: i for i, name in enumerate(INT_SLOTS)}

#: the contact models the kernels run: the seed's 1-4 and 5 (Kik-Piotrowski, docs/physics.md §13)
MODELS = (1, 2, 3, 4, 5)

#: the rolling speed (m/s) below which the rolling spin terms of the batch kernel's tangential law
#: (kernels.tangential) fade out, in proportion to the speed (docs/physics.md §7.5)
SPIN_FADE_SPEED_MPS = 10.0
#: the least speed (m/s) that divides a slip velocity into a creepage (kernels.contact.creepages)
CREEP_SPEED_MIN_MPS = 0.1

#: wheel samples per block of the contact scan's block skipping (kernels.contact.scan_block_bound)
SCAN_BLOCK = 4
#: Newton iterations of the vertical and normal penetration solves (kernels.contact_numpy, steps
#: 2 and 4), the ranking solves of every search included (until 2026-12-22 the fast scan ranked
#: with 1 and 2: the same choices but where two samples' measures lay within the fewer iterations'
#: residual of each other, which the sine test of tests/test_simulator.py then met)
NEWTON_VERTICAL = 2
NEWTON_NORMAL = 3


@dataclass(frozen=True)
class Assembly:
    """Wheelset, track and material parameters (defaults: CRH2 on CHN60, docs/physics.md §0, §6–§7)."""

    gauge_mm: float = 1435.0
    back_to_back_mm: float = 1353.0
    nominal_radius_m: float = 0.43
    rail_cant: float = 1.0 / 40.0
    gauge_depth_mm: float = 16.0
    inner_face_to_rolling_circle_mm: float = 70.0
    young_Pa: float = 2.06e11
    poisson: float = 0.3
    friction: float = 0.3
    #: empirical contact constant G = coef * R^exp (m/N^(2/3)), worn-type tread (Zhai, S15; seed Eq. 7)
    empirical_coef: float = 3.86e-8
    empirical_exp: float = -0.115
    #: reproduce the seed paper's reading of the concave wheel arcs as convex (Model 4 only)
    seed_curvature_signs: bool = False
    #: Hertz curvatures averaged over the contact patch (load-weighted, kernels.contact.patch_curvature)
    #: instead of taken at the contact point; off with seed_curvature_signs (the seed's point reading)
    patch_curvature: bool = True
    #: radius that sets the wheelset's spin, Omega = V / spin_radius (m). The wheelsets have no
    #: spin DOF; the simulator sets this to the rolling radius of the centred wheelset so that a
    #: centred wheelset runs free of longitudinal creep. None: the nominal radius.
    spin_radius_m: float | None = None

    def __post_init__(self):
        checks = {
            "gauge_mm": self.gauge_mm > 0, "back_to_back_mm": self.back_to_back_mm > 0,
            "nominal_radius_m": self.nominal_radius_m > 0, "gauge_depth_mm": self.gauge_depth_mm > 0,
            "young_Pa": self.young_Pa > 0, "poisson": 0.0 <= self.poisson < 0.5,
            "friction": self.friction >= 0, "rail_cant": abs(self.rail_cant) < 0.2,
        }
        bad = [k for k, ok in checks.items() if not ok]
        if bad:
            raise ValueError(f"invalid assembly parameter(s): {', '.join(bad)}")

    @property
    def cant_rad(self) -> float:
        return math.atan(self.rail_cant)

    @property
    def rolling_half_span_m(self) -> float:
        return (self.back_to_back_mm / 2.0 + self.inner_face_to_rolling_circle_mm) * 1e-3


@dataclass(frozen=True)
class ContactTables:
    """Everything the contact search needs, in SI, for one wheel profile, one rail profile and one assembly."""

    assembly: Assembly
    wheel: profiles.SampledProfile
    rail: profiles.SampledProfile
    rail_y0: float
    rail_z0: float
    hertz_table: hertz.HertzTable
    kalker_table: hertz.KalkerTable
    floats: np.ndarray = field(repr=False)
    ints: np.ndarray = field(repr=False)

    @property
    def wheel_segment_names(self):
        return self.wheel.segment_names

    @property
    def rail_segment_names(self):
        return self.rail.segment_names


def place_rail(rail: profiles.SampledProfile, asm: Assembly) -> tuple[float, float]:
    """Rail origin (Y_r0, Z_r0) in the track frame for the left rail (m).

    The canted rail's highest point is put at Z = 0 and its gauge point (gauge_depth_mm below
    that, on the gauge side) at Y = gauge / 2.
    """
    g = asm.cant_rad
    x = rail.x_mm * 1e-3
    z = rail.h_mm * 1e-3
    yt = x * math.cos(g) - z * math.sin(g)
    zt = x * math.sin(g) + z * math.cos(g)
    z_top = float(zt.max())
    target = z_top - asm.gauge_depth_mm * 1e-3
    gauge_side = x < x[np.argmax(zt)]
    ys, zs = yt[gauge_side], zt[gauge_side]
    # the gauge face: the outermost (most negative x) crossing of the target depth
    above = zs >= target
    crossings = np.nonzero(above[1:] != above[:-1])[0]
    if crossings.size == 0:
        raise ValueError(f"rail profile {rail.name!r} does not reach {asm.gauge_depth_mm} mm below its top "
                         "on the gauge side: cannot place the gauge point")
    i = crossings[0]
    w = (target - zs[i]) / (zs[i + 1] - zs[i])
    y_gauge = ys[i] + w * (ys[i + 1] - ys[i])
    return asm.gauge_mm * 0.5e-3 - y_gauge, -z_top


def build_tables(wheel=None, rail=None, assembly: Assembly | None = None,
                 wheel_step_mm: float = 0.2, rail_step_mm: float = 0.05, fast_scan: bool = True,
                 warm_start: bool = True, coarse_zones: bool = False, tracked_zones: bool = False) -> ContactTables:
    """Sample the profiles and pack every table for the kernels.

    ``wheel`` and ``rail`` are analytic or sampled profiles (defaults: LMA and CHN60).
    ``fast_scan``: let the contact scan skip blocks of wheel samples that provably cannot touch
    the rail, and the normal solves of samples that provably cannot be their zone's deepest (same
    contacts as the sample-by-sample scan; False scans and solves every sample).
    ``warm_start`` (with ``fast_scan``, in the batch kernel): scan only the window of wheel samples
    near the contacts of an earlier full scan while a bound on the motion since proves that no
    sample outside it can touch (kernels.contact.warm_window; the same contacts again).
    ``coarse_zones`` (with ``fast_scan``): inside a zone, blocks of samples that are provably all
    penetrating are not ranked sample by sample; the zone's deepest sample is found by a climb
    and a branch and bound over the blocks (kernels.contact.zone_deepest; the same contacts on
    every state compared, tests/test_contact_search.py, benchmarks/contact_accuracy.py).
    ``tracked_zones`` (with ``warm_start``): in a warm window whose local-vertical gap is provably
    concave (kernels.window_concavity), the one zone's deepest sample is found from the last
    search's by ranking its neighbours until the gap's fall bounds every other sample below it
    (kernels.contact.zone_track; the same contacts again, tests/test_zone_tracking.py).
    """
    asm = assembly or Assembly()
    wheel = profiles.sample(wheel or profiles.lma_wheel(), wheel_step_mm)
    rail = profiles.sample(rail or profiles.chn60_rail(), rail_step_mm)
    if wheel.kind != "wheel" or rail.kind != "rail":
        raise ValueError("build_tables needs a wheel profile and a rail profile")
    rail_y0, rail_z0 = place_rail(rail, asm)
    ht = hertz.build_hertz_table()
    kt = hertz.build_kalker_table(asm.poisson)

    fl = np.zeros(len(FLOAT_SLOTS))
    fl[PF["r0"]] = asm.nominal_radius_m
    fl[PF["b0"]] = asm.rolling_half_span_m
    fl[PF["rail_y0"]] = rail_y0
    fl[PF["rail_z0"]] = rail_z0
    fl[PF["cant"]] = asm.cant_rad
    fl[PF["young"]] = asm.young_Pa
    fl[PF["poisson"]] = asm.poisson
    fl[PF["shear_modulus"]] = asm.young_Pa / (2.0 * (1.0 + asm.poisson))
    fl[PF["friction"]] = asm.friction
    fl[PF["emp_coef"]] = asm.empirical_coef
    fl[PF["emp_exp"]] = asm.empirical_exp
    fl[PF["seed_signs"]] = 1.0 if asm.seed_curvature_signs else 0.0
    fl[PF["wheel_x0"]] = wheel.x_mm[0] * 1e-3
    fl[PF["wheel_dx"]] = wheel.step_mm * 1e-3
    fl[PF["rail_x0"]] = rail.x_mm[0] * 1e-3
    fl[PF["rail_dx"]] = rail.step_mm * 1e-3
    fl[PF["hertz_th0"]] = ht.theta0_rad
    fl[PF["hertz_dth"]] = ht.dtheta_rad
    fl[PF["kalker_q0"]] = kt.q0
    fl[PF["kalker_dq"]] = kt.dq
    fl[PF["flange_x"]] = (wheel.flange_boundary_x if wheel.flange_boundary_x is not None else -1e3) * 1e-3
    fl[PF["speed_min"]] = CREEP_SPEED_MIN_MPS
    fl[PF["spin_fade_speed"]] = SPIN_FADE_SPEED_MPS
    fl[PF["spin_radius"]] = asm.spin_radius_m if asm.spin_radius_m is not None else asm.nominal_radius_m
    fl[PF["fast_scan"]] = 1.0 if fast_scan else 0.0
    fl[PF["patch_curvature"]] = 1.0 if asm.patch_curvature and not asm.seed_curvature_signs else 0.0
    fl[PF["warm_start"]] = 1.0 if warm_start and fast_scan else 0.0
    fl[PF["coarse_zones"]] = 1.0 if coarse_zones and fast_scan else 0.0
    fl[PF["tracked_zones"]] = 1.0 if tracked_zones and warm_start and fast_scan else 0.0
    # the largest wheel slope, lever (lateral distance from the wheelset centre) and radius of any
    # wheel sample: the constants of the warm start's motion bound (kernels.contact.pose_change_bound)
    fl[PF["wheel_slope_max"]] = float(np.max(np.abs(wheel.slope)))
    fl[PF["wheel_lever_max"]] = float(np.max(np.abs(asm.rolling_half_span_m + wheel.x_mm * 1e-3)))
    fl[PF["wheel_radius_max"]] = asm.nominal_radius_m + float(np.max(wheel.h_mm)) * 1e-3

    float_blocks = {
        "w_h": wheel.h_mm * 1e-3, "w_slope": wheel.slope, "w_kappa": wheel.curvature_per_m,
        "r_z": rail.h_mm * 1e-3, "r_dz": rail.slope, "r_kappa": rail.curvature_per_m,
        "r_coef": window_bounds.hermite_coefficients(rail.h_mm * 1e-3, rail.slope, rail.step_mm * 1e-3),
        "h_g": ht.g, "h_m": ht.m, "h_n": ht.n, "h_s": ht.S, "k_c": kt.C.reshape(-1),
        "w_tv_cum": slope_variation_cumulative(wheel.slope),
        # second derivative of the wheel's radius along the profile, h'' = kappa (1 + h'^2)^1.5
        "w_curv_tv_cum": slope_variation_cumulative(wheel.curvature_per_m * (1.0 + wheel.slope**2) ** 1.5),
        "r_tv_cum": hermite_slope_variation_cumulative(rail.h_mm * 1e-3, rail.slope, rail.step_mm * 1e-3),
        "w_kmom": curvature_moments_cumulative(wheel.x_mm * 1e-3, wheel.curvature_per_m),
        "r_kmom": curvature_moments_cumulative(rail.x_mm * 1e-3, rail.curvature_per_m),
        # range maxima of the tracked search's concavity certificate (kernels.window_bounds)
        "w_rmq": window_bounds.sparse_max_table(window_bounds.wheel_channels(wheel.h_mm * 1e-3, wheel.slope)),
        "r_rmq": window_bounds.sparse_max_table(window_bounds.rail_channels(rail.h_mm * 1e-3, rail.slope,
                                                                            rail.step_mm * 1e-3)),
    }
    flange_flag = (wheel.x_mm < (wheel.flange_boundary_x if wheel.flange_boundary_x is not None else -1e9))
    int_blocks = {"w_seg": wheel.segment, "w_flange": flange_flag.astype(np.int32), "r_seg": rail.segment}

    ints_header = np.zeros(len(INT_SLOTS), np.int32)
    ints_header[PI["n_wheel"]] = wheel.x_mm.size
    ints_header[PI["n_rail"]] = rail.x_mm.size
    ints_header[PI["n_hertz"]] = ht.g.size
    ints_header[PI["n_kalker"]] = kt.C.shape[0]
    parts = [fl]
    offset = fl.size
    for name, arr in float_blocks.items():
        ints_header[PI[name]] = offset
        parts.append(np.asarray(arr, float))
        offset += arr.size
    iparts = [ints_header]
    ioffset = ints_header.size
    for name, arr in int_blocks.items():
        ints_header[PI[name]] = ioffset
        iparts.append(np.asarray(arr, np.int32))
        ioffset += arr.size
    return ContactTables(assembly=asm, wheel=wheel, rail=rail, rail_y0=rail_y0, rail_z0=rail_z0,
                         hertz_table=ht, kalker_table=kt,
                         floats=np.concatenate(parts), ints=np.concatenate(iparts).astype(np.int32))


def slope_variation_cumulative(slope: np.ndarray) -> np.ndarray:
    """c[k] = sum over samples j < k of |slope[j+1] - slope[j]|: the slope's total variation
    between samples i and k is c[k] - c[i]."""
    return np.concatenate([[0.0], np.cumsum(np.abs(np.diff(np.asarray(slope, float))))])


def hermite_slope_variation_cumulative(z: np.ndarray, slope: np.ndarray, dx: float, sub: int = 16) -> np.ndarray:
    """Like :func:`slope_variation_cumulative` for the slope of the cubic Hermite interpolant the
    kernels evaluate between samples (its slope may overshoot the sample values)."""
    u = np.linspace(0.0, 1.0, sub + 1)[None, :]
    fp = window_bounds.hermite_slope(window_bounds.hermite_cells(z, slope, dx), u, dx)
    per_interval = np.abs(np.diff(fp, axis=1)).sum(axis=1)
    return np.concatenate([[0.0], np.cumsum(per_interval)])


def curvature_moments_cumulative(x_m: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """Cumulative moments of a sampled curvature, for patch averages in O(1).

    The curvature is taken as constant, kappa[k], on the cell [x_k - h/2, x_k + h/2] of each sample.
    Row k (k = 0 .. n) holds the integrals of kappa, kappa x and kappa x^2 from the first cell's left
    edge to the left edge of cell k, flattened row by row (3 (n + 1) values); inside a cell the
    kernel adds the partial cell exactly (kernels.contact.curvature_moments_at)."""
    x = np.asarray(x_m, float)
    k = np.asarray(kappa, float)
    h = float(x[1] - x[0])
    lo = x - 0.5 * h
    hi = x + 0.5 * h
    cells = np.stack([k * (hi - lo), k * (hi**2 - lo**2) / 2.0, k * (hi**3 - lo**3) / 3.0], axis=1)
    return np.concatenate([np.zeros((1, 3)), np.cumsum(cells, axis=0)]).reshape(-1)


def zero_states(n: int) -> np.ndarray:
    """An (n, N_STATE) array of centred wheelsets at rest on undisturbed rails."""
    return np.zeros((n, N_STATE))
