"""The notebooks in notebooks/: stored without outputs, and they run headless without an error.

Each notebook is executed with nbclient on a ``python3`` kernel that is pinned to this
interpreter: a kernelspec written into a temporary ``JUPYTER_PATH`` folder (which Jupyter searches
before the user's and the system's) runs ``sys.executable -m ipykernel_launcher``, so a stray
``python3`` kernelspec elsewhere cannot swap in another Python. An extra in-memory cell checks the
kernel's ``sys.executable``.

``03_explore.ipynb`` is interactive: after it ran, cells executed in its kernel move its widgets
(the knot count, a limit, the figure menu) and check that each change planned again (T changes,
then returns to the first value when the value is restored) and updated the summary, the one
live figure (the same Figure and canvas, redrawn in place) and the one live meshcat page (the
same server and URL, sent each plan); the live viewer's page itself is drawn in headless
Chromium by tests/test_visualization.py.
"""

from __future__ import annotations

import json
import re
import sys
import time
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")


NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
NAMES = ["01_thesis_example.ipynb", "02_your_own_arm.ipynb"]
EXPLORE = "03_explore.ipynb"
CELL_TIMEOUT = 120  # [s]


@pytest.fixture(scope="module")
def kernel_path(tmp_path_factory) -> Path:
    """A JUPYTER_PATH folder whose ``python3`` kernel is this interpreter."""
    from ipykernel.kernelspec import write_kernel_spec

    root = tmp_path_factory.mktemp("jupyter")
    write_kernel_spec(root / "kernels" / "python3")
    return root


@pytest.mark.parametrize("name", NAMES + [EXPLORE])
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


# ------------------------------------------------------------------------- 03_explore.ipynb
#: Run in the explorer's kernel after the notebook: drive its widgets, record what each change
#: did (the figure and the 3-D view's identities: one of each for the session).
_DRIVE = """
import json
import urllib.request

def snapshot():
    r = state.result
    return {"T": state.T, "replans": state.replans, "error": state.error,
            "binding": r.binding(), "method": r.optimizer.method, "n": len(r.intervals),
            "deviation": r.path_deviation.max, "summary": summary.value,
            "seconds": state.seconds, "update": state.update_seconds,
            "fig": id(fig), "canvas": id(fig.canvas), "axes": len(fig.axes),
            "ylabel": fig.axes[0].get_ylabel(), "title": fig._suptitle.get_text(),
            "view": view.value, "url": viewer.url, "pid": viewer.server.pid,
            "shown": viewer.shown, "scene_T": viewer.scene.duration,
            "knots_3d": len(viewer.scene.knot_points), "status": status.value}

record = {"start": snapshot()}
controls["samples"].value = 15
record["samples 15"] = snapshot()
controls["samples"].value = 9
record["samples 9"] = snapshot()
controls["acceleration_2"].value = 35.0
record["acceleration 35"] = snapshot()
controls["acceleration_2"].value = 70.0
record["acceleration 70"] = snapshot()
shown.value = "torque"
record["torque figure"] = snapshot()
page = urllib.request.urlopen(viewer.url, timeout=10).read().decode("utf-8", "replace")
record["page"] = {"size": len(page), "meshcat": "MeshCat" in page}
print("RECORD" + json.dumps(record))
viewer.close()
"""


def test_explore_notebook_replans_when_its_widgets_change(kernel_path, monkeypatch, tmp_path):
    pytest.importorskip("ipywidgets")
    monkeypatch.setenv("JUPYTER_PATH", str(kernel_path))
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = nbformat.read(NOTEBOOKS / EXPLORE, as_version=4)
    nb.cells.append(nbformat.v4.new_code_cell(_DRIVE))
    client = nbclient.NotebookClient(nb, kernel_name="python3", timeout=CELL_TIMEOUT,
                                     allow_errors=False,
                                     resources={"metadata": {"path": str(NOTEBOOKS)}})
    start = time.perf_counter()
    client.execute()
    print(f"{EXPLORE}: executed and driven in {time.perf_counter() - start:.1f} s")
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            assert out.get("output_type") != "error", out
    # The explorer is displayed as widgets.
    views = [out for cell in nb.cells for out in cell.get("outputs", [])
             if "application/vnd.jupyter.widget-view+json" in out.get("data", {})]
    assert views, "the explorer's widgets are displayed"
    text = "".join(out.get("text", "") for out in nb.cells[-1].outputs)
    record = json.loads(re.search(r"RECORD(.*)", text).group(1))
    page = record.pop("page")
    first = record["start"]

    # The first plan: Example 1 (SLSQP, 8 intervals): T = 5.8549 s, joint 2's 70 deg/s^2 binds.
    assert first["error"] is None and first["replans"] == 1
    assert first["method"] == "slsqp" and first["n"] == 8
    assert first["T"] == pytest.approx(5.8549, abs=1e-4)
    assert "acceleration joint2 upper" in first["binding"]
    assert first["deviation"] == pytest.approx(0.0132, abs=1e-4)   # [m], 13.2 mm
    # Every change planned once more and changed T; restoring the value restored T.
    moved = record["samples 15"]
    assert moved["replans"] == 2 and moved["n"] == 14 and moved["method"] == "ipopt"
    assert abs(moved["T"] - first["T"]) > 1e-3
    assert moved["deviation"] < first["deviation"] / 2           # more knots follow the curve
    back = record["samples 9"]
    assert back["replans"] == 3 and back["T"] == pytest.approx(first["T"], abs=1e-9)
    slow = record["acceleration 35"]
    assert slow["replans"] == 4 and slow["T"] > first["T"] + 1.0
    assert "acceleration joint2 lower" in slow["binding"]
    again = record["acceleration 70"]
    assert again["replans"] == 5 and again["T"] == pytest.approx(first["T"], abs=1e-9)
    assert again["binding"] == first["binding"]
    # The figure menu redraws the same figure without planning again.
    torque = record["torque figure"]
    assert torque["replans"] == 5 and torque["ylabel"] == "joint torque [N m]"
    # The summary follows each plan; one figure and one 3-D page serve the whole session:
    # the same Figure and canvas redrawn in place, the same viewer page (its server, its
    # URL) sent each new plan, whose animation lasts that plan's T.
    for name, snap in record.items():
        assert f"<b>{snap['T']:.4f} s</b>, feasible" in snap["summary"]
        assert "binding" in snap["summary"] and "path deviation" in snap["summary"]
        assert f"max {1e3 * snap['deviation']:.3f} mm" in snap["summary"]
        assert (snap["fig"], snap["canvas"]) == (first["fig"], first["canvas"]), name
        assert snap["view"] == first["view"] and snap["url"] in snap["view"], name
        assert snap["url"].startswith("http://127.0.0.1:") and snap["pid"] == first["pid"]
        assert snap["shown"] == snap["replans"] and snap["scene_T"] == pytest.approx(snap["T"])
        assert snap["knots_3d"] == snap["n"] + 1 and snap["status"] == ""
        assert f"T = {snap['T']:.4f} s" in snap["title"]
    assert first["axes"] == 2 and first["ylabel"] == "joint acceleration [deg/s²]"
    assert len(first["view"]) < 1000                     # an iframe of the live page, once
    assert page["meshcat"] and page["size"] > 500        # the viewer page the iframe loads
    assert record["samples 15"]["summary"] != first["summary"]
    # How long each update took in the kernel (the benchmark's figure, not asserted here).
    print("updates [s]: " + ", ".join(f"{k} {v['update']:.3f}" for k, v in record.items()))
