"""Where every number of the batch kernel lives: the state vector, the packed parameter slots, the
per-case arrays, the simulation constants, the peaks and the history channels (one home for each
offset; kernels.track and kernels.batch compile the offset functions below as they are).

One case's state is a flat float64 vector (positions X; velocities, accelerations alike):

====================  =====================  ==================================================
block                 size                   content
====================  =====================  ==================================================
vehicle               7 bodies x 5           body b, dof k at b*5 + k; bodies: 0 car body,
                                             1 front bogie, 2 rear bogie, 3..6 wheelsets 1..4
                                             (1 leading); dofs: y, z, roll, pitch, yaw
                                             (wheelset pitch is frozen: 31 active DOF)
free field            12                     uniform track response to the ground motion:
                                             left rail (v, w, phi), right rail, slab, base
rails                 2 x N x 5              side s, node p at rail_offset(N, s, p):
                                             w, dw/dx, v, dv/dx, phi
slab                  N x 3                  slab_offset(N, p): v, w, phi
base                  N x 3                  base_offset(N, p): v, w, phi
====================  =====================  ==================================================

N is the number of track nodes in the moving window (one per fastener). All displacements are
relative to the ground (uniform support motion) and to the static equilibrium under gravity.
"""

N_BODIES = 7
BODY_DOF = 5
CAR, BOGIE0 = 0, 1                            # bogie j (0 front, 1 rear) is body BOGIE0 + j
WHEELSET0 = 3
DY, DZ, DROLL, DPITCH, DYAW = 0, 1, 2, 3, 4

VEHICLE_END = N_BODIES * BODY_DOF            # 35
FREE_FIELD = VEHICLE_END                     # 12 dofs
FF_GROUP_DOF = 3                             # (v, w, phi) per free-field group
FF_RAIL_L, FF_SLAB, FF_BASE = 0, 6, 9        # rail side s: free_field_rail_offset(s)
FF_END = FREE_FIELD + 4 * FF_GROUP_DOF       # 47
RAIL_NODE_DOF = 5
RW, RTW, RV, RTV, RPHI = 0, 1, 2, 3, 4
LAYER_NODE_DOF = 3
LV, LW, LPHI = 0, 1, 2


def rail_offset(n_nodes: int, side: int, node: int) -> int:
    """First DOF (w) of rail ``side`` (0 left) at window node ``node``."""
    return FF_END + (side * n_nodes + node) * RAIL_NODE_DOF


def slab_offset(n_nodes: int, node: int) -> int:
    """First DOF (v) of slab node ``node``: after the 2 N rail nodes."""
    return FF_END + 2 * n_nodes * RAIL_NODE_DOF + node * LAYER_NODE_DOF


def base_offset(n_nodes: int, node: int) -> int:
    """First DOF (v) of base node ``node``: after the N slab nodes."""
    return FF_END + 2 * n_nodes * RAIL_NODE_DOF + (n_nodes + node) * LAYER_NODE_DOF


def free_field_rail_offset(side: int) -> int:
    """First DOF (v) of the free-field group of rail ``side`` (0 left)."""
    return FREE_FIELD + FF_RAIL_L + side * FF_GROUP_DOF


def n_dof(n_nodes: int) -> int:
    """Length of one case's state vector: one past the last base node."""
    return base_offset(n_nodes, n_nodes)


# rail_offset, slab_offset, base_offset and free_field_rail_offset are the one definition of the
# layout: host code calls them as they are, kernels.track wraps the very same functions with ti.func
# for the kernels (Taichi compiles their bodies as written). Each is self-contained integer
# arithmetic on module constants, so a wrapped function calls no plain Python function; the peak
# and history offsets below follow the same rule (kernels.batch wraps them).


