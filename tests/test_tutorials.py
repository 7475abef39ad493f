"""The tutorials in docs/tutorials run top to bottom (with short runs), stored without outputs."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
TUTORIALS = sorted((REPO / "docs" / "tutorials").glob("*.ipynb"))
#: Short runs: the notebooks read these to stay within the suite's budget.
SHORT = {"NWN_TUTORIAL_DURATION": "8", "NWN_TUTORIAL_STARTS": "4", "NWN_TUTORIAL_WORKERS": "2"}


def test_both_tutorials_are_there() -> None:
    assert {p.name for p in TUTORIALS} == {"first_hypothesis.ipynb", "sweep_to_dataframe.ipynb"}


@pytest.mark.parametrize("notebook", TUTORIALS, ids=lambda p: p.stem)
def test_tutorial_is_stored_without_outputs(notebook: Path) -> None:
    nbformat = pytest.importorskip("nbformat")
    book = nbformat.read(notebook, as_version=4)
    code = [cell for cell in book.cells if cell.cell_type == "code"]
    assert code and all(not cell.outputs and cell.execution_count is None for cell in code)


@pytest.mark.parametrize("notebook", TUTORIALS, ids=lambda p: p.stem)
def test_tutorial_runs_top_to_bottom(notebook: Path, tmp_path: Path, monkeypatch) -> None:
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    for key, value in SHORT.items():
        monkeypatch.setenv(key, value)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    book = nbformat.read(notebook, as_version=4)
    client = nbclient.NotebookClient(book, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [out for cell in book.cells if cell.cell_type == "code" for out in cell.outputs
              if out.get("output_type") == "error"]
    assert not errors
    shown = [out for cell in book.cells if cell.cell_type == "code" for out in cell.outputs]
    assert shown, "the notebook shows nothing"
    stderr = "".join(out.get("text", "") for out in shown if out.get("name") == "stderr")
    assert "Warning" not in stderr and "warning" not in stderr, stderr
