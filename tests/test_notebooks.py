"""Every notebook runs top to bottom on a short horizon; its execution time is reported."""

import pathlib
import time

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("pandas")

NOTEBOOKS = sorted((pathlib.Path(__file__).parents[1] / "notebooks").glob("*.ipynb"))

HORIZON = "12"
"""Simulated seconds per run: the interaction force starts at 10 s."""


def test_the_four_studies_are_there():
    assert [path.stem[:2] for path in NOTEBOOKS] == ["01", "02", "03", "04"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda path: path.stem)
def test_notebook_runs_top_to_bottom(path, tmp_path, monkeypatch, record_property):
    monkeypatch.setenv("SAFEADMIT_NB_DURATION", HORIZON)
    monkeypatch.setenv("SAFEADMIT_NB_OUT", str(tmp_path))
    monkeypatch.setenv("SAFEADMIT_NB_WORKERS", "2")
    notebook = nbformat.read(path, as_version=4)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    assert all(not cell.outputs and cell.execution_count is None for cell in code)  # committed clean
    assert "SAFEADMIT_NB_DURATION" in code[0].source

    start = time.perf_counter()
    nbclient.NotebookClient(
        notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    ).execute()
    elapsed = time.perf_counter() - start
    record_property("execution_time_s", round(elapsed, 1))
    print(f"{path.name}: {elapsed:.1f} s at a {HORIZON} s horizon")

    assert f"horizon {HORIZON} s" in code[0].outputs[0].text
    assert list(tmp_path.rglob("*.png")) or list(tmp_path.rglob("results.csv"))