#: vehicle parameter slots (names of fragility/data/vehicle_*.json) followed by derived values
VEHICLE_SLOTS = (
    "car_mass_kg", "car_roll_inertia_kgm2", "car_pitch_inertia_kgm2", "car_yaw_inertia_kgm2",
    "bogie_mass_kg", "bogie_roll_inertia_kgm2", "bogie_pitch_inertia_kgm2", "bogie_yaw_inertia_kgm2",
    "wheelset_mass_kg", "wheelset_roll_inertia_kgm2", "wheelset_yaw_inertia_kgm2",
    "bogie_half_distance_m", "wheelbase_half_m", "primary_half_span_m", "secondary_half_span_m",
    "yaw_damper_half_span_m", "car_cg_height_m", "bogie_cg_height_m", "secondary_height_m",
    "primary_vertical_N_per_m", "primary_vertical_Ns_per_m", "primary_lateral_N_per_m",
    "primary_lateral_Ns_per_m", "primary_longitudinal_N_per_m",
    "secondary_vertical_N_per_m", "secondary_vertical_Ns_per_m", "secondary_lateral_N_per_m",
    "secondary_longitudinal_N_per_m", "secondary_lateral_damper_Ns_per_m",
    "secondary_lateral_damper_saturation_N", "anti_roll_Nm_per_rad", "lateral_stop_gap_m",
    "lateral_stop_N_per_m", "yaw_damper_Ns_per_m", "yaw_damper_blowoff_N", "yaw_damper_blowoff_Ns_per_m",
    # derived on the host (fragility.campaign.params): the static wheel load P = m_total g / 8 is the
    # only way gravity enters the kernels (the DOFs are measured from the static equilibrium)
    "nominal_radius_m", "wheel_load_N",
)
VP = {name: i for i, name in enumerate(VEHICLE_SLOTS)}

TRACK_SLOTS = (
    "fastener_spacing_m", "rail_young_Pa", "rail_shear_modulus_Pa", "rail_density_kg_per_m3",
    "rail_mass_kg_per_m", "rail_I_vertical_m4", "rail_I_lateral_m4", "rail_torsion_J_m4",
    "rail_shear_centre_below_top_m", "fastener_vertical_N_per_m", "fastener_vertical_Ns_per_m",
    "fastener_lateral_N_per_m", "fastener_lateral_Ns_per_m", "fastener_roll_Nm_per_rad",
    "slab_mass_kg_per_node", "slab_roll_inertia_kgm2_per_node", "slab_bending_EI_Nm2",
    "slab_torsion_GJ_Nm2", "rail_seat_half_span_m", "mortar_vertical_N_per_m", "mortar_vertical_Ns_per_m",
    "mortar_lateral_N_per_m", "mortar_lateral_Ns_per_m", "mortar_width_m", "base_mass_kg_per_node",
    "base_roll_inertia_kgm2_per_node", "base_bending_EI_Nm2", "base_torsion_GJ_Nm2",
    "subgrade_vertical_N_per_m", "subgrade_vertical_Ns_per_m", "subgrade_lateral_N_per_m",
    "subgrade_lateral_Ns_per_m", "subgrade_width_m", "rail_rotary_inertia_factor",
    "window_behind_m", "window_ahead_m",
    # derived on the host
    "n_nodes", "rail_crown_y_m",
)
TP = {name: i for i, name in enumerate(TRACK_SLOTS)}


# ---------------------------------------------------------------------------------------------
# per-case arrays of the batch kernel (kernels.batch): read-only inputs, evolving state, outputs
# ---------------------------------------------------------------------------------------------

N_WHEELSETS = 4
N_WHEELS = 2 * N_WHEELSETS                   # wheel w = 2 * wheelset + side, side 0 left

#: inputs, set by the host once (int): contact model, lateral / vertical record (offset into the
#: packed record array, -1: none; sample count), history slot (-1: none)
CASE_INPUT_INT = ("model", "rec_offset", "rec_npts", "vrec_offset", "vrec_npts", "hist_slot")
CII = {k: i for i, k in enumerate(CASE_INPUT_INT)}
#: inputs (float): speed, duration, records' dt and scale, the car's start, irregularity grid and
#: fade-in, the static height and roll of each wheelset
CASE_INPUT_FLOAT = (("speed_mps", "duration_s", "rec_dt_s", "rec_scale", "vrec_dt_s", "vrec_scale", "x_car0_m",
                     "irr_step_m", "irr_ramp_m")
                    + tuple(f"ws{k}_{q}" for k in range(N_WHEELSETS) for q in ("z0_m", "roll0_rad")))
