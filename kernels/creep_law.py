"""A contact patch's linear creep law, as the batch kernel's tangential law reads it (Taichi functions).

In the linear range (no slip) a patch's creep forces are linear in the creepages
(xi_x, xi_y, phi) (docs/physics.md §7.2, §13):

    F_x = -f11 xi_x + f13 phi,    F_y = -f22 xi_y - f23 phi,    M_z = f31 xi_x + f32 xi_y - f33 phi,

and in the transient law (:mod:`kernels.tangential`) the patch's stuck stiffness is f_jj / L, L the
relaxation length. A law is the tuple (f11, f22, f23, f33, f13, f31, f32, L), stored per contact in
the fields ``creep_f11`` ... ``relaxation_length`` (:data:`kernels.contact_tables.CONTACT_FIELDS`):

* Models 1–4, an elliptic Hertz patch: Kalker's coefficients (:func:`kalker_law`); symmetric, so
  f13 = f31 = 0 and f32 = f23, and L = 8 a / (3 pi);
* Model 5, a non-elliptic Kik–Piotrowski patch of strips: FASTSIM's linear theory on the strips
  (:func:`strip_law`, Kalker 1982).

Pure arithmetic, no tables: the callers (kernels.contact.write_contact) look up Kalker's C_ij.
"""

import math

import taichi as ti

from kernels.contact_tables import CREEP_LAW_FIELDS

#: relaxation length over the rolling semi-axis of an elliptic patch, L = 8 a / (3 pi): FASTSIM's
#: linear coefficient over its stuck (rigid-shift) stiffness, f11 / (pi a b / L1) (Kalker 1982;
#: the same ratio as strip_law's S2 / S1 on an ellipse)
RELAXATION_PER_SEMI_AXIS = 8.0 / (3.0 * math.pi)
#: a law's fields, in their order (kernels.contact_tables.CONTACT_FIELDS ends with them)
N_LAW = len(CREEP_LAW_FIELDS)
F11, F22, F23, F33, F13, F31, F32, RELAXATION = range(N_LAW)


@ti.func
def kalker_law(a, f11, f22, f23, f33):
    """The law of an elliptic patch with rolling semi-axis a and Kalker's coefficients f_ij
    (docs/physics.md §7.2: F_x = -f11 xi_x, F_y = -f22 xi_y - f23 phi, M_z = f23 xi_y - f33 phi)."""
    return ti.Vector([f11, f22, f23, f33, 0.0, 0.0, f23, RELAXATION_PER_SEMI_AXIS * a])


@ti.func
def flexibilities(shear_modulus, a, b, c11, c22, c23):
    """Kalker's (1982) flexibilities of the simplified theory on the ellipse (a rolling, b lateral):
    L1 = 8a / (3 G C11), L2 = 8a / (3 G C22), L3 = pi a sqrt(a/b) / (4 G C23), m/Pa
    (the NumPy reference: kernels.kik_piotrowski.flexibilities)."""
    G = shear_modulus
    return (8.0 * a / (3.0 * G * c11), 8.0 * a / (3.0 * G * c22),
            math.pi * a * ti.sqrt(a / b) / (4.0 * G * c23))


@ti.func
def strip_law(L1, L2, L3, s1, s2, s3, s2y, s2yy):
    """FASTSIM's linear law on a patch of strips (Kalker 1982; docs/physics.md §13).

    A strip of half-length a_j and width ds_j at lateral offset y_j (along the contact frame's t2,
    from the reference point) sticks throughout at small creepage: from its leading edge x = a_j
    the traction grows as p_x = -(xi_x / L1 - phi y_j / L3)(a_j - x),
    p_y = -(xi_y / L2)(a_j - x) - (phi / L3)(a_j^2 - x^2) / 2. Integrated over x,
    with the sums s1 = sum a_j ds_j, s2 = sum a_j^2 ds_j, s3 = sum a_j^3 ds_j, s2y = sum a_j^2 y_j ds_j,
    s2yy = sum a_j^2 y_j^2 ds_j:

        f11 = 2 s2 / L1,  f22 = 2 s2 / L2,  f23 = 2 s3 / (3 L3),  f33 = 2 s2yy / L3,
        f13 = 2 s2y / L3, f31 = 2 s2y / L1, f32 = 2 s3 / (3 L2)     (M_z = sum int (x p_y - y p_x)),

    and the rigid-shift stiffness (traction u / L1 over the area 2 s1) gives L = f11 / (2 s1 / L1)
    = s2 / s1. On an ellipse (a_j = a sqrt(1 - y^2/b^2)) f11, f22, f23 are Kalker's G a b C11,
    G a b C22, G (ab)^1.5 C23 and L = 8a / (3 pi); f33 = 8 a^2 b^3 / (15 L3) is FASTSIM's spin
    moment and f32 = 3 pi G a^2 b C22 / 32 its moment of lateral creep (not reciprocal to f23, as
    FASTSIM's three flexibilities are not)."""
    return ti.Vector([2.0 * s2 / L1, 2.0 * s2 / L2, 2.0 * s3 / (3.0 * L3), 2.0 * s2yy / L3, 2.0 * s2y / L3,
                      2.0 * s2y / L1, 2.0 * s3 / (3.0 * L2), s2 / s1])


@ti.func
def steady_forces(law, xi_x, xi_y, xi_sp):
    """The law's linear forces (F_x, F_y, M_z) at the creepages (module docstring)."""
    fx = -law[F11] * xi_x + law[F13] * xi_sp
    fy = -law[F22] * xi_y - law[F23] * xi_sp
    mz = law[F31] * xi_x + law[F32] * xi_y - law[F33] * xi_sp
    return fx, fy, mz
