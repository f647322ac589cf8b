"""A batched maximiser of smooth two-parameter objectives (likelihoods of fragility fits).

Newton's method with a finite-difference gradient and Hessian (central differences, Nocedal &
Wright 2006 §8.1, Eqs. 8.7 and 8.21), a gradient-ascent step where the Hessian is not negative
definite, and step halving until the objective rises (a backtracking line search, ibid. §3.1).
It runs B problems at once: ``fun`` maps parameters of shape (B, 2) to objective values of
shape (B,), so a bootstrap of B replicates costs a handful of vectorised evaluations per
iteration. The capacity and the Firth-penalised likelihoods share it.
"""

from __future__ import annotations

import numpy as np

#: finite-difference step (parameters are O(1): ln theta, ln beta, probit coefficients)
FD_STEP = 1e-4
#: largest change of either parameter in one step
MAX_STEP = 1.0


def derivatives(fun, params: np.ndarray, h: float = FD_STEP):
    """(f, gradient (B, 2), Hessian (B, 2, 2)) of ``fun`` at ``params`` by central differences."""
    p = np.asarray(params, float)
    f0 = fun(p)
    e = np.eye(2) * h
    fp = [fun(p + e[i]) for i in range(2)]
    fm = [fun(p - e[i]) for i in range(2)]
    grad = np.stack([(fp[i] - fm[i]) / (2 * h) for i in range(2)], axis=-1)
    hess = np.empty(p.shape[:1] + (2, 2))
    for i in range(2):
        hess[:, i, i] = (fp[i] - 2 * f0 + fm[i]) / (h * h)
    cross = (fun(p + e[0] + e[1]) - fun(p + e[0] - e[1]) - fun(p - e[0] + e[1]) + fun(p - e[0] - e[1])) / (4 * h * h)
    hess[:, 0, 1] = hess[:, 1, 0] = cross
    return f0, grad, hess


def _ascent_step(grad: np.ndarray, hess: np.ndarray) -> np.ndarray:
    """Newton step -H^-1 g where H is negative definite, else a scaled gradient step."""
    a, b, d = hess[:, 0, 0], hess[:, 0, 1], hess[:, 1, 1]
    det = a * d - b * b
    concave = (a < 0) & (det > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        newton = np.stack([-(d * grad[:, 0] - b * grad[:, 1]) / det, -(-b * grad[:, 0] + a * grad[:, 1]) / det], -1)
    scale = 1.0 / (np.abs(a) + np.abs(d) + 1.0)
    gradient = grad * scale[:, None]
    step = np.where(concave[:, None] & np.all(np.isfinite(newton), -1)[:, None], newton, gradient)
    big = np.max(np.abs(step), axis=-1, keepdims=True)
    return step * np.minimum(1.0, MAX_STEP / np.maximum(big, 1e-300))


def maximise(fun, start: np.ndarray, tol: float = 1e-8, max_iter: int = 100):
    """Maximise ``fun`` from ``start`` (B, 2). Returns (params, f, hessian, converged), each per problem.

    Converged means the last accepted step moved both parameters by less than ``tol`` (relative
    to 1 + |parameter|) at a point where the Hessian is negative definite.
    """
    p = np.array(start, float).reshape(-1, 2)
    converged = np.zeros(len(p), bool)
    stuck = np.zeros(len(p), bool)
    f, grad, hess = derivatives(fun, p)
    for _ in range(max_iter):
        active = ~converged & ~stuck & np.isfinite(f)
        if not active.any():
            break
        step = np.where(active[:, None], _ascent_step(grad, hess), 0.0)
        t = np.ones(len(p))
        for _halving in range(40):
            f_new = fun(p + t[:, None] * step)
            worse = active & ~(f_new >= f - 1e-12 * np.abs(f))
            if not worse.any():
                break
            t = np.where(worse, 0.5 * t, t)
        accepted = active & (f_new >= f - 1e-12 * np.abs(f))
        stuck |= active & ~accepted
        moved = t[:, None] * step
        p = np.where(accepted[:, None], p + moved, p)
        small = np.all(np.abs(moved) < tol * (1.0 + np.abs(p)), axis=-1)
        f, grad, hess = derivatives(fun, p)
        concave = (hess[:, 0, 0] < 0) & (hess[:, 0, 0] * hess[:, 1, 1] - hess[:, 0, 1] ** 2 > 0)
        converged |= accepted & small & concave
    # a point where no step improves is the optimum to the precision of f, if the gradient is small
    flat = stuck & ~converged & (np.max(np.abs(grad), -1) < 1e-5 * (1.0 + np.abs(f)))
    concave = (hess[:, 0, 0] < 0) & (hess[:, 0, 0] * hess[:, 1, 1] - hess[:, 0, 1] ** 2 > 0)
    converged |= flat & concave
    return p, f, hess, converged
