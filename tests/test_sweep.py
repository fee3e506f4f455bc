"""Sweeps: same rows on processes and dask, resume, failures, grid parsing, CLI errors."""

import concurrent.futures
import csv
import os
import signal
import subprocess
import sys
import time

import pytest

from safeadmit_drake import sweep
from safeadmit_drake.cli import main
from safeadmit_drake.sweep_table import PARQUET_NAME

DURATION = 12.0
"""Long enough for the interaction force, which starts at t = 10 s."""

GRID = {
    "force.amplitude": ["[0.5,0]", [1.0, 0.0]],
    "force.profile": ["paper-smooth", "paper-literal"],
}
GRID_ARGS = [
    "--grid",
    "force.amplitude=[0.5,0];[1.0,0.0]",
    "--grid",
    "force.profile=paper-smooth,paper-literal",
]


def _points(grid=GRID, **kwargs):
    return sweep.grid_points("paper-tracking", grid, duration=DURATION, **kwargs)


def _read_csv(out):
    with open(out / sweep.CSV_NAME, newline="") as stream:
        return list(csv.DictReader(stream))


def _wait_for_a_row(out, process, timeout=60):
    deadline = time.monotonic() + timeout
    while not ((out / sweep.CSV_NAME).exists() and _read_csv(out)):
        assert process.poll() is None, process.stderr.read()
        assert time.monotonic() < deadline, "no row written"
        time.sleep(0.05)


def _without_timing(rows):
    return {row["key"]: {k: v for k, v in row.items() if k not in sweep.TIMING_COLUMNS} for row in rows}


def test_split_values_respects_brackets_and_quotes():
    assert sweep.split_values("[1,0],[2,0]") == ["[1,0]", "[2,0]"]
    assert sweep.split_values("[1,0];[2,0]") == ["[1,0]", "[2,0]"]
    assert sweep.split_values("1e-3, 1e-2") == ["1e-3", "1e-2"]
    assert sweep.split_values("'a,b',{x: [1, 2]}") == ["'a,b'", "{x: [1, 2]}"]


def test_grid_is_the_cartesian_product_with_controllers_fastest():
    points = _points(controllers=("proposed", "ppc"))
    assert len(points) == 8
    assert [p.controller for p in points[:2]] == ["proposed", "ppc"]
    assert points[0].parameters == (("force.amplitude", "[0.5,0]"), ("force.profile", "paper-smooth"))
    assert points[-1].all_overrides == ("force.amplitude=[1.0, 0.0]", "force.profile=paper-literal")
    assert len({p.key for p in points}) == 8


def test_key_is_a_stable_hash_of_the_resolved_run():
    point = sweep.SweepPoint("paper-tracking", overrides=("duration=3",))
    # The same in every process and session: a fresh interpreter with another hash seed agrees.
    code = (
        "from safeadmit_drake import sweep;"
        "print(sweep.SweepPoint('paper-tracking', overrides=('duration=3',)).key)"
    )
    other = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONHASHSEED": "123"},
    )
    assert point.key == other.stdout.strip()
    assert point.key == sweep.SweepPoint("paper-tracking", duration=3.0).key
    assert point.key != sweep.SweepPoint("paper-tracking", overrides=("duration=4",)).key
    assert point.key != sweep.SweepPoint("paper-tracking", "ppc", overrides=("duration=3",)).key
    same = [
        sweep.SweepPoint("paper-tracking", parameters=(("force.amplitude", v),))
        for v in ("[1,0]", "[1.0, 0.0]")
    ]
    assert same[0].key == same[1].key


def test_process_pool_and_dask_give_identical_rows(tmp_path):
    distributed = pytest.importorskip("distributed")
    points = _points()
    with sweep.process_executor(2) as executor:
        local = sweep.run_sweep(points, executor, tmp_path / "local", progress=False)
    assert sorted(local.computed) == sorted(p.key for p in points) and not local.failed
    assert all(isinstance(row["max_constraint_value"], float) for row in local.rows)
    assert len({row["ise"] for row in local.rows}) == 4  # the grid changes the runs

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        status = main(
            ["sweep", "paper-tracking", *GRID_ARGS, "--duration", str(DURATION)]
            + ["--out", str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address]
        )
    assert status == 0
    on_processes = _without_timing(_read_csv(tmp_path / "local"))
    on_dask = _without_timing(_read_csv(tmp_path / "dask"))
    assert on_dask == on_processes
    assert len(on_dask) == 4


def test_results_load_as_a_typed_table(tmp_path):
    pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    points = _points({"force.amplitude": ["[0.5,0]", "[1,0]"]})
    with concurrent.futures.ThreadPoolExecutor(1) as executor:
        outcome = sweep.run_sweep(points, executor, tmp_path, progress=False)
    assert outcome.parquet_path == tmp_path / PARQUET_NAME
    frame = sweep.load_results(tmp_path)
    from_csv = sweep.load_results(tmp_path, prefer_parquet=False)
    assert frame.equals(from_csv)
    assert list(frame["force.amplitude"]) == ["[0.5, 0.0]", "[1.0, 0.0]"]
    assert frame["max_constraint_value"].dtype == float
    assert list(frame["error"]) == ["", ""]
    assert frame["max_position_1"].iloc[1] > frame["max_position_1"].iloc[0] > 0.1


