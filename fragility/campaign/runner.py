"""Run a campaign into a results store: batches through the batch simulator, locally or on Dask.

The flow (docs/design.md §4, §6)::

    campaign ─► records, case table ─► store (new / resume / refuse) ─► pending batches
             ─► executor: simulate_batch(batch) on each ─► batch files ─► summary

:func:`simulate_batch` is the unit of work: it runs one batch through the simulator and writes
the batch file to the store *itself*, returning only a small summary. The ``local`` executor
calls it batch after batch in this process; the ``dask`` executor submits it to a
dask.distributed cluster (``--scheduler ADDRESS``, or ``--workers N`` for a LocalCluster started
and closed for the run), where each worker writes its batches to the shared store. The client
therefore never holds the results, only summaries.

Taichi rules (measured with 1.7.4): a process that forks after ``ti.init`` hangs in the child,
and Taichi must compile on the thread that initialised it. So nothing here imports Taichi; the
simulator initialises it lazily inside the task, on the worker's only thread (workers run one
thread each), with Taichi's own thread count set to the worker's share of its host's cores.

The simulator is injectable (``simulate=``): any function with the contract of
``fragility.campaign.simulation.simulate_cases`` — ``simulate(cases, settings, progress) -> DataFrame``
with ``case_id`` and every maximum/flag column of :mod:`fragility.campaign.schema`. By default it
is imported lazily from ``fragility.campaign.simulation``; the environment variable
``FRAGILITY_SIMULATOR=module:function`` names another (a surrogate, or
``fragility.testing:fake_simulate_cases`` for tests).
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import os
import sys
import time
import uuid
from pathlib import Path

import pandas as pd

from fragility.errors import UserInputError
from fragility.campaign.schema import COLUMN_NAMES, INPUT_COLUMNS, with_default_profiles
from fragility.campaign.settings import SimulationSettings

EXECUTORS = ("local", "dask")
SIMULATOR_ENV = "FRAGILITY_SIMULATOR"
DEFAULT_SIMULATOR = "fragility.campaign.simulation:simulate_cases"
#: the output columns a simulator must return (besides case_id)
OUTPUT_COLUMNS = tuple(c for c in COLUMN_NAMES if c not in INPUT_COLUMNS)


def process_cores() -> int:
    """Cores this process may use (affinity mask, so SLURM/cgroup CPU sets count), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------------------------------------
# the simulator and its settings
# ---------------------------------------------------------------------------------------------

def _import_spec(spec: str):
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise UserInputError(f"{SIMULATOR_ENV}={spec!r}: expected module:function")
    try:
        return getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise UserInputError(f"cannot load the simulator {spec!r}: {exc}") from None


def check_simulator(simulate=None) -> None:
    """Before anything is written: is the simulator there? (Imports nothing heavy.)"""
    if simulate is not None or os.environ.get(SIMULATOR_ENV):
        resolve_simulator(simulate)
        return
    if importlib.util.find_spec("fragility.campaign.simulation") is None:
        raise UserInputError("the batch simulator (fragility.campaign.simulation) is missing from this installation; "
                             "reinstall the package (pip install .); nothing was run")


def resolve_simulator(simulate=None):
    """The simulate function: ``simulate``, else $FRAGILITY_SIMULATOR, else the real one (lazily)."""
    if simulate is not None:
        return simulate
    return _import_spec(os.environ.get(SIMULATOR_ENV) or DEFAULT_SIMULATOR)


def make_settings(simulate, settings: dict):
    """The settings object for ``simulate``: its ``settings_class`` attribute if it has one, else
    the ``SimulationSettings`` of the module it comes from (the real simulator's, for
    ``fragility.campaign.simulation.simulate_cases``), else
    :class:`fragility.campaign.settings.SimulationSettings`."""
    cls = getattr(simulate, "settings_class", None)
    if cls is None:
        module = sys.modules.get(getattr(simulate, "__module__", None) or "")
        cls = getattr(module, "SimulationSettings", None)
    if cls is None:
        real = sys.modules.get("fragility.campaign.simulation")
        if real is not None and getattr(real, "simulate_cases", None) is simulate:
            cls = real.SimulationSettings
    return (cls or SimulationSettings)(**settings)


