"""The results store: atomic batch files, resume after SIGKILL or Ctrl-C, refusing another campaign."""

import json
import os
import signal
import subprocess
import sys
import time

import pandas as pd
import pytest

from fragility.campaign.config import parse_campaign_text
from fragility.errors import UserInputError
from fragility.campaign.schema import COLUMN_NAMES, read_results_dir
from fragility.campaign.runner import run_campaign
from fragility.campaign.store import load_results
from fragility.files import atomic_write_text
from fragility.testing import fake_simulate_cases, small_campaign_text

N_BATCHES = 6  # small_campaign_text(): 12 groups of 4 models, 2 groups per batch


def small(**kwargs):
    return parse_campaign_text(small_campaign_text(**kwargs))


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted local run of the small campaign."""
    out = tmp_path_factory.mktemp("reference") / "run"
    summary = run_campaign(small(), out, simulate=fake_simulate_cases, show_progress=False)
    return out, summary


def test_uninterrupted_run_writes_the_store(reference):
    out, summary = reference
    assert summary == {**summary, "cases": 48, "batches": N_BATCHES, "resumed_batches": 0, "derailed": 16,
                       "diverged": 0, "out": str(out), "status": "complete"}
    assert sorted(p.name for p in (out / "batches").iterdir()) == [f"batch_{i:05d}.parquet" for i in range(N_BATCHES)]
    for file in (out / "batches").iterdir():
        assert list(pd.read_parquet(file).columns) == list(COLUMN_NAMES)
    manifest = json.loads((out / "manifest.json").read_text())
    campaign = small()
    assert manifest["config_hash"] == campaign.config_hash and manifest["campaign"] == campaign.to_dict()
    assert manifest["status"] == "complete" and manifest["finished_utc"] and manifest["created_utc"]
    assert manifest["n_cases"] == 48 and manifest["n_batches"] == N_BATCHES
    assert "taichi" in manifest["versions"] and manifest["versions"]["fragility"]
    assert manifest["campaign_toml"] == campaign.source_text
    results = load_results(out)
    assert len(results) == 48 and results["case_id"].tolist() == list(range(48))
    cases = pd.read_parquet(out / "cases.parquet")
    pd.testing.assert_frame_equal(results[["case_id", "model", "record", "scale_factor"]],
                                  cases[["case_id", "model", "record", "scale_factor"]], check_dtype=False)
    assert {"group_id", "record_spec"} <= set(load_results(out, with_cases=True).columns)


def test_rerun_of_a_finished_store_runs_nothing(reference, tmp_path):
    out, _ = reference

    def must_not_run(*args, **kwargs):
        raise AssertionError("a finished batch was run again")

    summary = run_campaign(small(), out, simulate=must_not_run, show_progress=False)
    assert summary["resumed_batches"] == N_BATCHES and summary["status"] == "complete"


KILLED_RUN = """
import sys
from fragility.campaign.config import parse_campaign_text
from fragility.campaign.runner import run_campaign
from fragility.testing import fake_simulate_cases, small_campaign_text
run_campaign(parse_campaign_text(small_campaign_text()), sys.argv[1], show_progress=False,
             simulate=lambda cases, settings, progress: fake_simulate_cases(cases, settings, progress, sleep_s=0.25))
