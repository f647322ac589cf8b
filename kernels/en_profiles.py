"""The European standard pair of the Manchester contact benchmark: S1002 wheel and 60E1 (UIC60) rail.

Both are built from their defining sections, in the coordinates of :mod:`kernels.profiles` (x
negative toward the flange / gauge face, h toward the other body):

* **S1002** (EN 13715:2006+A1:2010, Annex C; UIC 510-2): the profile function F(S) of eight
  sections A-H — a 1:15 line, two polynomials (degree 8 over the tread, 7 over the throat), the
  R13 flange root, a straight flank, the R20 flange face, the R12 crest and the R20.5 flange back.
  S is the lateral position from the tread reference point (taping line, 70 mm from the back of
  the flange), negative toward the flange, F the height above it: the standard's S and F are the
  workbench's x and h. Flange height 28 mm (the crest, section G: 16 + 12), flange thickness
  32.5 mm 10 mm above the tread reference point, qR 10.8 mm (EN 15313 reference dimensions).
* **60E1** (EN 13674-1:2011, profile 60E1 = UIC 60): the head is R300 over |x| <= 20.456/2, R80 to
  |x| = 52.053/2, R13 tangent to R80 down to the 1:20 head side, which it meets at the head's full
  width of 72 mm. The section is symmetric and upright; the track applies the 1:40 cant.

The standards' dimensions and coefficients are in the tables below; every joint follows from
them; ``tests/test_profiles_shipped.py`` checks the standards' reference dimensions and the
tangency of the sections.
"""

from __future__ import annotations

import math

from kernels.profiles import AnalyticProfile, Arc, FLANGE_SLOPE_DEG, Line, Polynomial


# --------------------------------------------------------------------------------------------
# S1002 wheel (EN 13715 Annex C)
# --------------------------------------------------------------------------------------------

#: section ends S (mm), from the back of the flange to the outer tread (EN 13715 Annex C)
S1002_BOUNDS_MM = (-70.0, -62.764705882, -49.662510381, -39.764473993, -38.426669071, -35.0, -26.0,
                   32.15796, 60.0)
#: section A: F = AA - BA S (the 1:15 outer tread)
S1002_A = (1.364323640, 0.066666667)
#: section B: F = AB - BB S + CB S^2 - DB S^3 + EB S^4 - FB S^5 + GB S^6 - HB S^7 + IB S^8
S1002_B = (0.0, 3.358537058e-02, 1.565681624e-03, 2.810427944e-05, 5.844240864e-08, 1.562379023e-08,
           5.309217349e-15, 5.957839843e-12, 2.646656573e-13)
#: section C: F = -AC - BC S - CC S^2 - DC S^3 - EC S^4 - FC S^5 - GC S^6 - HC S^7
S1002_C = (4.320221063e+03, 1.038384026e+03, 1.065501873e+02, 6.051367875, 2.054332446e-01,
           4.169739389e-03, 4.687195829e-05, 2.252755540e-07)
#: section D: F = AD - sqrt(BD^2 - (S + CD)^2) (R13 flange root, concave)
S1002_D = (16.446, 13.0, 26.210665)
#: section E: F = -AE - BE S (the flank, 70 deg: BE = tan 70 deg to 1e-9)
S1002_E = (93.576667419, 2.747477419)
#: sections F, G, H: F = A + sqrt(B^2 - (S + C)^2) (R20 flange face, R12 crest, R20.5 flange back)
S1002_F = (8.834924130, 20.0, 58.558326413)
S1002_G = (16.0, 12.0, 55.0)
S1002_H = (9.519259302, 20.5, 49.5)
#: where the built profile starts: 0.5 mm short of the vertical back face (as for LMA), whose
#: tangent is vertical (section H ends at S = -70 with an infinite slope)
S1002_X_MIN_MM = -69.5


def _convex_arc(name, x0, x1, coef) -> Arc:
    a, radius, c = coef
    return Arc(name, x0, x1, -c, a, radius, True)


def s1002_wheel() -> AnalyticProfile:
    """The S1002 wheel profile from its eight sections (EN 13715:2006+A1:2010 Annex C, UIC 510-2).

    ========  ======================================  ====================================
    section   element                                  S range (mm)
    ========  ======================================  ====================================
    H         R20.5 flange back, convex                -70 (here -69.5) .. -62.7647
    G         R12 flange crest, convex, apex (-55, 28) -62.7647 .. -49.6625
    F         R20 flange face, convex                  -49.6625 .. -39.7645
    E         straight flank, slope -2.747477 (70°)    -39.7645 .. -38.4267
    D         R13 flange root, concave                 -38.4267 .. -35
    C         throat, polynomial of degree 7           -35 .. -26
    B         tread, polynomial of degree 8, F(0) = 0  -26 .. 32.158
    A         outer tread, 1:15                        32.158 .. 60
    ========  ======================================  ====================================

    The flange zone starts where the slope angle passes FLANGE_SLOPE_DEG (15°), in section C, as
    for the coordinate-table wheels (:func:`kernels.profiles.profile_from_points`).
    """
    b = S1002_BOUNDS_MM
    aa, ba = S1002_A
    ae, be = S1002_E
    ad, bd, cd = S1002_D
    # section B's alternating signs and section C's all-negative ones, as power-series coefficients
    poly_b = tuple(c * (-1.0) ** k for k, c in enumerate(S1002_B))
    poly_c = tuple(-c for c in S1002_C)
    segments = (
        _convex_arc("H R20.5 flange back", S1002_X_MIN_MM, b[1], S1002_H),
        _convex_arc("G R12 flange crest", b[1], b[2], S1002_G),
        _convex_arc("F R20 flange face", b[2], b[3], S1002_F),
        Line("E 70deg flank", b[3], b[4], -ae - be * b[3], -be),
        Arc("D R13 flange root", b[4], b[5], -cd, ad, bd, False),
        Polynomial("C throat", b[5], b[6], poly_c),
        Polynomial("B tread", b[6], b[7], poly_b),
        Line("A 1:15 tread", b[7], b[8], aa - ba * b[7], -ba),
    )
    prof = AnalyticProfile(name="S1002", kind="wheel", segments=segments,
                           sources=("EN 13715:2006+A1:2010 Annex C (UIC 510-2): S1002 sections A-H",))
    return AnalyticProfile(name=prof.name, kind=prof.kind, segments=segments, sources=prof.sources,
                           flange_boundary_x=_slope_angle_x(prof, FLANGE_SLOPE_DEG, b[5], b[6]))


