"""The notebooks in notebooks/: stored without outputs, and each executes without error
(nbclient, the venv's python3 kernel; an exception in any cell fails the test)."""
import os
from pathlib import Path

import pytest

from conftest import BIN, REPO, SHARED

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))


def test_there_are_four_notebooks():
    assert len(NOTEBOOKS) >= 4, NOTEBOOKS


def stripped_problems(nb):
    bad = []
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code" and (cell.get("outputs") or cell.get("execution_count") is not None):
            bad.append(i)
    return bad


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_is_stripped(path):
    nb = nbformat.read(path, as_version=4)
    bad = stripped_problems(nb)
    assert not bad, f"{path.name}: cells {bad} hold outputs or execution counts (strip them before committing)"


def test_the_strip_check_catches_an_output():
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("1")
    cell.outputs = [nbformat.v4.new_output("execute_result", data={"text/plain": "1"}, execution_count=1)]
    cell.execution_count = 1
    nb.cells = [cell]
    assert stripped_problems(nb) == [0]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, monkeypatch):
    monkeypatch.setenv("BRDFKIT_BIN", str(BIN))
    monkeypatch.setenv("BRDFKIT_SHARED_DATA", str(SHARED))
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()  # raises CellExecutionError on the first failing cell
