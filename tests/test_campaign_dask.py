"""The Dask executor: a real LocalCluster on loopback gives the local executor's results."""

import logging

import pandas as pd
import pytest

distributed = pytest.importorskip("distributed")

from fragility.campaign.config import parse_campaign_text  # noqa: E402
from fragility.campaign.runner import process_cores, run_campaign, worker_threads  # noqa: E402
from fragility.campaign.store import load_results  # noqa: E402
from fragility.testing import fake_simulate_cases, small_campaign_text  # noqa: E402


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "run"
    run_campaign(parse_campaign_text(small_campaign_text()), out, simulate=fake_simulate_cases, show_progress=False)
    return load_results(out)


def test_dask_workers_2_equals_local(local_run, tmp_path):
    out = tmp_path / "dask"
    summary = run_campaign(parse_campaign_text(small_campaign_text()), out, executor="dask", workers=2,
                           simulate=fake_simulate_cases, show_progress=False)
    assert summary["cases"] == 48 and summary["batches"] == 6 and summary["derailed"] == 16
    assert summary["status"] == "complete"
    pd.testing.assert_frame_equal(load_results(out), local_run)


def test_dask_scheduler_address_resumes_and_equals_local(local_run, tmp_path):
    """A cluster started by the test, reached by --scheduler; a partly finished store is resumed."""
    out = tmp_path / "sched"
    calls = []

    def first_two_only(cases, settings, progress):
        calls.append(1)
        if len(calls) > 2:
            raise KeyboardInterrupt
        return fake_simulate_cases(cases, settings, progress)

    with pytest.raises(KeyboardInterrupt):
        run_campaign(parse_campaign_text(small_campaign_text()), out, simulate=first_two_only, show_progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=logging.ERROR) as cluster:
        with distributed.Client(cluster) as client:
            threads = worker_threads(client)
            assert sorted(threads) == sorted(cluster.scheduler_info["workers"])
            assert set(threads.values()) == {max(1, process_cores() // 2)}
        summary = run_campaign(parse_campaign_text(small_campaign_text()), out, executor="dask",
                               scheduler=cluster.scheduler_address, simulate=fake_simulate_cases,
                               show_progress=False)
    assert summary["resumed_batches"] == 2 and summary["status"] == "complete"
    pd.testing.assert_frame_equal(load_results(out), local_run)
