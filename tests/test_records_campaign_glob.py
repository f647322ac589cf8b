"""Folders and globs of record files in campaigns: ``files = ["records/*.AT2", "knet/*.NS"]``.

Every file a folder or glob names is read while the campaign is checked, so one bad file among
many is reported (file and line) before anything runs, together with every other problem.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from fragility.campaign.config import CampaignError, load_campaign
from fragility.testing import small_campaign_text
from test_records_formats import at2_lines, knet_counts, knet_file, signal


def _write_records(root: Path) -> None:
    (root / "records").mkdir(parents=True)
    (root / "knet").mkdir()
    for i, name in enumerate(("RSN1_A.AT2", "RSN2_B.AT2")):
        lines = at2_lines(signal(300, 0.01, 0.2, seed=i), 0.01, "NGA-West2")
        (root / "records" / name).write_text("\n".join(lines) + "\n")
    (root / "records" / ".DS_Store").write_bytes(b"\x00\x01binary")
    for suffix in ("NS", "EW"):
        (root / "knet" / f"MYG0041103111446.{suffix}").write_text(knet_file(knet_counts(), direction=
                                                                           {"NS": "N-S", "EW": "E-W"}[suffix]))


def _campaign(root: Path, files: str) -> Path:
    text = small_campaign_text().replace('records = ["elcentro_1940_ns"]', f"files = {files}")
    path = root / "c.toml"
    path.write_text(text)
    return path


def _problems(path: Path) -> list[str]:
    with pytest.raises(CampaignError) as info:
        load_campaign(path)
    return info.value.problems


def test_globs_expand_sorted_and_named_after_their_files(tmp_path):
    """'records/*.AT2' and 'knet/*.NS', 'knet/*.EW' give four records in sorted order; the two
    K-NET components of one station share a stem, so they keep their whole file names."""
    _write_records(tmp_path)
    c = load_campaign(_campaign(tmp_path, '["records/*.AT2", "knet/*.NS", "knet/*.EW"]'))
    names = [f.name for f in c.ground_motions.files]
    assert names == ["RSN1_A", "RSN2_B", "MYG0041103111446.NS", "MYG0041103111446.EW"]
    assert all(Path(f.path).is_absolute() and len(f.sha256) == 64 for f in c.ground_motions.files)
    assert c.n_records == 4


def test_folder_takes_every_visible_file(tmp_path):
    """A folder entry takes every file in it except hidden ones (.DS_Store)."""
    _write_records(tmp_path)
    c = load_campaign(_campaign(tmp_path, '["records"]'))
    assert [f.name for f in c.ground_motions.files] == ["RSN1_A", "RSN2_B"]


def test_hash_is_by_content_so_moving_the_folder_keeps_it(tmp_path):
    """Expanded files enter the config hash by content, like single files."""
    _write_records(tmp_path / "one")
    shutil.copytree(tmp_path / "one", tmp_path / "two")
    files = '["records/*.AT2", "knet"]'
    a = load_campaign(_campaign(tmp_path / "one", files))
    b = load_campaign(_campaign(tmp_path / "two", files))
    assert a.config_hash == b.config_hash


def test_every_bad_file_is_reported_before_anything_runs(tmp_path):
    """Two damaged files among good ones: one problem line each, naming the entry, the file and
    its line, reported together with an unrelated problem (all at once, nothing run)."""
    _write_records(tmp_path)
    good = (tmp_path / "records" / "RSN1_A.AT2").read_text().splitlines()
    (tmp_path / "records" / "RSN3_bad_dt.AT2").write_text("\n".join(good[:3] + ["NPTS=   300,"] + good[4:]) + "\n")
    (tmp_path / "records" / "RSN4_cut.AT2").write_text("\n".join(good[:-3]) + "\n")
    path = _campaign(tmp_path, '["records/*.AT2"]')
    path.write_text(path.read_text().replace("models = [1, 2, 3, 4]", "models = [9]"))
    problems = _problems(path)
    assert len(problems) == 3 and all("\n" not in p for p in problems)
    bad_dt = next(p for p in problems if "RSN3_bad_dt.AT2" in p)
    cut = next(p for p in problems if "RSN4_cut.AT2" in p)
    assert "ground_motions.files[0]: " in bad_dt and "line 4: AT2 header has no DT" in bad_dt
    assert "truncated AT2 file" in cut and "line " in cut
    assert any("unknown model 9" in p for p in problems)


def test_settings_of_a_glob_entry_apply_to_each_file(tmp_path):
    """{path = "plain/*.txt", units = "g", dt_s = 0.01} reads every one-column file with them;
    without dt the problem says what to pass."""
    (tmp_path / "plain").mkdir()
    for i in range(2):
        (tmp_path / "plain" / f"r{i}.txt").write_text("0.01\n-0.2\n0.1\n0.05\n")
    c = load_campaign(_campaign(tmp_path, '[{path = "plain/*.txt", units = "g", dt_s = 0.01}]'))
    assert [(f.name, f.units, f.dt_s) for f in c.ground_motions.files] == [("r0", "g", 0.01), ("r1", "g", 0.01)]
    problems = _problems(_campaign(tmp_path, '[{path = "plain/*.txt", units = "g"}]'))
    assert len(problems) == 2 and all("--dt" in p and "dt_s" in p for p in problems)


@pytest.mark.parametrize("files, words", [
    ('["records/*.V2"]', "no record file matches 'records/*.V2'"),
    ('["empty"]', "record folder holds no files"),
    ('[{path = "records/*.AT2", name = "x"}]', "names one record but 'records/*.AT2' names a folder or glob"),
    ('["records/*.AT2", "records/RSN1_A.AT2"]', "is already given by ground_motions.files[0]"),
])
def test_glob_problems_are_one_line_each(tmp_path, files, words):
    """A glob that matches nothing, an empty folder, a name for many files, a file given twice."""
    _write_records(tmp_path)
    (tmp_path / "empty").mkdir()
    problems = _problems(_campaign(tmp_path, files))
    assert len(problems) == 1 and words in problems[0], problems