CIF = {k: i for i, k in enumerate(CASE_INPUT_FLOAT)}
#: evolving state besides the DOF vectors (int): status, steps done, ring-buffer head of the window
CASE_STATE_INT = ("status", "step", "head")
CSI = {k: i for i, k in enumerate(CASE_STATE_INT)}
#: evolving state (float): car-body centre and rear window node along the track, then the
#: tangential contact state of every patch slot below the rolling speed (kernels.tangential):
#: per wheelset, side and slot the elastic shift (m, contact frame e_X, t2), the wheel-profile
#: position of the patch it belongs to (m) and whether the slot held a patch at the last step
TANGENTIAL_FIELDS = ("ux", "uy", "x_wheel", "held")
N_TANGENTIAL = len(TANGENTIAL_FIELDS)
TS_UX, TS_UY, TS_X_WHEEL, TS_HELD = range(N_TANGENTIAL)
TANGENTIAL_SLOTS = 4                          # = kernels.contact_tables.MAX_CONTACTS (checked in kernels.batch)
CASE_STATE_FLOAT = (("x_car_m", "x_rear_m")
                    + tuple(f"t_ws{k + 1}{'lr'[s]}_{j}_{q}" for k in range(N_WHEELSETS) for s in range(2)
                            for j in range(TANGENTIAL_SLOTS) for q in TANGENTIAL_FIELDS))
CSF = {k: i for i, k in enumerate(CASE_STATE_FLOAT)}
TANGENTIAL0 = CSF["t_ws1l_0_ux"]
#: outputs besides peaks and histories (float64; the contact count is a small integer, exact)
#: contact_searches / warm_searches: wheel contact searches of the case, and those of them that
#: scanned a warm window only (kernels.contact.warm_window); samples_scanned: the wheel samples
#: they evaluated (kernels.contact.wheel_contacts), a deterministic measure of the search's work
CASE_OUTPUT = ("t_stop_s", "max_contacts", "contact_searches", "warm_searches", "samples_scanned")
CO = {k: i for i, k in enumerate(CASE_OUTPUT)}
STATUS_RUNNING, STATUS_DONE, STATUS_DERAILED, STATUS_DIVERGED = 0, 1, 2, 3

#: simulation constants (slots of the small ``sim`` array): the criteria of
#: fragility/data/simulation_criteria.json (passed in by the caller, no defaults here), then the
#: run's own settings
CRITERIA = ("flange_height_m", "derail_lateral_m", "diverge_limit", "qp_min_vertical_load_N")
SIM_SLOTS = CRITERIA + ("hist_decimation", "lane_pad", "profile_skip", "dt_s")
SP = {k: i for i, k in enumerate(SIM_SLOTS)}
#: profiling aid for benchmarks/: bits of sim["profile_skip"] switch stages off (never in production)
SKIP_CONTACT, SKIP_TRACK, SKIP_SUSPENSION = 1, 2, 4

# ---------------------------------------------------------------------------------------------
# peaks: one row per case, per-wheel blocks then the wheelset lateral force sums
# ---------------------------------------------------------------------------------------------

#: per-wheel peak fields: Q/P, dP/P, |Q| (N), P (N), wheel lift (m)
WHEEL_PEAKS = ("qp", "dpp", "fy", "fz", "lift")
N_WHEEL_PEAKS = len(WHEEL_PEAKS)
PK_QP, PK_DPP, PK_FY, PK_FZ, PK_LIFT = range(N_WHEEL_PEAKS)
PK_SUMQ = N_WHEELS * N_WHEEL_PEAKS            # |sum Q| of the 4 wheelsets follow the wheel blocks
N_PEAKS = PK_SUMQ + N_WHEELSETS


def wheel_peak(wheel: int, field: int) -> int:
    """Column of per-wheel peak ``field`` (PK_QP ... PK_LIFT) of wheel ``wheel``."""
    return wheel * N_WHEEL_PEAKS + field


def sum_q_peak(wheelset: int) -> int:
    """Column of the peak |sum Q| of ``wheelset`` (0 leading)."""
    return PK_SUMQ + wheelset


