"""Where every degree of freedom lives in a case's state vector, and the packed parameter slots.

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
rails                 2 x N x 5              side s, node p at FF_END + (s N + p) 5:
                                             w, dw/dx, v, dv/dx, phi
slab                  N x 3                  SLAB + 3 p: v, w, phi
base                  N x 3                  BASE + 3 p: v, w, phi
====================  =====================  ==================================================

N is the number of track nodes in the moving window (one per fastener). All displacements are
relative to the ground (uniform support motion) and to the static equilibrium under gravity.
"""

N_BODIES = 7
BODY_DOF = 5
CAR, BOGIE_FRONT, BOGIE_REAR = 0, 1, 2
WHEELSET0 = 3
DY, DZ, DROLL, DPITCH, DYAW = 0, 1, 2, 3, 4

VEHICLE_END = N_BODIES * BODY_DOF            # 35
FREE_FIELD = VEHICLE_END                     # 12 dofs
FF_RAIL_L, FF_RAIL_R, FF_SLAB, FF_BASE = 0, 3, 6, 9
FF_END = FREE_FIELD + 12                     # 47
RAIL_NODE_DOF = 5
RW, RTW, RV, RTV, RPHI = 0, 1, 2, 3, 4
LAYER_NODE_DOF = 3
LV, LW, LPHI = 0, 1, 2


def rail_offset(n_nodes: int, side: int, node: int) -> int:
    return FF_END + (side * n_nodes + node) * RAIL_NODE_DOF


def slab_offset(n_nodes: int, node: int) -> int:
    return FF_END + 2 * n_nodes * RAIL_NODE_DOF + node * LAYER_NODE_DOF


def base_offset(n_nodes: int, node: int) -> int:
    return FF_END + 2 * n_nodes * RAIL_NODE_DOF + n_nodes * LAYER_NODE_DOF + node * LAYER_NODE_DOF


def n_dof(n_nodes: int) -> int:
    return FF_END + n_nodes * (2 * RAIL_NODE_DOF + 2 * LAYER_NODE_DOF)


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
    # derived on the host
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