def test_rerun_computes_only_the_missing_points(tmp_path):
    points = _points()
    with sweep.process_executor(2) as executor:
        first = sweep.run_sweep(points[:2], executor, tmp_path, progress=False)
    before = {row["key"]: row for row in _read_csv(tmp_path)}
    # A third row cut short, as when a process is killed while writing it.
    with open(tmp_path / sweep.CSV_NAME, "a") as stream:
        stream.write(f"{points[2].key},paper-tracking,propo")

    with sweep.process_executor(2) as executor:
        second = sweep.run_sweep(points, executor, tmp_path, progress=False)
    assert first.computed and sorted(second.skipped) == sorted(first.computed)
    assert sorted(second.computed) == sorted(p.key for p in points[2:])
    after = {row["key"]: row for row in _read_csv(tmp_path)}
    assert sorted(after) == sorted(p.key for p in points)
    for key, row in before.items():
        assert after[key] == row  # same wall time: not simulated again


def test_points_of_one_run_share_its_row(tmp_path):
    short = {"duration": 1.0}
    stiffness = sweep.grid_points(
        "paper-tracking", {"proposed.stiff.stiffness": ["[40,40]", "[60,60]"]}, **short
    )
    hysteresis = sweep.grid_points("paper-tracking", {"proposed.hysteresis": ["1e-3", "1e-2"]}, **short)
    with concurrent.futures.ThreadPoolExecutor(1) as executor:
        sweep.run_sweep(stiffness, executor, tmp_path, progress=False)
        second = sweep.run_sweep(hysteresis, executor, tmp_path, progress=False)
    assert second.skipped == [stiffness[0].key] == [hysteresis[0].key]  # both are the defaults
    assert second.rows[0]["proposed.hysteresis"] == 0.001
    rows = {row["key"]: row for row in _read_csv(tmp_path)}
    assert len(rows) == 3
    assert rows[stiffness[0].key]["proposed.stiff.stiffness"] == "[40.0, 40.0]"
    assert rows[stiffness[0].key]["proposed.hysteresis"] == "0.001"


def test_interrupted_command_resumes_where_it_stopped(tmp_path):
    out = tmp_path / "sweep"
    args = ["sweep", "paper-tracking", *GRID_ARGS, "--duration", str(DURATION), "--out", str(out)]
    process = subprocess.Popen(
        [sys.executable, "-m", "safeadmit_drake.cli", *args, "--workers", "1"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    _wait_for_a_row(out, process)
    os.kill(process.pid, signal.SIGINT)
    assert process.wait(timeout=60) == 130
    assert "run the same command to resume" in process.stderr.read()
    finished = {row["key"] for row in _read_csv(out)}
    assert 1 <= len(finished) < 4

    assert main([*args, "--workers", "2"]) == 0
    rows = _read_csv(out)
    assert len(rows) == 4 and finished < {row["key"] for row in rows}
    assert all(row["error"] == "" for row in rows)


def test_a_failing_point_records_its_error_and_is_retried(tmp_path):
    points = _points({"proposed.stiff.stiffness": ["[40,40]", "[-1,-1]"]})
    good, bad = points
    with sweep.process_executor(2) as executor:
        outcome = sweep.run_sweep(points, executor, tmp_path, progress=False)
    assert outcome.failed == [bad.key]
    rows = {row["key"]: row for row in outcome.rows}
    assert rows[bad.key]["error"].startswith("proposed.stiff: ")
    assert "max_constraint_value" not in rows[bad.key]
    assert rows[good.key]["error"] == "" and rows[good.key]["max_constraint_value"] < 0

    with sweep.process_executor(2) as executor:
        again = sweep.run_sweep(points, executor, tmp_path, progress=False)
    assert again.computed == [bad.key] and again.skipped == [good.key]
    assert len(_read_csv(tmp_path)) == 2  # the retried point's row replaced the old one


def test_any_exception_of_a_run_becomes_its_error(monkeypatch):
    def explode(scenario, controller):
        raise RuntimeError("integrator failed")

    monkeypatch.setattr("safeadmit_drake.simulate.simulate", explode)
    row = sweep.run_point(sweep.SweepPoint("paper-tracking", parameters=(("duration", "1"),)))
    assert row["error"] == "RuntimeError: integrator failed"
    assert row["duration"] == 1 and row["controller"] == "proposed"


@pytest.mark.parametrize(
    "grid, field",
    [
        ("proposed.hysterezis=1e-3,1e-2", "proposed.hysterezis"),
        ("proposed.hysteresis=1e-3,abc", "proposed.hysteresis"),
        ("force.amplitude=1,2", "force.amplitude"),
        ("proposed.hysteresis=1e-3,,1e-2", "proposed.hysteresis"),
        ("proposed.hysteresis", "proposed.hysteresis"),
    ],
)
def test_bad_grid_exits_2_naming_the_field(tmp_path, capsys, grid, field):
    out = tmp_path / "never"
    assert main(["sweep", "paper-tracking", "--grid", grid, "--out", str(out)]) == 2
    message = capsys.readouterr().err
    assert message.startswith(f"safeadmit: error: {field}") and message.count("\n") == 1
    assert not out.exists()


def test_unknown_controller_exits_2(tmp_path, capsys):
    args = ["sweep", "paper-tracking", "--grid", "force.amplitude=[1,0]", "--controller", "pid"]
    assert main([*args, "--out", str(tmp_path / "never")]) == 2
    assert "controllers: unknown controller 'pid'" in capsys.readouterr().err