"""


def test_sigkill_mid_run_then_resume_equals_uninterrupted(reference, tmp_path):
    """kill -9 while batch 2 is held (the stand-in waits for a gate file that never comes, so the kill lands at
    a known point instead of racing the batches): batch 1 is kept whole, the resumed run equals an uninterrupted one."""
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", KILLED_RUN, str(out)],
                            env={**os.environ, "FRAGILITY_FAKE_GATE": str(tmp_path / "gate")})
    seen_loader_states = set()
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            # the loader never sees a partial file: it reads complete batches or says there are none
            try:
                seen_loader_states.add(len(read_results_dir(out)))
            except UserInputError as exc:
                assert "no finished batches" in str(exc) or "no manifest" in str(exc) or "not found" in str(exc), exc
            n_done = len(list((out / "batches").glob("batch_*.parquet"))) if (out / "batches").is_dir() else 0
            if n_done >= 1:
                break
            assert proc.poll() is None, "the run ended before it could be killed"
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(30)
    assert proc.returncode == -signal.SIGKILL
    finished = sorted(p.name for p in (out / "batches").glob("batch_*.parquet"))
    assert len(finished) == 1
    partial = read_results_dir(out)  # every file the loader sees is whole
    assert len(partial) == 8 * len(finished)
    assert json.loads((out / "manifest.json").read_text())["status"] == "running"

    ran = []

    def counting(cases, settings, progress):
        ran.append(int(cases["batch_id"].iloc[0]))
        return fake_simulate_cases(cases, settings, progress)

    summary = run_campaign(small(), out, simulate=counting, show_progress=False)
    assert summary["resumed_batches"] == len(finished) and summary["status"] == "complete"
    assert len(ran) == N_BATCHES - len(finished)
    assert not set(ran) & {int(name[6:11]) for name in finished}
    pd.testing.assert_frame_equal(load_results(out), load_results(reference[0]))
    assert not list(out.rglob("*.tmp"))


def test_keyboard_interrupt_keeps_finished_batches(reference, tmp_path):
    out = tmp_path / "interrupted"
    calls = []

    def interrupted_at_third(cases, settings, progress):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return fake_simulate_cases(cases, settings, progress)

    with pytest.raises(KeyboardInterrupt):
        run_campaign(small(), out, simulate=interrupted_at_third, show_progress=False)
    assert len(list((out / "batches").glob("batch_*.parquet"))) == 2
    assert json.loads((out / "manifest.json").read_text())["status"] == "interrupted"
    summary = run_campaign(small(), out, simulate=fake_simulate_cases, show_progress=False)
    assert summary["resumed_batches"] == 2
    pd.testing.assert_frame_equal(load_results(out), load_results(reference[0]))


def test_another_campaign_is_refused_without_force(reference, tmp_path):
    out = tmp_path / "store"
    run_campaign(small(), out, simulate=fake_simulate_cases, show_progress=False)
    before = {p.name: p.stat().st_mtime_ns for p in (out / "batches").iterdir()}
    other = small(levels=(0.1, 0.3))
    with pytest.raises(UserInputError, match="holds results of another campaign") as info:
        run_campaign(other, out, simulate=fake_simulate_cases, show_progress=False)
    assert "--force" in str(info.value) and "\n" not in str(info.value)
    assert {p.name: p.stat().st_mtime_ns for p in (out / "batches").iterdir()} == before
    summary = run_campaign(other, out, simulate=fake_simulate_cases, show_progress=False, force=True)
    assert summary["cases"] == 32 and summary["resumed_batches"] == 0 and summary["derailed"] == 0
    assert json.loads((out / "manifest.json").read_text())["config_hash"] == other.config_hash
    assert len(load_results(out)) == 32 and len(list((out / "batches").iterdir())) == 4


def test_a_directory_that_is_not_a_store_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(UserInputError, match="not a results directory"):
        run_campaign(small(), tmp_path, simulate=fake_simulate_cases, show_progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_atomic_write_leaves_nothing_when_it_fails(tmp_path, monkeypatch):
    target = tmp_path / "file.json"

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        atomic_write_text(target, "{}")
    assert list(tmp_path.iterdir()) == []


def test_loader_ignores_temporaries_and_resume_removes_them(reference, tmp_path):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(reference[0], out)
    (out / "batches" / "batch_00000.parquet").unlink()
    (out / "batches" / "batch_00000.parquet.deadbeef.tmp").write_bytes(b"PAR1 half a file")
    assert len(read_results_dir(out)) == 40
    summary = run_campaign(small(), out, simulate=fake_simulate_cases, show_progress=False)
    assert summary["resumed_batches"] == N_BATCHES - 1
    assert not list(out.rglob("*.tmp"))
    pd.testing.assert_frame_equal(load_results(out), load_results(reference[0]))


def test_a_damaged_batch_file_is_run_again(reference, tmp_path):
    import shutil

    out = tmp_path / "copy"
    shutil.copytree(reference[0], out)
    (out / "batches" / "batch_00002.parquet").write_bytes(b"not parquet")
    summary = run_campaign(small(), out, simulate=fake_simulate_cases, show_progress=False)
    assert summary["resumed_batches"] == N_BATCHES - 1
    pd.testing.assert_frame_equal(load_results(out), load_results(reference[0]))


def test_simulator_output_is_checked_before_writing(tmp_path):
    def drops_a_column(cases, settings, progress):
        return fake_simulate_cases(cases).drop(columns=["max_qp"])

    with pytest.raises(RuntimeError, match="lacks column.*max_qp"):
        run_campaign(small(), tmp_path / "bad", simulate=drops_a_column, show_progress=False)
    assert not list((tmp_path / "bad" / "batches").iterdir())
    assert json.loads((tmp_path / "bad" / "manifest.json").read_text())["status"] == "failed"


def test_simulator_gets_resolved_records_and_settings(tmp_path):
    seen = {}

    def spy(cases, settings, progress):
        seen["records"] = set(cases["record"])
        seen["settings"] = settings
        progress(1.0, float(cases["duration_s"].max()))
        return fake_simulate_cases(cases)

    text = small_campaign_text().replace('records = ["elcentro_1940_ns"]', 'records = ["elcentro_1940_ns"]\n'
                                         '[[ground_motions.synthetic]]\nsite = "soft"\ncount = 1\nseed = 1\n'
                                         'duration_s = 4.0\ndt_s = 0.02')
    out = tmp_path / "s"
    run_campaign(parse_campaign_text(text), out, simulate=spy, show_progress=False, threads=3)
    synthetic = out / "records" / "cp_soft_seed1_00.AT2"
    assert synthetic.is_file()
    assert seen["records"] <= {"elcentro_1940_ns", str(synthetic.resolve())}
    s = seen["settings"]
    assert (s.dt_s, s.threads, s.arch, s.irregularity_spectrum, s.vehicle, s.track) == (
        1e-4, 3, "cpu", "chinese_ballastless", "crh2", "crts2")
    from fragility.records.io import load_record

    assert load_record(str(synthetic)).npts == 201


def test_the_run_lock_is_removed_after_a_run_and_a_stale_one_is_taken_over(reference, tmp_path):
    """A completed run leaves no .lock; a .lock left by a killed run (a file, no flock) is taken over and removed;
    a run refused because another holds the flock says so in one line and leaves the holder's lock in place."""
    import fcntl

    out, _ = reference
    assert not (out / ".lock").exists()
    stale = tmp_path / "stale"
    stale.mkdir()
    (stale / ".lock").write_text("12345\n")
    assert run_campaign(small(), stale, simulate=fake_simulate_cases, show_progress=False)["status"] == "complete"
    assert not (stale / ".lock").exists()
    held = tmp_path / "held"
    held.mkdir()
    fd = os.open(held / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        with pytest.raises(UserInputError, match="in use by another fragility run"):
            run_campaign(small(), held, simulate=fake_simulate_cases, show_progress=False)
        assert (held / ".lock").exists()
    finally:
        os.close(fd)
