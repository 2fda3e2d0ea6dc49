"""The notebooks in notebooks/: stored without outputs, and they run headless without an error.

Each notebook is executed with nbclient on a ``python3`` kernel that is pinned to this
interpreter: a kernelspec written into a temporary ``JUPYTER_PATH`` folder (which Jupyter searches
before the user's and the system's) runs ``sys.executable -m ipykernel_launcher``, so a stray
``python3`` kernelspec elsewhere cannot swap in another Python. An extra in-memory cell checks the
kernel's ``sys.executable``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = ["01_thesis_example.ipynb", "02_your_own_arm.ipynb"]
CELL_TIMEOUT = 120  # [s]


@pytest.fixture(scope="module")
def kernel_path(tmp_path_factory) -> Path:
    """A JUPYTER_PATH folder whose ``python3`` kernel is this interpreter."""
    from ipykernel.kernelspec import write_kernel_spec

    root = tmp_path_factory.mktemp("jupyter")
    write_kernel_spec(root / "kernels" / "python3")
    return root


@pytest.mark.parametrize("name", NAMES)
def test_notebook_is_stored_without_outputs(name):
    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nbformat.validate(nb)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, "the notebook has code cells"
    for cell in code:
        assert cell.get("outputs") == [], f"cell {cell.get('id')} has stored outputs"
        assert cell.get("execution_count") is None, f"cell {cell.get('id')} has an execution count"


@pytest.mark.parametrize("name", NAMES)
def test_notebook_runs(name, kernel_path, monkeypatch, tmp_path):
    from jupyter_client.kernelspec import KernelSpecManager

    monkeypatch.setenv("JUPYTER_PATH", str(kernel_path))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    spec = KernelSpecManager().get_kernel_spec("python3")
    assert spec.argv[0] == sys.executable, spec.argv

    nb = nbformat.read(NOTEBOOKS / name, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell("import sys; print(sys.executable)"))
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=CELL_TIMEOUT,
                                     allow_errors=False,
                                     resources={"metadata": {"path": str(NOTEBOOKS)}})
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError on the first failing cell
    print(f"{name}: executed in {time.perf_counter() - start:.1f} s")

    check = nb.cells[-1].outputs
    assert check and check[0]["text"].strip() == sys.executable
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            assert out.get("output_type") != "error", out
    # The animation cell produced the inline page (an iframe with the MeshCat scene).
    html = [out["data"]["text/html"] for cell in nb.cells for out in cell.get("outputs", [])
            if out.get("output_type") in ("execute_result", "display_data")
            and "text/html" in out.get("data", {})]
    assert any("<iframe srcdoc=" in h and "MeshCat.Viewer" in h for h in html)
    images = [out for cell in nb.cells for out in cell.get("outputs", [])
              if "image/png" in out.get("data", {})]
    assert images, "the plots are drawn inline"