# ---------------------------------------------------------------------------------------------
# one batch: the unit of work of every executor
# ---------------------------------------------------------------------------------------------

def merge_outputs(cases: pd.DataFrame, out, batch_id: int) -> pd.DataFrame:
    """The batch's result rows: our case inputs beside the simulator's outputs, schema order.

    A simulator that returns other cases than it was given, or lacks an output column, is a bug
    (RuntimeError with what is wrong), never silently written.
    """
    out = pd.DataFrame(out)
    where = f"the simulator's output for batch {batch_id}"
    if "case_id" not in out.columns:
        raise RuntimeError(f"{where} has no case_id column")
    missing = [c for c in OUTPUT_COLUMNS if c not in out.columns]
    if missing:
        raise RuntimeError(f"{where} lacks column(s) {', '.join(missing[:6])}" + (" ..." if len(missing) > 6 else ""))
    ids = out["case_id"].astype("int64")
    if ids.duplicated().any() or set(ids) != set(cases["case_id"]):
        raise RuntimeError(f"{where} does not hold exactly one row per case it was given "
                           f"({len(out)} rows for {len(cases)} cases)")
    outputs = out[["case_id", *OUTPUT_COLUMNS]].assign(case_id=ids)
    rows = with_default_profiles(cases)[list(INPUT_COLUMNS)].merge(outputs, on="case_id", how="left",
                                                                   validate="one_to_one")
    return rows[list(COLUMN_NAMES)]


def simulate_batch(root, batch_id: int, cases: pd.DataFrame, settings: dict, simulate=None,
                   threads: int | None = None, progress=None) -> dict:
    """Run one batch and write its batch file to the store at ``root``; return a small summary.

    ``cases`` are the batch's rows of the case table. The simulator sees them with ``record``,
    ``wheel_profile`` and ``rail_profile`` replaced by what it loads (a shipped name or an
    absolute path); the written rows keep the names. ``progress(fraction, simulated_seconds)`` is
    passed on to the simulator.
    """
    from fragility.campaign.store import ResultsStore

    t0 = time.perf_counter()
    store = ResultsStore(root)
    simulate = resolve_simulator(simulate)
    settings_obj = make_settings(simulate, dict(settings, threads=threads))
    cases = cases.reset_index(drop=True)
    sim_cases = cases.assign(record_name=cases["record"],
                             record=[store.resolve_record(spec) for spec in cases["record_spec"]])
    if "wheel_profile_spec" in cases.columns:  # case tables written before profile pairs were a factor lack them
        sim_cases = sim_cases.assign(
            wheel_profile=[store.resolve_profile(spec) for spec in cases["wheel_profile_spec"]],
            rail_profile=[store.resolve_profile(spec) for spec in cases["rail_profile_spec"]])
    out = simulate(sim_cases, settings_obj, progress)
    rows = merge_outputs(cases, out, batch_id)
    store.write_batch(batch_id, rows)
    return {"batch_id": int(batch_id), "cases": int(len(rows)), "derailed": int(rows["derailed"].sum()),
            "diverged": int(rows["diverged"].sum()), "case_seconds": float(rows["duration_s"].sum()),
            "wall_s": time.perf_counter() - t0}


# ---------------------------------------------------------------------------------------------
# progress
# ---------------------------------------------------------------------------------------------

class ProgressBar:
    """tqdm bar over cases: cases done, simulated (case-)seconds per wall second, ETA."""

    def __init__(self, total: int, done: int, enabled: bool):
        self.enabled = enabled
        self.done = done
        self.case_seconds = 0.0
        self.t0 = time.perf_counter()
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done, unit="case", desc="fragility run", file=sys.stderr,
                            dynamic_ncols=True, smoothing=0.2)

    def _show(self, n_display: float, case_seconds: float) -> None:
        if self.bar is None:
            return
        step = int(n_display) - self.bar.n
        elapsed = max(time.perf_counter() - self.t0, 1e-9)
        self.bar.set_postfix_str(f"{case_seconds / elapsed:.3g} sim-s/s", refresh=False)
        if step > 0:
            self.bar.update(step)
        else:
            self.bar.refresh()

    def batch_callback(self, cases: pd.DataFrame):
        """A ``progress(fraction, simulated_seconds)`` callback for one batch run in this process."""
        n_cases, batch_seconds = len(cases), float(cases["duration_s"].sum())

        def progress(fraction, simulated_seconds=None):
            fraction = min(max(float(fraction), 0.0), 1.0)
            self._show(self.done + fraction * n_cases, self.case_seconds + fraction * batch_seconds)

        return progress

    def batch_done(self, summary: dict) -> None:
        self.done += summary["cases"]
        self.case_seconds += summary["case_seconds"]
        self._show(self.done, self.case_seconds)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# ---------------------------------------------------------------------------------------------
