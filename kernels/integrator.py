"""Zhai's new fast explicit two-step method (Zhai 1996, IJNME 39:4199–4214; docs/physics.md §8).

    X_{n+1} = X_n + V_n dt + (1/2 + psi) A_n dt^2 - psi A_{n-1} dt^2
    V_{n+1} = V_n + (1 + phi) A_n dt - phi A_{n-1} dt

then A_{n+1} from the equations of motion at (X_{n+1}, V_{n+1}, t_{n+1}). psi = phi = 0.5; the
first step uses psi = phi = 0 (no A_{-1}). For an undamped oscillator the scheme is stable up to
omega dt = 2 (checked numerically in tests/test_integrator.py). No physics here.
"""

import taichi as ti

PSI = 0.5
PHI = 0.5


@ti.func
def zhai_update(X: ti.template(), V: ti.template(), Ap: ti.template(), i, d, a, dt, first):
    """Advance DOF d of case i by one step with its current acceleration a; a is kept in Ap."""
    psi = PSI
    phi = PHI
    if first:
        psi = 0.0
        phi = 0.0
    ap = Ap[i, d]
    X[i, d] = X[i, d] + (V[i, d] * dt + ((0.5 + psi) * a - psi * ap) * dt * dt)
    V[i, d] = V[i, d] + ((1.0 + phi) * a - phi * ap) * dt
    Ap[i, d] = a
