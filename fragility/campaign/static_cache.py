"""On-disk cache of the derived static quantities a simulation starts from.

Every process used to re-derive the spin radius (a wheelset load solve) and the static
equilibrium of each contact model (track stiffness probed from the kernel, then a fixed point
over the contact solve): about 3000 small kernel launches, most of a warm start. Both depend only
on the contact tables, the vehicle and track parameter vectors and the kernel code, so they are
stored under a key hashing exactly those (the source of every ``kernels/*.py`` included: a change
to the physics is a new key). With one BLAS thread (kernels.runtime) the derivation is
deterministic, so a cached value equals a recomputed one bit for bit.

Folder: ``$FRAGILITY_CACHE_DIR`` or ``~/.cache/fragility``. Files are written atomically; an
unreadable or missing file is simply recomputed, and a cache that cannot be written is skipped.
"""

from __future__ import annotations

import hashlib
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

CACHE_ENV = "FRAGILITY_CACHE_DIR"
FORMAT = "static-v1"


def cache_dir() -> Path:
    d = os.environ.get(CACHE_ENV)
    return Path(d) if d else Path.home() / ".cache" / "fragility"


@lru_cache(maxsize=1)
def kernels_fingerprint() -> str:
    """Hash of the kernel sources (the physics that produced a cached value)."""
    import kernels

    h = hashlib.sha256(FORMAT.encode())
    for p in sorted(Path(kernels.__file__).parent.glob("*.py")):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def key(*arrays, label: str = "") -> str:
    h = hashlib.sha256(kernels_fingerprint().encode())
    h.update(label.encode())
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()[:40]


def load(name: str) -> dict | None:
    """The arrays stored under ``name``, or None."""
    path = cache_dir() / f"{name}.npz"
    try:
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError):
        return None


def save(name: str, arrays: dict) -> None:
    """Store ``arrays`` under ``name`` (atomic rename; silently skipped if the folder is not writable)."""
    from fragility.files import atomic_write

    d = cache_dir()
    try:
        d.mkdir(parents=True, exist_ok=True)
        atomic_write(d / f"{name}.npz", lambda fh: np.savez(fh, **arrays))
    except OSError:
        return


def load_static_states(name: str) -> dict:
    """{model: {"u", "z0", "roll0", "wheel_load_N"}} stored under ``name`` (empty if none)."""
    data = load(name) or {}
    out: dict = {}
    for k, v in data.items():
        model, _, field = k.partition("__")
        out.setdefault(int(model[1:]), {})[field] = v
    return out


def save_static_states(name: str, static: dict) -> None:
    save(name, {f"m{m}__{field}": np.asarray(v) for m, st in static.items() for field, v in st.items()})
