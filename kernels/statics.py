"""Static equilibrium of car and track under gravity: the starting state of every case.

The vehicle DOFs are measured from their static positions (suspension preloads balance gravity),
so only two things need solving: where each wheelset sits on its rails, and how far the track
deflects under the wheel loads. They are coupled through the contact; the iteration holds each
wheel's vertical load fixed at P = m_total g / 8:

    1. rails as they are -> each wheelset's height and roll so both its wheels carry P
       (:func:`kernels.wheelset_statics.solve_load`, with the rail displacement under each wheel);
    2. the contact force vectors at the patches -> linear track solve K u = f, K probed column by
       column from the very force routine the kernel integrates (so the two cannot disagree);
    3. repeat until the rail displacement under the wheels changes by less than 1e-13 m.
"""

from __future__ import annotations

import numpy as np

from kernels import contact, wheelset_statics
from kernels.contact_tables import C, S, ContactTables, zero_states
from kernels.layout import (FF_END, LAYER_NODE_DOF, RAIL_NODE_DOF, RPHI, RTV, RTW, RV, RW, TP, VP, base_offset,
                            n_dof, rail_offset, slab_offset)


def track_stiffness(tp: np.ndarray) -> np.ndarray:
    """Stiffness matrix of the window track (DOFs FF_END ...), probed from the kernel's track forces."""
    from kernels import runtime
    from kernels.track_probe import track_probe

    runtime.init()
    n = int(tp[TP["n_nodes"]])
    nd = n_dof(n)
    m = nd - FF_END
    X = np.zeros((m, nd))
    X[np.arange(m), FF_END + np.arange(m)] = 1.0
    V = np.zeros_like(X)
    F = np.zeros_like(X)
    track_probe(tp, X, V, F)
    return -F[:, FF_END:].T                       # K[:, j] = -F(e_j)


def hermite_weights(xi: float, s: float):
    return (1 - 3 * xi**2 + 2 * xi**3, s * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, s * (xi**3 - xi**2))


def _element(tp: np.ndarray, side: int, x_rel: float):
    """Window element under x_rel (head = 0): its two rail DOF groups and shape-function weights."""
    n = int(tp[TP["n_nodes"]])
    s = tp[TP["fastener_spacing_m"]]
    j = min(max(int(np.floor(x_rel / s)), 0), n - 2)
    xi = x_rel / s - j
    a, b = rail_offset(n, side, j) - FF_END, rail_offset(n, side, j + 1) - FF_END
    return a, b, hermite_weights(xi, s), xi


def rail_pose_at(u: np.ndarray, tp: np.ndarray, side: int, x_rel: float) -> tuple[float, float, float]:
    """(v, w, phi) of a rail at distance x_rel from the rear window node, head = 0 (NumPy twin of
    kernels.track.rail_motion without the free field)."""
    a, b, (n1, n2, n3, n4), xi = _element(tp, side, x_rel)
    w = n1 * u[a + RW] + n2 * u[a + RTW] + n3 * u[b + RW] + n4 * u[b + RTW]
    v = n1 * u[a + RV] + n2 * u[a + RTV] + n3 * u[b + RV] + n4 * u[b + RTV]
    phi = (1 - xi) * u[a + RPHI] + xi * u[b + RPHI]
    return v, w, phi


def add_rail_load(f: np.ndarray, tp: np.ndarray, side: int, x_rel: float, fy: float, fz: float, mx: float):
    """Point load on a rail by the shape functions (NumPy twin of kernels.track.add_rail_load)."""
    a, b, (n1, n2, n3, n4), xi = _element(tp, side, x_rel)
    for dof_w, dof_t, force in ((RW, RTW, fz), (RV, RTV, fy)):
        f[a + dof_w] += n1 * force
        f[a + dof_t] += n2 * force
        f[b + dof_w] += n3 * force
        f[b + dof_t] += n4 * force
    f[a + RPHI] += (1 - xi) * mx
    f[b + RPHI] += xi * mx


def static_state(tables: ContactTables, vp: np.ndarray, tp: np.ndarray, model: int,
                 wheel_x_rel: list[float], K: np.ndarray | None = None, tol_m: float = 1e-13,
                 max_iter: int = 30) -> dict:
    """Track deflection ``u`` (window DOFs) and wheelset height/roll ``z0``/``roll0`` at rest.

    ``wheel_x_rel``: positions of wheelsets 1..4 measured from the rear window node.
    """
    n = int(tp[TP["n_nodes"]])
    P = vp[VP["wheel_load_N"]]
    h_sc = tp[TP["rail_shear_centre_below_top_m"]]
    y_crown = tp[TP["rail_crown_y_m"]]
    if K is None:
        K = track_stiffness(tp)
    # clamped end nodes (logical slots 0 and n-1 with head = 0) are held at zero
    m = K.shape[0]
    free = np.ones(m, bool)
    for side in range(2):
        for j in (0, n - 1):
            o = rail_offset(n, side, j) - FF_END
            free[o:o + RAIL_NODE_DOF] = False
    for layer_offset in (slab_offset, base_offset):
        for j in (0, n - 1):
            o = layer_offset(n, j) - FF_END
            free[o:o + LAYER_NODE_DOF] = False
    Kf = K[np.ix_(free, free)]
    u = np.zeros(m)
    z0 = np.zeros(4)
    roll0 = np.zeros(4)
    prev = None
    for _ in range(max_iter):
        f = np.zeros(m)
        poses = []
        for k, xk in enumerate(wheel_x_rel):
            base = zero_states(1)[0]
            for side, tag in ((0, "l"), (1, "r")):
                v, w, phi = rail_pose_at(u, tp, side, xk)
                base[S[f"rail_{tag}_dy"]] = v - h_sc * phi
                base[S[f"rail_{tag}_dz"]] = w
                base[S[f"rail_{tag}_dgamma"]] = (1.0 - 2.0 * side) * phi
                poses.append((v, w, phi))
            st = wheelset_statics.solve_load(tables, model, 0.0, P, base_state=base, rel_tol=1e-9)
            z0[k], roll0[k] = st[S["z"]], st[S["roll"]]
            res = contact.solve_static(tables, st[None], model)
            for side in range(2):
                sig = 1.0 - 2.0 * side
                for slot in range(int(res["counts"][0, side])):
                    c = res["contacts"][0, side, slot]
                    fy, fz = -c[C["force_y"]], -c[C["force_z"]]
                    mx = (c[C["pos_y"]] - sig * y_crown) * fz - (c[C["pos_z"]] + h_sc) * fy
                    add_rail_load(f, tp, side, xk, fy, fz, mx)
        u_new = np.zeros(m)
        u_new[free] = np.linalg.solve(Kf, f[free])
        u = u_new
        cur = np.array(poses)
        if prev is not None and np.max(np.abs(cur - prev)) < tol_m:
            break
        prev = cur
    return {"u": u, "z0": z0, "roll0": roll0, "wheel_load_N": P}


