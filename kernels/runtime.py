"""The one place that initialises Taichi.

Every module that launches a kernel calls :func:`init` first; repeated calls are free. Taichi
1.7.4 is pinned (the last upstream release). Facts about it that shape this module:

* ``ti.init`` ignores CPU affinity and cgroup limits, so the thread count is set explicitly
  from :func:`os.sched_getaffinity`.
* Kernels are compiled on first use; the offline cache stays on so later processes start warm.
* Log level "warn" (set in kernels/__init__.py through TI_LOG_LEVEL, with the banner off), so
  stdout carries only what commands print.
* Double precision throughout (``default_fp=ti.f64``): contact penetrations are tens of
  micrometres on radii of hundreds of millimetres.
"""

from __future__ import annotations

import contextlib
import io
import os

_state: dict = {"arch": None}


def available_cpu_threads() -> int:
    """Cores this process may actually use (affinity mask), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def init(arch: str = "cpu", threads: int | None = None) -> str:
    """Initialise Taichi once for this process and return the arch name in use.

    ``arch`` is ``"cpu"`` or ``"cuda"``. A second call with the same arch does nothing; a call
    with a different arch after kernels have run is refused (Taichi cannot switch safely).
    """
    import taichi as ti

    if _state["arch"] is not None:
        if arch != _state["arch"]:
            raise RuntimeError(f"Taichi already initialised for {_state['arch']}, cannot switch to {arch}")
        return _state["arch"]
    if arch not in ("cpu", "cuda"):
        raise ValueError(f"unknown Taichi arch {arch!r} (expected 'cpu' or 'cuda')")
    kwargs = dict(default_fp=ti.f64, default_ip=ti.i32, offline_cache=True)
    # ti.init prints "[Taichi] Starting on arch=..." on stdout, where commands print their JSON
    with contextlib.redirect_stdout(io.StringIO()):
        if arch == "cpu":
            kwargs["cpu_max_num_threads"] = threads or available_cpu_threads()
            ti.init(arch=ti.cpu, **kwargs)
        else:
            ti.init(arch=ti.cuda, **kwargs)
    _state["arch"] = arch
    return arch


def current_arch() -> str | None:
    """The arch Taichi was initialised with in this process, or None."""
    return _state["arch"]
