"""Wheel and rail cross-section profiles: built from their defining arcs and lines, or from points.

Coordinates (both profiles, millimetres)
----------------------------------------
``x``  lateral position on the profile; **negative toward the flange** (wheel) or **toward the
       gauge face** (rail), i.e. negative toward the track centre once mounted.
``h``  height toward the other body: for a wheel the radius increment over the nominal rolling
       radius (``r = r0 + h``; the LMA flange crest is h = +28 mm), for a rail the height above
       the rail top (crown h = 0, h < 0 below it).

With ``h`` pointing at the other body, one sign rule serves both: the signed curvature is
``kappa = -h'' / (1 + h'^2)^(3/2)``, positive for a convex arc (centre on the material side) and
negative for a concave (hollow) one, "as seen from the other body". The LMA tread arc R450,
throat R90 and flange root R14 are concave; every CHN60 head arc is convex
(docs/physics.md, "Read first" and §1–§2).

This module is NumPy/SciPy only (no Taichi, no files): :mod:`fragility.profiles.files` reads
coordinate files and hands the points to :func:`profile_from_points`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


# --------------------------------------------------------------------------------------------
# Analytic segments
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Line:
    """Straight segment h = h0 + slope (x - x0) on [x0, x1]."""

    name: str
    x0: float
    x1: float
    h0: float
    slope: float

    def evaluate(self, x):
        x = np.asarray(x, float)
        return self.h0 + self.slope * (x - self.x0), np.full_like(x, self.slope), np.zeros_like(x)


@dataclass(frozen=True)
class Arc:
    """Circular arc of radius R, centre (xc, hc), on [x0, x1].

    ``convex`` arcs have their centre on the material side (h = hc + sqrt(R^2 - u^2));
    concave arcs on the other body's side (h = hc - sqrt(R^2 - u^2)), u = x - xc.
    """

    name: str
    x0: float
    x1: float
    xc: float
    hc: float
    R: float
    convex: bool

    def evaluate(self, x):
        x = np.asarray(x, float)
        u = x - self.xc
        root = np.sqrt(np.maximum(self.R**2 - u**2, 0.0))
        s = 1.0 if self.convex else -1.0
        h = self.hc + s * root
        dh = -s * u / root
        d2h = -s * self.R**2 / root**3
        return h, dh, d2h


@dataclass(frozen=True)
class Polynomial:
    """Polynomial segment h = sum_k c_k x^k on [x0, x1] (x in mm, power-series coefficients c_0, c_1, ...)."""

    name: str
    x0: float
    x1: float
    coefficients: tuple

    def evaluate(self, x):
        x = np.asarray(x, float)
        c = np.asarray(self.coefficients, float)[::-1]           # numpy.polyval: highest power first
        return np.polyval(c, x), np.polyval(np.polyder(c), x), np.polyval(np.polyder(c, 2), x)


@dataclass(frozen=True)
class AnalyticProfile:
    """A profile made of tangent (or kinked) analytic segments, ordered by increasing x."""

    name: str
    kind: str  # "wheel" or "rail"
    segments: tuple
    sources: tuple = ()
    #: x (mm) separating the flange zone (x below it) from the tread zone; wheels only
    flange_boundary_x: float | None = None

    @property
    def x_min(self) -> float:
        return self.segments[0].x0

    @property
    def x_max(self) -> float:
        return self.segments[-1].x1

    @property
    def segment_names(self) -> tuple:
        return tuple(s.name for s in self.segments)

    def segment_index(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        ends = np.array([s.x1 for s in self.segments[:-1]])
        return np.searchsorted(ends, x, side="left").astype(np.int32)

    def evaluate(self, x):
        """Height, slope, second derivative and segment index at ``x`` (mm)."""
        x = np.atleast_1d(np.asarray(x, float))
        idx = self.segment_index(x)
        h = np.empty_like(x)
        dh = np.empty_like(x)
        d2h = np.empty_like(x)
        for i, seg in enumerate(self.segments):
            m = idx == i
            if np.any(m):
                h[m], dh[m], d2h[m] = seg.evaluate(x[m])
        return h, dh, d2h, idx

    def breakpoints(self) -> list[dict]:
        """Every segment with its end points (mm) and radius: for display and documentation."""
        out = []
        for s in self.segments:
            h0 = float(s.evaluate(np.array([s.x0]))[0][0])
            h1 = float(s.evaluate(np.array([s.x1]))[0][0])
            row = {"segment": s.name, "x0_mm": s.x0, "x1_mm": s.x1, "h0_mm": h0, "h1_mm": h1}
            if isinstance(s, Arc):
                row.update(radius_mm=s.R, convex=s.convex, centre_mm=(s.xc, s.hc))
            elif isinstance(s, Polynomial):
                row.update(polynomial_degree=len(s.coefficients) - 1)
            else:
                row.update(slope=s.slope)
            out.append(row)
        return out


# --------------------------------------------------------------------------------------------
# LMA wheel (docs/physics.md §1.2)
# --------------------------------------------------------------------------------------------

def _tangent_x_on_arc(xc, R, convex, slope):
    """x on an arc where dh/dx equals ``slope``."""
    s = 1.0 if convex else -1.0
    # dh/dx = -s u / sqrt(R^2 - u^2) = slope  ->  u = -s * slope * R / sqrt(1 + slope^2)
    return xc - s * slope * R / math.sqrt(1.0 + slope * slope)


def lma_wheel() -> AnalyticProfile:
    """The LMA wheel profile, built from its arcs and lines.

    Defining elements (docs/physics.md §1.2, fitted to the public LMA coordinate table S1; each
    radius repeats to ±0.1 mm at two stations). Tangency is imposed exactly here, so the joints
    follow from the radii instead of being read off a drawing:

    ========  ==========================  =============================================
    segment   element                     how it is fixed
    ========  ==========================  =============================================
    R450      tread arc, concave          centre x = 15.50, passes through the rolling
                                          circle (x = 0, h = 0)
    1:40      tread line, slope -1/40     tangent to R450 (joint x = 4.2535)
    1:15      outer tread, slope -1/15    kink at x = 30.0 (no fillet in S1)
    chamfer   45° to the rim face         from x = 60.0 to 65.0 (drop 5 mm)
    R90       throat arc, concave         centre x = -5.50, internally tangent to R450
    R14       flange root arc, concave    centre x = -24.90, internally tangent to R90
    flank     straight, 70.0° flange      tangent to R14 (slope -tan 70°)
    R15       upper flange face, convex   tangent to the flank and to R12
    R12       flange crest, convex        apex h = 28.0 at x = -54.0
    R25       flange back, convex         tangent to R12 and to the inner face x = -70
    ========  ==========================  =============================================

    The profile ends at x = -69.5 mm, just short of the vertical inner face (the back of the
    flange never touches the running rail), and at the rim face x = +65 mm.
    """
    # R450 tread arc through the rolling circle
    R7, xc7 = 450.0, 15.50
    hc7 = math.sqrt(R7**2 - xc7**2)                      # 449.733 (S1 fit: 449.73)
    x_4_40 = _tangent_x_on_arc(xc7, R7, False, -1.0 / 40.0)   # 4.2535 (S1: 4.25)
    h_4_40 = hc7 - math.sqrt(R7**2 - (x_4_40 - xc7) ** 2)
    h_30 = h_4_40 - (30.0 - x_4_40) / 40.0
    h_60 = h_30 - 30.0 / 15.0
    # R90 throat, internally tangent to R450 (centre distance 360)
    R6, xc6 = 90.0, -5.50
    hc6 = hc7 - math.sqrt((R7 - R6) ** 2 - (xc7 - xc6) ** 2)  # 90.346 (S1: 90.33)
    x_67 = xc7 + (xc6 - xc7) * R7 / (R7 - R6)                 # joint on the centre line: -10.75
    # R14 flange root, internally tangent to R90 (centre distance 76)
    R5, xc5 = 14.0, -24.90
    hc5 = hc6 - math.sqrt((R6 - R5) ** 2 - (xc6 - xc5) ** 2)  # 16.864 (S1: 16.86)
    x_56 = xc6 + (xc5 - xc6) * R6 / (R6 - R5)                 # -28.47
    # 70° flank tangent to R14
    slope_flank = -math.tan(math.radians(70.0))               # -2.7475
    x_45 = _tangent_x_on_arc(xc5, R5, False, slope_flank)      # -38.056 (S1: -38.05)
    h_45 = hc5 - math.sqrt(R5**2 - (x_45 - xc5) ** 2)
    # R12 crest: apex (-54, 28)
    R2, xc2, hc2 = 12.0, -54.0, 16.0
    # R15 upper flange face: tangent to the flank line and internally tangent to R12.
    # Its centre lies on the line parallel to the flank at distance 15 on the material side,
    # and at distance 15 - 12 = 3 from the R12 centre.
    R3 = 15.0
    nrm = np.array([slope_flank, -1.0]) / math.hypot(slope_flank, 1.0)  # unit normal pointing to lower h
    p_line = np.array([x_45, h_45]) + R3 * nrm
    d_line = np.array([1.0, slope_flank]) / math.hypot(1.0, slope_flank)
    # solve |p_line + s d_line - c2| = 3 for s (take the root nearer the crest side)
    c2 = np.array([xc2, hc2])
    w = p_line - c2
    bq = 2.0 * w.dot(d_line)
    cq = w.dot(w) - (R3 - R2) ** 2
    roots = (-bq + np.array([-1.0, 1.0]) * math.sqrt(bq * bq - 4.0 * cq)) / 2.0
    cands = [p_line + s * d_line for s in roots]
    c3 = min(cands, key=lambda c: abs(c[0] - (-54.37)))        # S1 fit: (-54.37, 13.01)
    x_34 = _tangent_x_on_arc(c3[0], R3, True, slope_flank)      # -40.27
    x_23 = xc2 + (c3[0] - xc2) * R2 / (R2 - R3)                 # on the centre line (internal tangency)
    # R25 flange back: tangent to the inner face x = -70 and internally tangent to R12
    R1 = 25.0
    xc1 = -70.0 + R1
    hc1 = hc2 - math.sqrt((R1 - R2) ** 2 - (xc1 - xc2) ** 2)    # 6.619 (S1: 6.61)
    x_12 = xc2 + (xc1 - xc2) * R2 / (R2 - R1)                   # -62.31
    segments = (
        Arc("R25 flange back", -69.5, x_12, xc1, hc1, R1, True),
        Arc("R12 flange crest", x_12, x_23, xc2, hc2, R2, True),
        Arc("R15 flange face", x_23, x_34, float(c3[0]), float(c3[1]), R3, True),
        Line("70deg flank", x_34, x_45, h_45 + slope_flank * (x_34 - x_45), slope_flank),
        Arc("R14 flange root", x_45, x_56, xc5, hc5, R5, False),
        Arc("R90 throat", x_56, x_67, xc6, hc6, R6, False),
        Arc("R450 tread arc", x_67, x_4_40, xc7, hc7, R7, False),
        Line("1:40 tread", x_4_40, 30.0, h_4_40, -1.0 / 40.0),
        Line("1:15 tread", 30.0, 60.0, h_30, -1.0 / 15.0),
        Line("45deg chamfer", 60.0, 65.0, h_60, -1.0),
    )
    return AnalyticProfile(
        name="LMA",
        kind="wheel",
        segments=segments,
        sources=("docs/physics.md §1.2: circle/line fits to Legend19960404/Wheel-Rail-Interaction-Dataset "
                 "standard_profiles/LMA.txt (commit c33dfd2c); tangency imposed here",),
        flange_boundary_x=x_56,
    )


# --------------------------------------------------------------------------------------------
# CHN60 rail (docs/physics.md §2)
# --------------------------------------------------------------------------------------------

#: head half-width of CHN60 (head width 73 mm, docs/physics.md §2, source S17) [M]
CHN60_HALF_HEAD_MM = 36.5
#: lateral end of the R300 crown arc, taken from the EN 13674-1 60E1 construction of the same
#: R300-R80-R13 arc family (docs/physics.md §2, rohrbecka/EN13674 P60E1) [L: placeholder until
#: the GB 2585 / TB/T 2344 drawing value is available]
CHN60_CROWN_HALF_MM = 10.228
#: head side faces inclined 1:20 [M/L: GB 2585 drawing, as commonly reproduced]
CHN60_SIDE_SLOPE = 20.0
#: depth below the rail top where the profile stops (the head is 48.5 mm deep; no wheel reaches
#: lower than the 28 mm flange plus the rail's own lateral travel)
CHN60_DEPTH_MM = 42.0


def chn60_rail() -> AnalyticProfile:
    """The CHN60 (60 kg/m) rail head, built from its arcs: R300 crown, R80, R13 gauge corner, 1:20 side.

    Breakpoints and their sources (no public CHN60 coordinate table exists, docs/physics.md §2):

    * R300 crown, centre (0, -300), over |x| <= 10.228 mm — the 60E1 crown extent [L];
    * R80 arcs internally tangent to R300 (centres at distance 220 on the joint's radius);
    * R13 gauge-corner arcs internally tangent to R80, placed so the head is 73 mm wide:
      the R13 centre lies at |x| = 36.5 - 13 = 23.5 mm [M, head width from S17];
    * head side faces at 1:20, tangent to R13, down to 42 mm below the top [M/L].

    Derived (this construction): R80/R13 joint at |x| = 26.60 mm, 2.44 mm below the top;
    R13/side joint at |x| = 36.48 mm, 14.42 mm below the top; half-width 16 mm below the top
    36.56 mm (so the rail centre lines are 1435 + 2 x 36.56 mm apart before cant).
    The profile is symmetric; negative x is the gauge side once mounted.
    """
    R_c, R_m, R_g = 300.0, 80.0, 13.0
    a1 = math.asin(CHN60_CROWN_HALF_MM / R_c)
    c80 = (math.sin(a1) * (R_c - R_m), -R_c + math.cos(a1) * (R_c - R_m))
    xc13 = CHN60_HALF_HEAD_MM - R_g
    a2 = math.asin((xc13 - c80[0]) / (R_m - R_g))
    c13 = (xc13, c80[1] + math.cos(a2) * (R_m - R_g))
    x_m13 = c80[0] + R_m * math.sin(a2)
    # side face dh/dx = -20 (outer side, going outward and down); tangent point on R13
    x_side = _tangent_x_on_arc(c13[0], R_g, True, -CHN60_SIDE_SLOPE)
    h_side = c13[1] + math.sqrt(R_g**2 - (x_side - c13[0]) ** 2)
    x_end = x_side + (h_side + CHN60_DEPTH_MM) / CHN60_SIDE_SLOPE
    segs_right = [
        Arc("R300 crown", 0.0, CHN60_CROWN_HALF_MM, 0.0, -R_c, R_c, True),
        Arc("R80", CHN60_CROWN_HALF_MM, x_m13, c80[0], c80[1], R_m, True),
        Arc("R13 gauge corner", x_m13, x_side, c13[0], c13[1], R_g, True),
        Line("1:20 head side", x_side, x_end, h_side, -CHN60_SIDE_SLOPE),
    ]
    segs_left = []
    for s in reversed(segs_right):
        if isinstance(s, Arc):
            segs_left.append(Arc(s.name, -s.x1, -s.x0, -s.xc, s.hc, s.R, s.convex))
        else:
            h_at_x1 = s.h0 + s.slope * (s.x1 - s.x0)
            segs_left.append(Line(s.name, -s.x1, -s.x0, h_at_x1, -s.slope))
    crown = Arc("R300 crown", -CHN60_CROWN_HALF_MM, CHN60_CROWN_HALF_MM, 0.0, -R_c, R_c, True)
    segments = tuple(segs_left[:-1]) + (crown,) + tuple(segs_right[1:])
    return AnalyticProfile(
        name="CHN60",
        kind="rail",
        segments=segments,
        sources=("reconstructed: docs/physics.md §2 (R300/R80/R13 arc family, head width 73 mm S17, "
                 "60E1 crown extent); no CHN60 coordinate table is known",),
    )


#: the analytic constructions by name (lower case); the shipped coordinate tables and every name
#: users can give are listed in fragility/profiles/shipped.py
BUILTIN_PROFILES = {"lma": lma_wheel, "chn60": chn60_rail}
#: what each construction is, in words
BUILTIN_LABELS = {
    "lma": "LMA wheel, built from its arcs and lines (fits to the public LMA coordinate table)",
    "chn60": "CHN60 rail head, reconstructed from the R300/R80/R13 arc family (no coordinate table known)",
}


# --------------------------------------------------------------------------------------------
# Sampling
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SampledProfile:
    """A profile sampled on a uniform lateral grid, the form the contact kernels consume.

    All arrays have one entry per sample; lengths in millimetres.
    """

    name: str
    kind: str
    x_mm: np.ndarray
    h_mm: np.ndarray
    slope: np.ndarray                 # dh/dx
    curvature_per_m: np.ndarray       # signed, convex +, concave -  (1/m)
    segment: np.ndarray               # int index into segment_names
    segment_names: tuple
    flange_boundary_x: float | None = None
    sources: tuple = field(default_factory=tuple)

    @property
    def step_mm(self) -> float:
        return float(self.x_mm[1] - self.x_mm[0])

    @property
    def radius_m(self) -> np.ndarray:
        """Signed curvature radius (m): +convex, -concave, inf for straight segments."""
        with np.errstate(divide="ignore"):
            return np.where(np.abs(self.curvature_per_m) > 1e-9, 1.0 / self.curvature_per_m, np.inf)


def sample(profile, step_mm: float = 0.1) -> SampledProfile:
    """Sample an analytic profile on a uniform grid of ``step_mm`` covering its whole span."""
    if isinstance(profile, SampledProfile):
        return profile
    n = int(math.floor((profile.x_max - profile.x_min) / step_mm + 1e-9)) + 1
    x = profile.x_min + step_mm * np.arange(n)
    h, dh, d2h, idx = profile.evaluate(x)
    kappa_per_mm = -d2h / (1.0 + dh * dh) ** 1.5
    return SampledProfile(
        name=profile.name,
        kind=profile.kind,
        x_mm=x,
        h_mm=h,
        slope=dh,
        curvature_per_m=kappa_per_mm * 1000.0,
        segment=idx,
        segment_names=profile.segment_names,
        flange_boundary_x=profile.flange_boundary_x,
        sources=profile.sources,
    )


#: slope angle (deg) beyond which a loaded wheel profile counts as flange (LMA: the R90/R14
#: joint sits at 14.8°, so 15° reproduces the analytic boundary)
FLANGE_SLOPE_DEG = 15.0


def profile_from_points(name: str, kind: str, x_mm, h_mm, step_mm: float = 0.1,
                        smoothing_mm: float = 0.002) -> SampledProfile:
    """Build a sampled profile from measured or tabulated points.

    The points are fitted by a smoothing quintic spline (scipy ``make_smoothing_spline`` with a
    penalty chosen so the residual RMS is about ``smoothing_mm``), then differentiated
    analytically, so slope and curvature are robust to digitisation noise. Points must be a
    single-valued function of x (strictly increasing after sorting); the caller turns a
    ``ValueError`` into a user-facing message.
    """
    from scipy.interpolate import make_smoothing_spline

    x = np.asarray(x_mm, float)
    h = np.asarray(h_mm, float)
    if x.ndim != 1 or x.shape != h.shape or x.size < 8:
        raise ValueError("a profile needs at least 8 (x, h) points")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(h))):
        raise ValueError("profile points must be finite numbers")
    order = np.argsort(x, kind="stable")
    x, h = x[order], h[order]
    if np.any(np.diff(x) <= 0):
        raise ValueError("profile is not a single-valued function of lateral position "
                         "(repeated or overhanging x values)")
    # choose the smoothing penalty: increase lam until the residual RMS reaches smoothing_mm
    lam_lo, lam_hi = 1e-12, 1e3
    spline = None
    for _ in range(40):
        lam = math.sqrt(lam_lo * lam_hi)
        cand = make_smoothing_spline(x, h, lam=lam)
        rms = float(np.sqrt(np.mean((cand(x) - h) ** 2)))
        if rms > smoothing_mm:
            lam_hi = lam
        else:
            lam_lo = lam
            spline = cand
    if spline is None:
        spline = make_smoothing_spline(x, h, lam=lam_lo)
    n = int(math.floor((x[-1] - x[0]) / step_mm + 1e-9)) + 1
    xs = x[0] + step_mm * np.arange(n)
    hs = spline(xs)
    dh = spline.derivative(1)(xs)
    d2h = spline.derivative(2)(xs)
    kappa = -d2h / (1.0 + dh * dh) ** 1.5 * 1000.0
    flange_x = None
    segment = np.zeros(n, np.int32)
    names = ("measured",)
    if kind == "wheel":
        # flange zone: toward negative x from where the slope angle first exceeds FLANGE_SLOPE_DEG,
        # searching from the rolling circle (x = 0) toward the flange
        steep = np.degrees(np.arctan(np.abs(dh))) > FLANGE_SLOPE_DEG
        inboard = np.nonzero((xs < 0) & steep)[0]
        if inboard.size:
            flange_x = float(xs[inboard.max()])
            segment = np.where(xs < flange_x, 1, 0).astype(np.int32)
            names = ("measured tread", "measured flange")
    return SampledProfile(name=name, kind=kind, x_mm=xs, h_mm=hs, slope=dh, curvature_per_m=kappa,
                          segment=segment, segment_names=names, flange_boundary_x=flange_x,
                          sources=("user points, smoothing spline",))
