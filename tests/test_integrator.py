"""Zhai's explicit two-step method (kernels/integrator.py) on an oscillator with a closed form."""

import math

import numpy as np
import pytest


def _run(omega, dt, steps):
    from kernels import runtime  # noqa: I001  (first: it quiets Taichi's banner)
    import taichi as ti
    from kernels.integrator import zhai_update

    runtime.init()

    @ti.kernel
    def oscillate(X: ti.types.ndarray(dtype=ti.f64, ndim=2), V: ti.types.ndarray(dtype=ti.f64, ndim=2),
                  A: ti.types.ndarray(dtype=ti.f64, ndim=2), Ap: ti.types.ndarray(dtype=ti.f64, ndim=2),
                  w2: ti.f64, dt: ti.f64, steps: ti.i32):
        for i in range(1):
            A[i, 0] = -w2 * X[i, 0]
            for s in range(steps):
                zhai_update(X, V, Ap, i, 0, A[i, 0], dt, s == 0)
                A[i, 0] = -w2 * X[i, 0]

    X, V, A, Ap = (np.zeros((1, 1)) for _ in range(4))
    X[0, 0] = 1.0
    oscillate(X, V, A, Ap, omega**2, dt, steps)
    return X[0, 0]


def test_second_order_accuracy():
    """x'' = -w^2 x, x(0) = 1: the error at t = 0.4 s against cos(w t) falls ~4x when dt halves
    (second order; at whole periods errors cancel, so a fractional period is used)."""
    w = 2 * math.pi
    errs = [abs(_run(w, dt, int(round(0.4 / dt))) - math.cos(w * 0.4)) for dt in (1e-3, 5e-4)]
    assert 3.5 < errs[0] / errs[1] < 4.5
    assert errs[1] < 1e-5


@pytest.mark.parametrize("w_dt, stable", [(1.9, True), (2.1, False)])
def test_stability_limit(w_dt, stable):
    """Undamped, psi = phi = 0.5: bounded for omega dt < 2, growing beyond (spectral radius of the
    step matrix, docs/physics.md §8)."""
    x = _run(w_dt, 1.0, 400)
    assert (abs(x) < 10.0) == stable