# executors
# ---------------------------------------------------------------------------------------------

def _run_local(root, batches, settings, simulate, threads, bar, on_done) -> None:
    simulate = resolve_simulator(simulate)  # import once, on this thread
    for batch_id, cases in batches:
        summary = simulate_batch(root, batch_id, cases, settings, simulate, threads, bar.batch_callback(cases))
        on_done(summary)


def _dask_batch_task(root, batch_id, cases, settings, simulate, threads, threads_by_worker):
    """The Dask task: find this worker's Taichi thread count, then :func:`simulate_batch`."""
    if threads is None:
        try:
            from distributed import get_worker

            threads = threads_by_worker.get(get_worker().address)
        except (ImportError, ValueError):
            threads = None
        threads = threads or process_cores()
    return simulate_batch(root, batch_id, cases, settings, simulate, threads)


def _scheduler_workers(client) -> dict:
    try:
        return client.scheduler_info(n_workers=-1)["workers"]
    except TypeError:  # older distributed: no n_workers argument
        return client.scheduler_info()["workers"]


def worker_threads(client) -> dict:
    """Taichi threads per worker address: its process's cores shared among the workers on its host."""
    workers = _scheduler_workers(client)
    many = {addr: w.get("nthreads") for addr, w in workers.items() if w.get("nthreads", 1) != 1}
    if many:
        addr, n = next(iter(many.items()))
        raise UserInputError(f"Dask worker {addr} runs {n} threads; Taichi needs one thread per worker "
                             f"(start workers with --nthreads 1, or dask-jobqueue with cores=1, job_cpu=N)")
    cores = client.run(process_cores) if workers else {}
    per_host: dict = {}
    for w in workers.values():
        per_host[w.get("host")] = per_host.get(w.get("host"), 0) + 1
    return {addr: max(1, int(cores.get(addr, 1)) // per_host[w.get("host")]) for addr, w in workers.items()}


def _run_dask(root, batches, settings, simulate, threads, bar, on_done, workers=None, scheduler=None) -> None:
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - dask is a dependency
        raise UserInputError("--executor dask needs dask.distributed: pip install 'dask[distributed]'") from None
    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout="30s")
        except (OSError, TimeoutError) as exc:
            raise UserInputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    else:
        cluster = LocalCluster(n_workers=workers or 1, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    futures = []
    try:
        threads_by_worker = {} if threads is not None else worker_threads(client)
        token = uuid.uuid4().hex[:8]
        root = str(Path(root).resolve())
        for batch_id, cases in batches:
            futures.append(client.submit(_dask_batch_task, root, batch_id, cases, settings, simulate, threads,
                                         threads_by_worker, key=f"fragility-batch-{batch_id:05d}-{token}",
                                         pure=False))
        for future in as_completed(futures):
            summary = future.result()
            future.release()
            on_done(summary)
    except BaseException:
        if futures:
            try:
                client.cancel(futures)
            except Exception:  # pragma: no cover - the cluster may already be gone
                pass
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------------------------

def prepare(campaign, out, force: bool = False, simulate=None):
    """Everything that can fail on bad input, before anything is written.

    Returns (records, cases, mode) with mode "new", "resume" or "replace".
    """
    from fragility.campaign.cases import build_case_table, load_records
    from fragility.campaign.store import ResultsStore

    records = load_records(campaign)
    cases = build_case_table(campaign, records)
    check_simulator(simulate)
    mode = ResultsStore(out).check_compatible(campaign, force=force)
    return records, cases, mode


def run_campaign(campaign, out, *, executor: str = "local", workers: int | None = None, scheduler: str | None = None,
                 force: bool = False, simulate=None, threads: int | None = None, arch: str | None = None,
                 show_progress: bool | None = None) -> dict:
    """Run (or resume) ``campaign`` into the results directory ``out``; return the JSON summary.

    Summary: ``{"cases", "batches", "resumed_batches", "derailed", "diverged", "out", "wall_s"}``
    (plus ``"status"``: "complete"). Raises :class:`UserInputError` before writing anything for a
    bad campaign, an unreadable record or a directory holding another campaign (without
    ``force``). An interrupt (KeyboardInterrupt) keeps every finished batch; rerun to resume.
    """
    from fragility.campaign.cases import batch_ids
    from fragility.campaign.store import ResultsStore, check_same_cases

    t0 = time.perf_counter()
    if executor not in EXECUTORS:
        raise UserInputError(f"unknown executor {executor!r} (one of: {', '.join(EXECUTORS)})")
    if executor == "local" and (workers or scheduler):
        raise UserInputError("--workers and --scheduler need --executor dask")
    if workers is not None and workers < 1:
        raise UserInputError(f"--workers must be >= 1, got {workers}")
    if workers and scheduler:
        raise UserInputError("give either --workers N (a local cluster) or --scheduler ADDRESS, not both")
    if threads is not None and threads < 1:
        raise UserInputError(f"--threads must be >= 1, got {threads}")
    settings = campaign.simulation_settings()
    if arch is not None:
        settings["arch"] = arch            # the command line overrides the campaign's [simulation] arch
    if settings["arch"] != "cpu" and executor == "local" and simulate is None and not os.environ.get(SIMULATOR_ENV):
        from fragility.campaign.simulation import init_backend

        init_backend(settings["arch"], threads)   # a missing GPU is refused before anything is written

    records, cases, mode = prepare(campaign, out, force=force, simulate=simulate)
    if simulate is None and os.environ.get(SIMULATOR_ENV):
        simulate = resolve_simulator()  # resolved here, so remote workers need no environment variable
    store = ResultsStore(out)
    store.lock()
    try:
        mode = store.check_compatible(campaign, force=force)  # again, now that we hold the lock
        store.remove_temporaries()
        if mode == "resume":
            stored = store.read_cases()
            check_same_cases(stored, cases, out)
            cases = stored
        else:
            store.create(campaign, cases, records)
        all_batches = batch_ids(cases)
        rows_per_batch = cases.groupby("batch_id").size().to_dict()
        finished = set(store.finished_batches(expected_rows={int(k): int(v) for k, v in rows_per_batch.items()}))
        pending = [b for b in all_batches if b not in finished]
        if show_progress is None:
            show_progress = sys.stderr.isatty()
        done_cases = int(sum(rows_per_batch[b] for b in finished))
        bar = ProgressBar(total=len(cases), done=done_cases, enabled=bool(show_progress and pending))
        store.append_run(executor=executor, workers=workers, scheduler=scheduler, pending_batches=len(pending),
                         resumed_batches=len(finished))
        ran = []
        by_batch = dict(tuple(cases.groupby("batch_id", sort=True)))
        batches = ((b, by_batch[b]) for b in pending)

        def on_done(summary):
            ran.append(summary["batch_id"])
            bar.batch_done(summary)

        try:
            if executor == "local":
                _run_local(out, batches, settings, simulate, threads, bar, on_done)
            else:
                _run_dask(out, batches, settings, simulate, threads, bar, on_done, workers=workers,
                          scheduler=scheduler)
        except KeyboardInterrupt:
            bar.close()
            store.finish_run("interrupted", batches_run=len(ran))
            raise
        except BaseException:
            bar.close()
            store.finish_run("failed", batches_run=len(ran))
            raise
        bar.close()
        wall_s = time.perf_counter() - t0
        n_finished = len(store.finished_batches())
        status = "complete" if n_finished == len(all_batches) else "incomplete"
        store.finish_run(status, batches_run=len(ran), wall_s=round(wall_s, 3))
        counts = store.flag_counts()
    finally:
        store.unlock()
    return {"cases": int(len(cases)), "batches": len(all_batches), "resumed_batches": len(finished),
            "derailed": counts["derailed"], "diverged": counts["diverged"], "out": str(Path(out)),
            "wall_s": round(time.perf_counter() - t0, 3), "status": status}
