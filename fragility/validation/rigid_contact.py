"""The rigid (undeformed) contact of a wheelset on its two rails, by brute force on dense profiles.

An independent check of the contact searches (:mod:`kernels.contact`, :mod:`kernels.contact_numpy`)
and of Model 5's patches as the load tends to zero: it shares nothing with them but the profile
definitions. For an unyawed wheelset the lowest point of every rolling circle lies in the track's
cross-section, so the contact problem is two-dimensional (e.g. Shabana, Zaazaa & Sugiyama,
*Railroad Vehicle Dynamics: A Computational Approach*, CRC 2008, ch. 5: the wheel profile curve
rolled with the wheelset, the rail profile curve canted and placed by the gauge):

1. each profile is sampled every ``step_mm`` (0.002 mm) from its analytic definition;
2. rail: turned by the cant toward the track centre, its highest point at Z = 0, the gauge point
   ``gauge_depth_mm`` below it at Y = gauge / 2 (left rail at +Y; the right one its mirror);
3. wheel: the profile point (x_w, h) lies at (b0 + x_w, -(r0 + h)) from the axle centre (left
   wheel; b0 = back-to-back / 2 + 70 mm), rolled by phi about the track axis, shifted by y;
4. the vertical gap of each wheel sample to the rail surface below it (linear interpolation of
   the dense rail); per wheel its minimum and where it lies;
5. the roll phi at which both wheels touch (equal minimum gaps; Brent's method to 1e-13 rad).

The contact angle is the rail surface's slope angle at the minimum (the two surfaces are tangent
there), positive where the rail rises outward (toward the flange on the left rail).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: dense sampling of both profiles, mm
STEP_MM = 0.002


@dataclass(frozen=True)
class RigidSetup:
    """Track and wheelset geometry of the rigid contact (mm, rad)."""

    gauge_mm: float = 1435.0
    gauge_depth_mm: float = 14.0
    back_to_back_mm: float = 1360.0
    inner_face_to_tape_mm: float = 70.0
    nominal_radius_mm: float = 460.0
    cant_rad: float = math.atan(1.0 / 40.0)


def _dense(profile, step_mm: float):
    """x, h, dh/dx of an analytic profile every ``step_mm``."""
    x = np.arange(profile.x_min, profile.x_max, step_mm)
    h, dh, _, _ = profile.evaluate(x)
    return x, h, dh


def placed_left_rail(rail_profile, setup: RigidSetup, step_mm: float = STEP_MM):
    """(Y, Z, angle) of the left rail surface in the track frame (mm, rad), sorted by Y."""
    x, h, dh = _dense(rail_profile, step_mm)
    g = setup.cant_rad
    # turn toward the track centre (-Y): the crown's normal (0, 1) becomes (-sin g, cos g)
    Y = x * math.cos(g) - h * math.sin(g)
    Z = x * math.sin(g) + h * math.cos(g)
    angle = np.arctan2(math.sin(g) + dh * math.cos(g), math.cos(g) - dh * math.sin(g))
    top = int(np.argmax(Z))
    Z = Z - Z[top]
    gauge_side = np.arange(Z.size) < top
    depth = -setup.gauge_depth_mm
    i = int(np.nonzero(gauge_side[:-1] & (Z[:-1] < depth) & (Z[1:] >= depth))[0][-1])
    y_gauge = Y[i] + (depth - Z[i]) * (Y[i + 1] - Y[i]) / (Z[i + 1] - Z[i])
    Y = Y - y_gauge + 0.5 * setup.gauge_mm
    return Y, Z, angle


class RigidWheelset:
    """Both wheels and rails sampled once; :meth:`contact` solves one lateral position."""

    def __init__(self, wheel_profile, rail_profile, setup: RigidSetup = RigidSetup(), step_mm: float = STEP_MM):
        self.setup = setup
        self.x_w, self.h_w, _ = _dense(wheel_profile, step_mm)
        self.rail_Y, self.rail_Z, self.rail_angle = placed_left_rail(rail_profile, setup, step_mm)
        self.b0 = 0.5 * setup.back_to_back_mm + setup.inner_face_to_tape_mm

    def _gap(self, y_mm: float, roll: float, side: int):
        """Minimum vertical gap of one wheel (side 0 left, 1 right) at z = 0 and where it lies:
        (gap, index of the wheel sample). The right side is solved as the mirrored left one."""
        s = 1.0 if side == 0 else -1.0
        u, w = self.b0 + self.x_w, -(self.setup.nominal_radius_mm + self.h_w)
        c, sn = math.cos(s * roll), math.sin(s * roll)
        Y = u * c - w * sn + s * y_mm               # in the mirrored frame of the right wheel
        Z = u * sn + w * c
        over = (Y >= self.rail_Y[0]) & (Y <= self.rail_Y[-1])
        gap = np.where(over, Z - np.interp(Y, self.rail_Y, self.rail_Z), np.inf)
        k = int(np.argmin(gap))
        return float(gap[k]), k, float(Y[k])

    def contact(self, y_mm: float) -> dict:
        """The rigid contact at lateral shift ``y_mm`` (toward the left rail): the roll at which both
        wheels touch and, per wheel, the contact's wheel abscissa x_w (mm), its lateral position on
        the track (mm, mirrored for the right wheel) and its contact angle (deg)."""
        from scipy.optimize import brentq

        f = lambda phi: self._gap(y_mm, phi, 0)[0] - self._gap(y_mm, phi, 1)[0]  # noqa: E731
        roll = brentq(f, -0.05, 0.05, xtol=1e-13, rtol=1e-12)   # the gaps' difference rises with phi
        out = {"y_mm": y_mm, "roll_rad": roll}
        for side, name in ((0, "left"), (1, "right")):
            gap, k, Yc = self._gap(y_mm, roll, side)
            out[name] = {"x_wheel_mm": float(self.x_w[k]), "track_y_mm": Yc,
                         "contact_angle_deg": math.degrees(float(np.interp(Yc, self.rail_Y, self.rail_angle)))}
        return out


def flange_jump(rigid: RigidWheelset, y_lo_mm: float, y_hi_mm: float, jump_mm: float = 2.0,
                grid_mm: float = 0.05, tol_mm: float = 1e-4) -> float | None:
    """Lateral shift (mm) in [y_lo, y_hi] at which the left wheel's rigid contact jumps by more than
    ``jump_mm`` along the wheel (tread to flange): the largest step of the contact's wheel abscissa
    between neighbours of a ``grid_mm`` grid, bisected to ``tol_mm`` (at each step the half with the
    larger change); None if no step exceeds ``jump_mm``."""
    x_of = lambda y: rigid.contact(y)["left"]["x_wheel_mm"]  # noqa: E731
    ys = np.arange(y_lo_mm, y_hi_mm + 0.5 * grid_mm, grid_mm)
    xs = np.array([x_of(y) for y in ys])
    k = int(np.argmax(np.abs(np.diff(xs))))
    if abs(xs[k + 1] - xs[k]) <= jump_mm:
        return None
    (a, xa), (b, xb) = (ys[k], xs[k]), (ys[k + 1], xs[k + 1])
    while b - a > tol_mm:
        m = 0.5 * (a + b)
        xm = x_of(m)
        if abs(xm - xa) > abs(xb - xm):
            b, xb = m, xm
        else:
            a, xa = m, xm
    return 0.5 * (a + b)
