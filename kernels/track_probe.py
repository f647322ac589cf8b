"""The track's internal forces for many displacement vectors: the window track's stiffness, probed.

One Taichi kernel over the rows of ``X``: each row is a displacement (and ``V`` a velocity) of
the whole state vector, and ``F`` receives the track forces :func:`kernels.track.track_forces`
gives for it. :func:`kernels.statics.track_stiffness` puts unit displacements in and reads the
stiffness matrix out, so the static solution uses exactly the force law the batch simulator
integrates. Its own module, so that the statics need nothing of the batch simulator.
"""

import taichi as ti

from kernels.track import track_forces


@ti.kernel
def track_probe(tp: ti.types.ndarray(dtype=ti.f64, ndim=1), X: ti.types.ndarray(dtype=ti.f64, ndim=2),
                V: ti.types.ndarray(dtype=ti.f64, ndim=2), F: ti.types.ndarray(dtype=ti.f64, ndim=2)):
    """Track internal forces for many displacement vectors (columns of the stiffness matrix)."""
    for i in range(X.shape[0]):
        for d in range(X.shape[1]):
            F[i, d] = 0.0
        track_forces(tp, X, V, F, i, 0)
