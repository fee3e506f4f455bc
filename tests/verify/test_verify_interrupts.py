"""An interrupted campaign keeps every finished run, and the same command runs only the rest."""

import csv
import signal
import subprocess
import sys
import time

from safeadmit_drake.cli import main

RUNS = 30
"""Enough that the interrupt, sent once three rows are written, comes before the last run ends
even when this test's process is kept waiting for the CPU (12 runs could all finish first)."""


def _argv(out):
    return ["verify", "paper-tracking", "--runs", str(RUNS), "--workers", "2", "--out", str(out)]


def _rows(out):
    path = out / "results.csv"
    if not path.exists():
        return []
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def test_sigint_keeps_the_finished_runs_and_the_same_command_resumes(tmp_path, capsys):
    out = tmp_path / "campaign"
    process = subprocess.Popen(
        [sys.executable, "-m", "safeadmit_drake.cli", *_argv(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while len(_rows(out)) < 3:
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline, "no rows written"
        time.sleep(0.02)
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 130
    assert "run the same command to resume" in process.stderr.read()
    finished = {row["key"]: row for row in _rows(out)}
    assert 3 <= len(finished) < RUNS

    assert main(_argv(out)) in (0, 1)
    printed = capsys.readouterr().out
    rows = _rows(out)
    assert len(rows) == len({row["key"] for row in rows}) == RUNS  # none lost, none repeated
    assert f"{RUNS - len(finished)} new runs" in printed
    kept = {row["key"]: row for row in rows}
    assert all(kept[key] == row for key, row in finished.items())
