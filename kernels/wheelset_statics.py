"""Static wheelset positions: where a wheelset first touches, and where it carries a given load.

Host-side Newton iterations around the batched contact kernel (:func:`kernels.contact.solve_static`):
every iteration evaluates the base state and its finite-difference neighbours in one launch.

* :func:`touch_height` — the vertical position Z_w at which the wheelset, at given lateral
  shift, roll and yaw, first touches a rail (penetration is linear in Z_w: lowering the
  wheelset by e raises every vertical penetration by e).
* :func:`solve_load` — Z_w and roll phi at which each wheel carries the vertical force P
  (2P in total). Equal wheel loads are the elastic counterpart of the rigid-wheelset constraint
  that both wheels touch their rails; for a centred, unyawed wheelset the roll is zero.
"""

from __future__ import annotations

import numpy as np

from kernels import contact_numpy
from kernels.contact_tables import S, ContactTables, zero_states


def touch_height(tables: ContactTables, y: float, roll: float = 0.0, yaw: float = 0.0,
                 base_state: np.ndarray | None = None) -> tuple[float, float]:
    """Z_w of first touch of the left and of the right wheel (m) at the given y, roll, yaw.

    ``base_state`` supplies the rail displacements (default: undisturbed rails).
    """
    st = zero_states(1)[0] if base_state is None else np.array(base_state, float)
    st[S["y"]], st[S["roll"]], st[S["yaw"]], st[S["z"]] = y, roll, yaw, 0.0
    out = []
    for side in (0, 1):
        frame = contact_numpy._rail_frame(tables, st, side)
        _, d, r, t = contact_numpy._wheel_samples(tables, side)
        Y, Z, nY, nZ = contact_numpy._trace(st, tables, d, r, t)
        lam_v, _, _, _, inside, _ = contact_numpy._penetrations(tables, frame, Y, Z, nY, nZ)
        lam = np.where(inside, lam_v, -np.inf)
        if not np.isfinite(lam).any():
            raise ValueError("the wheel does not lie over its rail at this lateral position")
        out.append(float(lam.max()))
    return out[0], out[1]


#: lateral shifts beyond this are reached by continuation in steps of CONTINUATION_STEP_M
CONTINUATION_FROM_M = 4e-3
CONTINUATION_STEP_M = 2.5e-4


def solve_load(tables: ContactTables, model: int, y: float, wheel_load_N: float, yaw: float = 0.0,
               speed: float = 0.0, rel_tol: float = 0.05, base_state: np.ndarray | None = None) -> np.ndarray:
    """A state (N_STATE,) in which each wheel carries ``wheel_load_N`` vertically.

    Nested one-dimensional root finding, robust to the abrupt changes of the contact set near
    flange contact: for a roll phi, the height z at which the two wheels carry 2P together
    (monotone: lowering the wheelset loads both wheels); then the roll at which the left and
    right loads are equal (monotone: rolling the left end up unloads the left wheel).
    """
    from scipy.optimize import brentq

    from kernels import contact

    if wheel_load_N <= 0:
        raise ValueError("wheel load must be positive")
    b = tables.assembly.rolling_half_span_m

    def loads(z, phi):
        st = zero_states(1) if base_state is None else np.array(base_state, float)[None].copy()
        st[0, S["y"]], st[0, S["z"]], st[0, S["roll"]] = y, z, phi
        st[0, S["yaw"]], st[0, S["speed"]] = yaw, speed
        return st[0], contact.solve_static(tables, st, model)["totals"][0, :2, 2]

    def height_for_total(phi):
        z_top = max(touch_height(tables, y, phi, yaw, base_state))  # above this no wheel touches
        f = lambda z: loads(z, phi)[1].sum() - 2.0 * wheel_load_N  # noqa: E731
        z_lo = z_top - 1e-4
        while f(z_lo) < 0.0:
            z_lo -= 1e-4
            if z_top - z_lo > 5e-3:
                raise RuntimeError("wheelset load solve: no height carries the load")
        return brentq(f, z_lo, z_top, xtol=1e-13, rtol=1e-14)

    def imbalance(phi):
        fz = loads(height_for_total(phi), phi)[1]
        return (fz[0] - fz[1]) / wheel_load_N

    zl, zr = touch_height(tables, y, 0.0, yaw, base_state)
    phi0 = 0.5 * (zl - zr) / b                  # both wheels touch: z = zl - b phi = zr + b phi
    lo, hi = phi0 - 2e-4, phi0 + 2e-4
    for _ in range(40):
        if imbalance(lo) > 0.0:
            break
        lo -= 4e-4
    for _ in range(40):
        if imbalance(hi) < 0.0:
            break
        hi += 4e-4
    phi = brentq(imbalance, lo, hi, xtol=1e-14, rtol=1e-14)
    st, fz = loads(height_for_total(phi), phi)
    if np.max(np.abs(fz - wheel_load_N)) > rel_tol * wheel_load_N:
        raise RuntimeError(f"wheelset load solve did not converge at y = {y * 1e3:.3f} mm "
                           f"(wheel loads {fz[0]:.1f} N, {fz[1]:.1f} N)")
    return st