def wheel_peak_columns(field: int) -> slice:
    """The columns of per-wheel peak ``field`` for all eight wheels (NumPy slice)."""
    return slice(field, PK_SUMQ, N_WHEEL_PEAKS)


# ---------------------------------------------------------------------------------------------
# history of a recorded case: one row per recorded step, channels in SI
# ---------------------------------------------------------------------------------------------

#: per wheel: lateral and vertical contact force, wheel lift, number of contacts
HIST_WHEEL_FIELDS = ("fy", "fz", "lift", "n_contacts")
N_HIST_WHEEL = len(HIST_WHEEL_FIELDS)
HW_FY, HW_FZ, HW_LIFT, HW_N_CONTACTS = range(N_HIST_WHEEL)
#: per wheel and contact zone (0 tread, 1 flange): the largest patch's compression, stiffness, force
HIST_ZONE_FIELDS = ("delta", "k", "fn")
N_HIST_ZONE = len(HIST_ZONE_FIELDS)
HZ_DELTA, HZ_K, HZ_FN = range(N_HIST_ZONE)
N_ZONES = 2
N_ZONE_CHANNELS = N_ZONES * N_HIST_ZONE               # per wheel
#: the leading wheelset's contact state (kernels.contact_tables.STATE_FIELDS subset): enough to
#: redo its static contact solution at any recorded instant; the rail fields come per side
HIST_POSE_FIELDS = ("y", "z", "roll", "yaw", "rail_l_dy", "rail_l_dz", "rail_l_dgamma", "rail_r_dy", "rail_r_dz",
                    "rail_r_dgamma")
HP_Y, HP_Z, HP_ROLL, HP_YAW = range(4)
HP_RAIL_DY, HP_RAIL_DZ, HP_RAIL_DGAMMA = range(3)   # within a side's rail group
N_HP_RAIL = 3

H_TIME = 0
H_WHEEL = H_TIME + 1
H_ZONE = H_WHEEL + N_WHEELS * N_HIST_WHEEL
H_YWS = H_ZONE + N_WHEELS * N_ZONE_CHANNELS     # wheelset lateral relative to its rails
H_POSE = H_YWS + N_WHEELSETS
N_HIST = H_POSE + len(HIST_POSE_FIELDS)


def tangential_state(wheelset: int, side: int, slot: int, field: int) -> int:
    """Column of case_state_f holding TANGENTIAL_FIELDS[field] of a patch slot of one wheel."""
    return TANGENTIAL0 + ((wheelset * 2 + side) * TANGENTIAL_SLOTS + slot) * N_TANGENTIAL + field


def hist_wheel(wheel: int, field: int) -> int:
    """Channel of HIST_WHEEL_FIELDS[field] of wheel ``wheel``."""
    return H_WHEEL + wheel * N_HIST_WHEEL + field


def hist_zone(wheel: int, zone: int, field: int) -> int:
    """Channel of HIST_ZONE_FIELDS[field] of contact zone ``zone`` of wheel ``wheel``."""
    return H_ZONE + (wheel * N_ZONES + zone) * N_HIST_ZONE + field


def hist_rail_pose(side: int, field: int) -> int:
    """Channel of the leading wheelset's rail pose field (HP_RAIL_*) on ``side``."""
    return H_POSE + HP_YAW + 1 + side * N_HP_RAIL + field


#: channel names, in the order of the offsets above
HIST_CHANNELS = (("t",)
                 + tuple(f"{q}_w{k + 1}{'lr'[s]}" for k in range(N_WHEELSETS) for s in range(2)
                         for q in HIST_WHEEL_FIELDS)
                 + tuple(f"{q}_z{z + 1}_w{k + 1}{'lr'[s]}" for k in range(N_WHEELSETS) for s in range(2)
                         for z in range(N_ZONES) for q in HIST_ZONE_FIELDS)
                 + tuple(f"y_rel_ws{k + 1}" for k in range(N_WHEELSETS))
                 + tuple(f"ws1_{q}" for q in HIST_POSE_FIELDS))
assert len(HIST_CHANNELS) == N_HIST
