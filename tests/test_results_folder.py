"""Run folders: replaced whole, foreign files refused, one writer at a time, atomic files, strict JSON."""

import json
import math

import pytest

from safeadmit_drake.cli import main
from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.reporting import MANIFEST_NAME, strict_json
from safeadmit_drake.results_folder import FolderLock, atomic_path

SHORT = ["--duration", "1"]


def _run(out, *argv):
    return main(["run", "paper-tracking", *SHORT, *argv, "--out", str(out)])


def test_a_second_run_replaces_the_first_whole(tmp_path, capsys):
    out = tmp_path / "run"
    assert _run(out, "--set", "controllers=[proposed, ablf]") == 0
    first = json.loads((out / MANIFEST_NAME).read_text())["files"]
    assert {"ablf.npz", "ablf_tracking.png", "comparison_trajectories.png"} <= set(first)
    assert _run(out) == 0  # the README's main command, run twice
    second = json.loads((out / MANIFEST_NAME).read_text())["files"]
    on_disk = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    assert on_disk == set(second) | {MANIFEST_NAME}  # no stale ablf.npz beside the new summary
    assert "ablf.npz" not in on_disk
    assert list(json.loads((out / "summary.json").read_text())["runs"]) == ["proposed"]


def test_a_folder_with_files_no_run_wrote_is_refused_unless_overwrite_which_keeps_them(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes")
    assert _run(out) == 2
    err = capsys.readouterr().err
    assert err.startswith("safeadmit: error: --out: ") and "notes.txt" in err and "--overwrite" in err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]  # as found: no lock left behind
    assert _run(out, "--overwrite") == 0
    assert _run(out, "--overwrite") == 0  # the first run's files replaced, the notes kept
    assert (out / "notes.txt").read_text() == "my notes" and (out / "summary.json").exists()


def test_a_second_writer_is_refused_while_the_first_holds_the_folder(tmp_path, capsys):
    out = tmp_path / "busy"
    with FolderLock(out):
        assert _run(out) == 2
        assert "another safeadmit process" in capsys.readouterr().err
        with pytest.raises(ScenarioError) as info:
            FolderLock(out).__enter__()
        assert info.value.field == "--out"
    assert _run(out) == 0  # released on exit


def test_atomic_path_keeps_the_old_file_when_writing_fails(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]
    with atomic_path(target) as tmp:
        tmp.write_text("new")
    assert target.read_text() == "new"


def test_strict_json_replaces_non_finite_numbers_and_says_why():
    reasons = {}
    value = strict_json({"a": math.nan, "b": [1.0, math.inf], "c": {"d": -math.inf, "e": 2}}, reasons=reasons)
    assert value == {"a": None, "b": [1.0, None], "c": {"d": None, "e": 2}}
    assert reasons == {"a": "nan", "b[1]": "inf", "c.d": "-inf"}
    json.dumps(value, allow_nan=False)
