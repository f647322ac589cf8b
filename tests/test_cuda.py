"""The CUDA backend: the same kernels on a GPU agree with the CPU within 1e-9 relative (run where a
GPU exists), a GPU requested where there is none is refused in one line (run where there is none),
and the campaign's ``[simulation] arch`` setting with ``--arch`` overriding it."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fragility.campaign.config import CampaignError, parse_campaign_text
from fragility.testing import fake_simulate_cases, small_campaign_text

HERE = Path(__file__).parent
#: relative agreement of CUDA and CPU results; absolute floor for quantities that are 0
REL_TOL = 1e-9
ABS_TOL = 1e-12


def cuda_available() -> bool:
    from kernels import runtime

    return runtime.arch_available("cuda")


HAS_CUDA = cuda_available()
NO_GPU_REASON = "no CUDA GPU here (Taichi finds no usable CUDA device): CPU/CUDA comparison not run"


def run_cli(*args, cwd=None, env=None):
    return subprocess.run([sys.executable, "-m", "fragility", *map(str, args)], check=False, capture_output=True,
                          text=True,
                          cwd=cwd, env={**os.environ, **(env or {})}, timeout=300)


def run_case(arch: str, out: Path) -> dict:
    p = subprocess.run([sys.executable, str(HERE / "_arch_case.py"), arch, str(out)], check=False, capture_output=True,
                       text=True, timeout=1800)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(out.read_text())


def assert_close(a: dict, b: dict, where: str) -> None:
    assert a.keys() == b.keys(), where
    for key, value in a.items():
        x, y = np.asarray(value, float), np.asarray(b[key], float)
        assert x.shape == y.shape, (where, key)
        np.testing.assert_allclose(y, x, rtol=REL_TOL, atol=ABS_TOL, err_msg=f"{where}: {key}")


@pytest.mark.skipif(not HAS_CUDA, reason=NO_GPU_REASON)
def test_cuda_results_match_cpu(tmp_path):
    """One short batch, Models 1-4 on El Centro at 0.3 g: every peak and every time-history sample
    (Fy, Fz, lift, delta, K, F_N per wheel and zone, wheelset poses) within 1e-9 relative."""
    cpu = run_case("cpu", tmp_path / "cpu.json")
    gpu = run_case("cuda", tmp_path / "cuda.json")
    assert_close(cpu["table"], gpu["table"], "peaks")
    assert cpu["histories"].keys() == gpu["histories"].keys()
    for case in cpu["histories"]:
        assert_close(cpu["histories"][case], gpu["histories"][case], f"history of case {case}")


@pytest.mark.skipif(HAS_CUDA, reason="a CUDA GPU is present: the no-GPU refusal cannot be seen here")
def test_cuda_without_gpu_is_one_line_exit_2(tmp_path):
    """simulate, bench and run (campaign setting): one stderr line, exit code 2, nothing written."""
    for args in (("simulate", "--arch", "cuda", "--duration-s", "0.01", "--out", tmp_path / "sim"),
                 ("bench", "--arch", "cuda", "--quick")):
        p = run_cli(*args, cwd=tmp_path)
        assert p.returncode == 2, p.stderr
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and "CUDA" in lines[0] and "Traceback" not in p.stderr, p.stderr
    campaign = tmp_path / "gpu.toml"
    campaign.write_text(small_campaign_text(extra='[simulation]\narch = "cuda"\n'))
    p = run_cli("run", campaign, "--out", tmp_path / "res", cwd=tmp_path)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "CUDA" in p.stderr, p.stderr
    assert not (tmp_path / "sim").exists() and not (tmp_path / "res").exists()


def test_campaign_arch_setting_is_validated_and_not_hashed():
    cpu = parse_campaign_text(small_campaign_text())
    gpu = parse_campaign_text(small_campaign_text(extra='[simulation]\narch = "cuda"\n'))
    assert cpu.simulation.arch == "cpu" and gpu.simulation.arch == "cuda"
    assert gpu.simulation_settings()["arch"] == "cuda"
    assert gpu.config_hash == cpu.config_hash          # how it runs, not what: a CPU run resumes on a GPU
    with pytest.raises(CampaignError) as exc:
        parse_campaign_text(small_campaign_text(extra='[simulation]\narch = "gpu"\n'))
    assert exc.value.problems == ["campaign: simulation.arch: unknown arch 'gpu' (one of: cpu, cuda)"]


def test_command_line_arch_overrides_the_campaign(tmp_path):
    from fragility.campaign.runner import run_campaign

    seen = []

    def spy(cases, settings=None, progress=None):
        seen.append(settings.arch)
        return fake_simulate_cases(cases, settings, progress)

    gpu = parse_campaign_text(small_campaign_text(levels=(0.1,), extra='[simulation]\narch = "cuda"\n'))
    run_campaign(gpu, tmp_path / "a", simulate=spy, arch="cpu", show_progress=False)
    assert set(seen) == {"cpu"}
    seen.clear()
    run_campaign(gpu, tmp_path / "b", simulate=spy, show_progress=False)
    assert set(seen) == {"cuda"}
