"""The notebooks in notebooks/: stored without outputs, and each executes without error
(nbclient, the venv's python3 kernel; an exception in any cell fails the test)."""
import os
from pathlib import Path

import pytest

from conftest import BIN, REPO, shared_data

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))


def test_there_are_five_notebooks():
    assert len(NOTEBOOKS) >= 5, NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_uses_the_module_not_the_binary(path):
    nb = nbformat.read(path, as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "import brdfkit" in code and "subprocess" not in code, path.name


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


def needs_data(nb):
    """A notebook reads the measured data when a code cell uses its folder, `DATA / ...`."""
    return any(c.cell_type == "code" and "DATA /" in c.source for c in nb.cells)


def test_needs_data_tells_the_data_notebooks_apart():
    by_name = {p.stem: needs_data(nbformat.read(p, as_version=4)) for p in NOTEBOOKS}
    assert by_name["01-fit-measured-material"] and by_name["03-colour-pipeline"], by_name
    assert by_name["05-best-fit-in-mitsuba"], by_name
    assert not by_name["02-mitsuba-comparison"] and not by_name["04-lut-in-a-shader"], by_name


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes(path, monkeypatch):
    monkeypatch.setenv("BRDFKIT_BIN", str(BIN))
    nb = nbformat.read(path, as_version=4)
    if needs_data(nb):
        monkeypatch.setenv("BRDFKIT_SHARED_DATA", str(shared_data("cornell", "spectral", "rgl")))
    client = nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()  # raises CellExecutionError on the first failing cell