def _slope_angle_x(prof: AnalyticProfile, angle_deg: float, x_lo: float, x_hi: float) -> float:
    """x in [x_lo, x_hi] where the profile's slope angle is ``angle_deg`` (bisection; the slope
    falls monotonically there)."""
    target = math.tan(math.radians(angle_deg))
    for _ in range(60):
        mid = 0.5 * (x_lo + x_hi)
        if abs(float(prof.evaluate(mid)[1][0])) > target:
            x_lo = mid
        else:
            x_hi = mid
    return 0.5 * (x_lo + x_hi)


# --------------------------------------------------------------------------------------------
# 60E1 (UIC60) rail head (EN 13674-1)
# --------------------------------------------------------------------------------------------

#: head arcs and the lateral width each covers, mm (EN 13674-1:2011, 60E1 drawing)
UIC60_CROWN_R_MM, UIC60_CROWN_WIDTH_MM = 300.0, 20.456
UIC60_R80_MM, UIC60_R80_WIDTH_MM = 80.0, 52.053
UIC60_CORNER_R_MM = 13.0
#: head side faces inclined 1:20 (EN 13674-1, 60E1), tangent to the R13 corner
UIC60_SIDE_SLOPE = 20.0
#: head width, mm (EN 13674-1, 60E1): where the R13 corner meets the 1:20 side (a check, not an input)
UIC60_HEAD_WIDTH_MM = 72.0
#: depth below the rail top where the built profile stops (above the R3 fillet under the head,
#: about 37.5 mm down; the S1002 flange tip reaches 28 mm below the tread)
UIC60_DEPTH_MM = 36.0


def uic60_rail() -> AnalyticProfile:
    """The 60E1 (UIC60) rail head, upright: R300 crown, R80, R13 gauge corner, 1:20 side (EN 13674-1).

    The R300 centre is at (0, -300); each next arc is internally tangent to the one before at the
    width the standard gives (centre on the joint's radius); the side is tangent to R13. Derived:
    R300/R80 joint at |x| = 10.228 mm, 0.174 mm below the top; R80/R13 at 26.027 mm, 2.303 mm
    below; R13/side at 36.000 mm (head width 72.00 mm), 14.30 mm below.
    """
    rc, rm, rg = UIC60_CROWN_R_MM, UIC60_R80_MM, UIC60_CORNER_R_MM
    x1, x2 = 0.5 * UIC60_CROWN_WIDTH_MM, 0.5 * UIC60_R80_WIDTH_MM
    c300 = (0.0, -rc)
    c80 = _inner_centre(c300, rc, rm, x1)
    c13 = _inner_centre(c80, rm, rg, x2)
    s = UIC60_SIDE_SLOPE
    x3 = c13[0] + rg * s / math.hypot(1.0, s)             # R13 tangent point of slope -s
    h3 = c13[1] + rg / math.hypot(1.0, s)
    x_end = x3 + (h3 + UIC60_DEPTH_MM) / s
    right = [Arc("R300 crown", 0.0, x1, *c300, rc, True), Arc("R80", x1, x2, *c80, rm, True),
             Arc("R13 gauge corner", x2, x3, *c13, rg, True), Line("1:20 head side", x3, x_end, h3, -s)]
    left = []
    for seg in reversed(right[1:]):
        if isinstance(seg, Arc):
            left.append(Arc(seg.name, -seg.x1, -seg.x0, -seg.xc, seg.hc, seg.R, seg.convex))
        else:
            left.append(Line(seg.name, -seg.x1, -seg.x0, seg.h0 + seg.slope * (seg.x1 - seg.x0), -seg.slope))
    crown = Arc("R300 crown", -x1, x1, *c300, rc, True)
    return AnalyticProfile(name="UIC60", kind="rail", segments=tuple(left) + (crown,) + tuple(right[1:]),
                           sources=("EN 13674-1:2011 60E1: R300 / R80 / R13 head arcs over widths 20.456 and "
                                    "52.053 mm, 1:20 sides, head width 72 mm",))


def _inner_centre(centre, radius, inner_radius, x_joint):
    """Centre of the arc of ``inner_radius`` internally tangent to the convex arc (``centre``,
    ``radius``) at abscissa ``x_joint``: on the joint's radius, ``radius - inner_radius`` from ``centre``."""
    u = (x_joint - centre[0]) / radius
    w = math.sqrt(1.0 - u * u)
    d = radius - inner_radius
    return centre[0] + d * u, centre[1] + d * w


#: the constructions of this module by name (lower case), as kernels.profiles.BUILTIN_PROFILES
EN_PROFILES = {"s1002": s1002_wheel, "uic60": uic60_rail}
