"""The results store: a directory that a campaign fills batch by batch and a rerun resumes.

Layout (the batch files and the manifest are what :mod:`fragility.campaign.schema` reads)::

    DIR/manifest.json                  campaign copy and hash, versions, timestamps, status
    DIR/cases.parquet                  the case table (fragility.campaign.cases.CASE_COLUMNS)
    DIR/records/<name>.AT2             copies of the non-shipped records the cases use
    DIR/batches/batch_00000.parquet    one file per finished batch, exactly results_schema.COLUMNS
    DIR/batches/batch_00001.parquet.<random>.tmp    a batch being written (never read)

Every file is written atomically: to a temporary ``*.tmp`` in the same folder, flushed and
fsynced, renamed over the final name with ``os.replace``, and the folder fsynced — so a run killed
at any instant (SIGINT, SIGKILL, power loss) leaves either a complete batch file or none, and the
loader never sees a partial Parquet. A batch file is written by whoever ran the batch (this
process, or a Dask worker on the shared file system); only the client writes the manifest.

Resume: opening an existing store with the same campaign (same config hash) keeps its finished
batches; a different campaign is refused unless ``force``, which discards the old results.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import re
import sys
from pathlib import Path

import pandas as pd

from fragility.errors import UserInputError
from fragility.files import atomic_write, atomic_write_text, fsync_dir
from fragility.campaign.schema import (COLUMN_NAMES, SCHEMA_VERSION, batch_files, read_manifest, read_results_dir,
                                      validate_results)

MANIFEST = "manifest.json"
CASES = "cases.parquet"
BATCHES = "batches"
RECORDS = "records"
PROFILES = "profiles"
LOCK = ".lock"
STORE_KIND = "fragility-results"
_BATCH_ID_RE = re.compile(r"^batch_(\d+)\.parquet$")
_TMP_RE = re.compile(r"\.tmp$")


def batch_file_name(batch_id: int) -> str:
    return f"batch_{int(batch_id):05d}.parquet"


def utc_now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def versions() -> dict:
    """Versions of the workbench and what it runs on (Taichi's from its metadata, never imported)."""
    from importlib import metadata

    def version_of(dist):
        try:
            return metadata.version(dist)
        except metadata.PackageNotFoundError:
            return None

    import fragility

    return {"fragility": version_of("fragility-workbench") or fragility.__version__,
            "taichi": version_of("taichi"), "numpy": version_of("numpy"), "pandas": version_of("pandas"),
            "pyarrow": version_of("pyarrow"), "python": platform.python_version()}


# ---------------------------------------------------------------------------------------------
# atomic files (the writes themselves: fragility.files)
# ---------------------------------------------------------------------------------------------

def atomic_write_parquet(path: str | Path, table: pd.DataFrame) -> Path:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrow = pa.Table.from_pandas(table, preserve_index=False)
    return atomic_write(path, lambda fh: pq.write_table(arrow, fh))


# ---------------------------------------------------------------------------------------------
# the store
# ---------------------------------------------------------------------------------------------

class ResultsStore:
    """A results directory. Cheap to construct (no I/O); workers build one from the path alone."""

    def __init__(self, root: str | Path):
        self.root = Path(root)
        self._lock_fd = None

    # paths
    @property
    def manifest_path(self) -> Path:
        return self.root / MANIFEST

    @property
    def cases_path(self) -> Path:
        return self.root / CASES

    @property
    def batches_dir(self) -> Path:
        return self.root / BATCHES

    def resolve_record(self, spec: str) -> str:
        """What the simulator loads for a ``record_spec``: a shipped name, or an absolute path."""
        return str((self.root / spec).resolve()) if spec.startswith(RECORDS + "/") else spec

    def resolve_profile(self, spec: str) -> str:
        """A profile spec as the simulator loads it: copied files become absolute paths."""
        return str((self.root / spec).resolve()) if spec.startswith(PROFILES + "/") else spec

    # ---- reading ------------------------------------------------------------------------------
    def exists(self) -> bool:
        return self.manifest_path.is_file()

    def manifest(self) -> dict:
        return read_manifest(self.root)

    def read_cases(self) -> pd.DataFrame:
        return pd.read_parquet(self.cases_path)

    def finished_batches(self, expected_rows: dict[int, int] | None = None) -> list[int]:
        """Ids of the finished batch files; with ``expected_rows`` only those with that many rows.

        A batch file that cannot be read or has the wrong row count is removed (it is not one
        this store wrote for the current case table) and so counts as not finished.
        """
        import pyarrow.parquet as pq

        done = []
        for file in batch_files(self.root):
            batch_id = int(_BATCH_ID_RE.match(file.name).group(1))
            if expected_rows is not None:
                try:
                    n_rows = pq.read_metadata(file).num_rows
                except Exception:  # a damaged file: run the batch again
                    n_rows = -1
                if expected_rows.get(batch_id) != n_rows:
                    file.unlink(missing_ok=True)
                    continue
            done.append(batch_id)
        return sorted(done)

    def flag_counts(self) -> dict:
        """Cases, derailed and diverged over the finished batches (reads only the flag columns)."""
        import pyarrow.parquet as pq

        n = derailed = diverged = 0
        for file in batch_files(self.root):
            flags = pq.read_table(file, columns=["derailed", "diverged"]).to_pandas()
            n += len(flags)
            derailed += int(flags["derailed"].sum())
            diverged += int(flags["diverged"].sum())
        return {"cases": n, "derailed": derailed, "diverged": diverged}

    # ---- writing ------------------------------------------------------------------------------
    def write_batch(self, batch_id: int, rows: pd.DataFrame) -> Path:
        """Validate ``rows`` against the results schema and write them as one batch file, atomically."""
        table = validate_results(rows, source=f"batch {batch_id}")[list(COLUMN_NAMES)]
        table = table.sort_values("case_id", kind="stable").reset_index(drop=True)
        self.batches_dir.mkdir(parents=True, exist_ok=True)
        return atomic_write_parquet(self.batches_dir / batch_file_name(batch_id), table)

    def update_manifest(self, **fields) -> dict:
        data = self.manifest()
        data.update(fields, updated_utc=utc_now())
        atomic_write_text(self.manifest_path, json.dumps(data, indent=2, allow_nan=False) + "\n")
        return data

    def append_run(self, **fields) -> dict:
        """Record a run (executor, start) in the manifest's ``runs`` list; returns the manifest."""
        data = self.manifest()
        runs = list(data.get("runs", []))
        runs.append(dict(fields, started_utc=utc_now(), pid=os.getpid(), host=platform.node()))
        return self.update_manifest(runs=runs, status="running")

    def finish_run(self, status: str, **fields) -> dict:
        data = self.manifest()
        runs = list(data.get("runs", []))
        if runs:
            runs[-1] = dict(runs[-1], finished_utc=utc_now(), status=status, **fields)
        extra = {"finished_utc": utc_now()} if status == "complete" else {}
        return self.update_manifest(runs=runs, status=status, **extra)

    # ---- creating / resuming ------------------------------------------------------------------
    def check_compatible(self, campaign, force: bool = False) -> str:
        """``"new"``, ``"resume"`` or ``"replace"`` (only with ``force``) for ``campaign`` here.

        Read-only. Refuses (one line) a directory that holds another campaign's results without
        ``force``, and a non-empty directory that is not a results store at all.
        """
        if not self.root.exists():
            return "new"
        if not self.root.is_dir():
            raise UserInputError(f"--out {self.root}: exists and is not a directory")
        if not self.exists():
            ours = {CASES, BATCHES, RECORDS, PROFILES, LOCK}
            foreign = [p.name for p in self.root.iterdir() if p.name not in ours and not _TMP_RE.search(p.name)]
            if foreign:
                raise UserInputError(f"--out {self.root}: the directory is not empty and is not a results directory "
                                     f"(found {foreign[0]}); choose another --out")
            return "new"  # empty, or left by a run killed while creating the store
        manifest = self.manifest()
        if manifest.get("config_hash") == campaign.config_hash:
            return "resume"
        if force:
            return "replace"
        old = manifest.get("campaign_name", "?")
        raise UserInputError(
            f"--out {self.root} holds results of another campaign ({old!r}, config hash "
            f"{str(manifest.get('config_hash', '?'))[:12]}; this campaign's is {campaign.config_hash[:12]}): "
            f"use another --out, or --force to discard those results")

    def lock(self) -> None:
        """Take the directory's run lock (one run per store at a time); UserInputError if held.

        The lock is an ``flock`` on ``.lock``, which :meth:`unlock` deletes; a lock file left by a
        killed run holds no ``flock`` and is taken over. The file locked must still be the one at
        the path (not one an unlocking run has just deleted), else the lock is taken again.
        """
        try:
            import fcntl
        except ImportError:  # pragma: no cover - non-POSIX
            return
        self.root.mkdir(parents=True, exist_ok=True)
        path = self.root / LOCK
        for _attempt in range(5):
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                raise UserInputError(f"--out {self.root} is in use by another fragility run") from None
            try:
                same = os.stat(path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)  # locked a file another run had just removed: lock the current one
        else:  # pragma: no cover - five runs finishing in a row under us
            raise UserInputError(f"--out {self.root}: could not take the run lock")
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._lock_fd = fd

    def unlock(self) -> None:
        """Release the run lock and delete its file (a finished, failed or refused run leaves none)."""
        if self._lock_fd is not None:
            try:
                os.unlink(self.root / LOCK)
            except FileNotFoundError:
                pass
            os.close(self._lock_fd)
            self._lock_fd = None

    def remove_temporaries(self) -> None:
        """Delete ``*.tmp`` files left by killed runs (under the lock, so no writer is active)."""
        for folder in (self.root, self.batches_dir, self.root / RECORDS, self.root / PROFILES):
            if folder.is_dir():
                for p in folder.iterdir():
                    if p.is_file() and _TMP_RE.search(p.name):
                        p.unlink(missing_ok=True)

    def _clear(self) -> None:
        """Remove what a store holds (only its own files), for ``force``."""
        self.manifest_path.unlink(missing_ok=True)  # first: a half-cleared store is not a store
        fsync_dir(self.root)
        for folder in (self.batches_dir, self.root / RECORDS, self.root / PROFILES):
            if folder.is_dir():
                for p in folder.iterdir():
                    if p.is_file():
                        p.unlink()
        self.cases_path.unlink(missing_ok=True)

    def _copy_profile_files(self, campaign) -> None:
        """Copy the campaign's profile files into ``profiles/``, so the store is self-contained."""
        for pair in getattr(campaign, "profiles", ()):
            for side in (pair.wheel, pair.rail):
                if side.path is not None:
                    data = Path(side.path).read_bytes()
                    (self.root / PROFILES).mkdir(exist_ok=True)
                    atomic_write(self.root / side.spec, lambda fh: fh.write(data))

    def create(self, campaign, cases: pd.DataFrame, records=()) -> dict:
        """Write a fresh store: record copies, the case table, then the manifest (last)."""
        from fragility.campaign.cases import batch_ids
        from fragility.records.io import write_at2

        self._clear()
        self.batches_dir.mkdir(parents=True, exist_ok=True)
        for rec in records:
            if rec.needs_copy:
                path = self.root / rec.spec
                path.parent.mkdir(parents=True, exist_ok=True)
                write_at2(rec.record, path)  # atomic and fsynced (fragility.files)
        self._copy_profile_files(campaign)
        atomic_write_parquet(self.cases_path, cases)
        now = utc_now()
        manifest = {
            "kind": STORE_KIND,
            "schema_version": SCHEMA_VERSION,
            "campaign_name": campaign.name,
            "config_hash": campaign.config_hash,
            "campaign": campaign.to_dict(),
            "campaign_origin": campaign.origin,
            "campaign_toml": campaign.source_text,
            "n_cases": int(len(cases)),
            "n_batches": len(batch_ids(cases)),
            "batch_size": campaign.batch_size,
            "records": {rec.name: {"kind": rec.kind, "spec": rec.spec, "source": rec.record.source}
                        for rec in records},
            "versions": versions(),
            "argv": list(sys.argv),
            "created_utc": now,
            "updated_utc": now,
            "finished_utc": None,
            "status": "created",
            "runs": [],
        }
        atomic_write_text(self.manifest_path, json.dumps(manifest, indent=2, allow_nan=False) + "\n")
        return manifest


def check_same_cases(stored: pd.DataFrame, fresh: pd.DataFrame, root) -> None:
    """Refuse to resume when the stored case table is not the one this campaign builds."""
    keys = ["case_id", "batch_id", "model", "record", "im_name", "im", "irregularity_sample", "irregularity_seed",
            "speed_kmh", "duration_s"]
    import numpy as np

    same = len(stored) == len(fresh) and all(c in stored.columns for c in keys + ["scale_factor"])
    if same:
        same = all(np.array_equal(stored[c].to_numpy(), fresh[c].to_numpy()) for c in keys)
        same = same and bool(np.allclose(stored["scale_factor"], fresh["scale_factor"], rtol=1e-9, atol=0.0))
    if not same:
        raise UserInputError(f"--out {root}: its case table differs from the one this campaign gives (another "
                             f"package version?): use another --out, or --force to discard those results")


def load_results(path: str | Path, with_cases: bool = False) -> pd.DataFrame:
    """The whole store as one tidy DataFrame: case inputs beside their maxima and flags.

    The rows are :func:`fragility.campaign.schema.read_results_dir` (every finished batch,
    validated, sorted by ``case_id``); ``with_cases`` adds the case-table columns that are not
    result columns (``group_id``, ``record_spec``, ``record_im``).
    """
    table = read_results_dir(path)
    if with_cases:
        cases_path = Path(path) / CASES
        if not cases_path.is_file():
            raise UserInputError(f"results directory has no {CASES}: {path}")
        cases = pd.read_parquet(cases_path)
        extra = ["case_id"] + [c for c in cases.columns if c not in table.columns]
        table = table.merge(cases[extra], on="case_id", how="left", validate="one_to_one")
    return table
