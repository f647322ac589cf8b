"""The one place that initialises Taichi.

Every module that launches a kernel calls :func:`init` first; repeated calls are free. Taichi
1.7.4 is pinned (the last upstream release). Facts about it that shape this module:

* ``ti.init`` ignores CPU affinity and cgroup limits, so the thread count is set explicitly
  from :func:`os.sched_getaffinity`.
* Kernels are compiled on first use; the offline cache stays on so later processes start warm.
* Log level "warn" (set in kernels/__init__.py through TI_LOG_LEVEL, with the banner off), so
  stdout carries only what commands print.
* ``advanced_optimization=False``: Taichi's own IR optimisation passes took about 80 of the batch
  kernel's 90 s cold compile on this 2-core machine; without them it compiles in about 10 s and
  LLVM's optimiser still produces code of the same speed (measured as equal within the machine's
  noise, 16 cases x 1 s, three alternating runs each). Results agree to rounding (1e-13 relative
  on the peak forces after 1 s of El Centro: the two pipelines order a few sums differently).
* ``a[i] += v`` on an ndarray element compiles to an atomic add, even where one thread owns the
  element. Every kernel here gives each case to one thread, so the kernels write
  ``a[i] = a[i] + (v)`` instead (the same rounding): in the Zhai update alone the atomics cost
  about a fifth of a case-step (measured: 118 -> 96 us per case-step on one core, results
  unchanged to the last bit).
* Double precision throughout (``default_fp=ti.f64``): contact penetrations are tens of
  micrometres on radii of hundreds of millimetres.
* Asked for ``arch=ti.cuda`` where no CUDA device (or driver) exists, ``ti.init`` warns and runs
  on the CPU. :func:`init` refuses instead (:class:`ArchUnavailableError`), checking both before
  and after ``ti.init``, so a process never believes it is on a GPU when it is not.
* Its Python front end (the AST pass that turns a kernel's source into IR, run at every start: the
  offline cache skips only what follows) formats a source-position message for every expression
  node it builds, with ``textwrap`` and a caret line under the source (``get_pos_info``): 68 281
  calls for the batch kernel, 1.9-3.0 s of a 6.5-9.2 s warm start on this machine. They serve
  only as the text of compile errors in kernel code. :func:`cheap_source_positions` makes them the
  message's first line (file, line, function), without the caret lines (the fix the Quadrants
  fork of Taichi made upstream, pull request 857). The IR is the same but for the error text its
  statements carry, so the offline cache keys change once. Measured 2026-12-22, back to back:
  ``fragility simulate --model 4 --duration-s 0.01`` from a warm cache, 5.96 s -> 4.25 s.
* The offline cache lives in ``~/.cache/taichi/ticache``; ``ti.init`` reads the environment
  variable ``TI_OFFLINE_CACHE_FILE_PATH`` for another folder (the benchmark's cold start uses an
  empty one).
"""

from __future__ import annotations

import contextlib
import io
import os

_state: dict = {"arch": None}

ARCHS = ("cpu", "cuda")


class ArchUnavailableError(RuntimeError):
    """The requested Taichi backend does not exist on this machine (e.g. cuda without a GPU)."""


def available_cpu_threads() -> int:
    """Cores this process may actually use (affinity mask), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def arch_available(arch: str) -> bool:
    """Whether Taichi can run on ``arch`` here ("cpu" always; "cuda" needs a driver and a device)."""
    if arch == "cpu":
        return True
    if arch != "cuda":
        raise ValueError(f"unknown Taichi arch {arch!r} (expected one of {', '.join(ARCHS)})")
    import taichi as ti
    from taichi import _logging
    from taichi.lang import misc

    # the probe logs "libcuda.so lib not found" at warn level where there is no driver
    _logging.set_logging_level("error")
    try:
        return bool(misc.is_arch_supported(ti.cuda))
    finally:
        _logging.set_logging_level(os.environ.get("TI_LOG_LEVEL", "warn"))


def init(arch: str | None = None, threads: int | None = None) -> str:
    """Initialise Taichi once for this process and return the arch name in use.

    ``arch`` is ``"cpu"`` or ``"cuda"``; None means the arch already in use, else ``"cpu"`` (what
    library code that only needs *a* Taichi calls). A second call with the same arch does
    nothing; a call with a different arch after kernels have run is refused (Taichi cannot
    switch safely). Raises :class:`ArchUnavailableError` for cuda where no GPU is usable.
    """
    import taichi as ti

    if _state["arch"] is not None:
        if arch is not None and arch != _state["arch"]:
            raise RuntimeError(f"Taichi already initialised for {_state['arch']}, cannot switch to {arch}")
        return _state["arch"]
    arch = arch or "cpu"
    if arch not in ARCHS:
        raise ValueError(f"unknown Taichi arch {arch!r} (expected one of {', '.join(ARCHS)})")
    if not arch_available(arch):
        raise ArchUnavailableError(f"no usable CUDA GPU on this machine: Taichi cannot start arch {arch!r}")
    kwargs = dict(default_fp=ti.f64, default_ip=ti.i32, offline_cache=True, advanced_optimization=False)
    # ti.init prints "[Taichi] Starting on arch=..." on stdout, where commands print their JSON
    with contextlib.redirect_stdout(io.StringIO()):
        if arch == "cpu":
            kwargs["cpu_max_num_threads"] = threads or available_cpu_threads()
            ti.init(arch=ti.cpu, **kwargs)
        else:
            ti.init(arch=ti.cuda, **kwargs)
    from taichi.lang import impl

    if arch == "cuda" and impl.current_cfg().arch != ti.cuda:     # fell back to the CPU after all
        ti.reset()
        raise ArchUnavailableError("Taichi could not start on the CUDA GPU (it fell back to the CPU)")
    _state["arch"] = arch
    single_threaded_blas()
    cheap_source_positions()
    return arch


def cheap_source_positions() -> bool:
    """Make Taichi 1.7.4's per-node source-position message its cheap first line (module
    docstring): ``File "...", line N, in fn:``. Returns whether it applied (only on the pinned
    1.7.4, whose ASTTransformerContext.get_pos_info builds the full caret message)."""
    import taichi as ti
    from taichi.lang.ast import ast_transformer_utils as utils

    context = getattr(utils, "ASTTransformerContext", None)
    if tuple(ti.__version__) != (1, 7, 4) or context is None or not hasattr(context, "get_pos_info"):
        return False

    def get_pos_info(self, node):
        return f'File "{self.file}", line {node.lineno + self.lineno_offset}, in {self.func.func.__name__}:\n'

    context.get_pos_info = get_pos_info
    return True


def single_threaded_blas() -> None:
    """One BLAS thread for this process. OpenBLAS's worker threads busy-wait after every call
    (measured: 15 % of the CPU samples while the batch kernel ran after the static solve), taking
    cores from Taichi's pool; the dense solves here are small. It also makes the static solve's
    rounding independent of the core count."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return
    threadpool_limits(limits=1, user_api="blas")


def current_arch() -> str | None:
    """The arch Taichi was initialised with in this process, or None."""
    return _state["arch"]


def cpu_pool_threads() -> int:
    """Threads of the running CPU backend's pool (what ti.init was given, not what a later
    call asked for); the affinity count before Taichi starts."""
    if _state["arch"] is None:
        return available_cpu_threads()
    from taichi.lang import impl

    return max(1, int(impl.current_cfg().cpu_max_num_threads))
