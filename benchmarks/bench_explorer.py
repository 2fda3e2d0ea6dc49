"""The explorer notebook at interactive speed: the kernel-side time of one widget change.

Run: .venv/bin/python benchmarks/bench_explorer.py [--changes 10]

Executes ``notebooks/03_explore.ipynb`` headless (nbclient, a ``python3`` kernel pinned to this
interpreter), then moves joint 2's acceleration limit ``--changes`` times (70, 60, 70, ...
deg/s²: the 9-knot Example 1 path, SLSQP) and reports the medians [s] of:

1. the update the widget's callback makes: the plan, the summary, the figure redrawn in place
   (``result.figure(kind, fig=fig)``, one live ``ipympl`` figure) and the plan sent to the one
   live MeshCat page (``rp.viewer().show``) — the target is <= 0.3 s;
2. the same plus rendering the figure once (``fig.canvas.draw()``; in JupyterLab the browser
   asks for that render after the callback: it is kernel time too);
3. the plan alone (``state.seconds``);
4. the reference, timed in the same kernel on the same results: the old explorer's way, a new
   PNG of the overview and a new self-contained meshcat page per change.

This machine's two cores are shared: absolute times wander by tens of per cent; compare
within one run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "notebooks" / "03_explore.ipynb"
TARGET = 0.3  # [s]

_DRIVE = """
import io, json, statistics, time
rows = []
for k in range({changes}):
    controls["acceleration_2"].value = 60.0 if k % 2 == 0 else 70.0
    update = state.update_seconds
    t0 = time.perf_counter()
    fig.canvas.draw()
    render = time.perf_counter() - t0
    t0 = time.perf_counter()
    buf = io.BytesIO()
    state.result.figure("overview", dpi=60).savefig(buf, format="png")
    page = rp.animate(state.result, inline=True, height=380).data
    rows.append({{"update": update, "render": render, "plan": state.seconds,
                 "old": time.perf_counter() - t0, "png": buf.tell(), "page": len(page),
                 "T": state.T}})
viewer.close()
print("ROWS" + json.dumps(rows))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--changes", type=int, default=10)
    args = ap.parse_args()
    import nbclient
    import nbformat
    from ipykernel.kernelspec import write_kernel_spec

    with tempfile.TemporaryDirectory() as tmp:
        kernels = Path(tmp) / "kernels"
        write_kernel_spec(str(kernels / "python3"), overrides={"argv": [
            sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"]})
        os.environ["JUPYTER_PATH"] = tmp
        nb = nbformat.read(NOTEBOOK, as_version=4)
        nb.cells.append(nbformat.v4.new_code_cell(_DRIVE.format(changes=args.changes)))
        start = time.perf_counter()
        nbclient.NotebookClient(nb, kernel_name="python3", timeout=300,
                                resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
        print(f"notebook executed and driven in {time.perf_counter() - start:.1f} s")
    text = "".join(out.get("text", "") for out in nb.cells[-1].outputs)
    rows = json.loads(re.search(r"ROWS(.*)", text).group(1))

    def median(key: str, plus: str | None = None) -> float:
        return statistics.median(r[key] + (r[plus] if plus else 0.0) for r in rows)

    update, full = median("update"), median("update", "render")
    print(f"{len(rows)} changes of joint 2's acceleration limit (9 knots, T = "
          f"{rows[0]['T']:.4f} / {rows[1]['T']:.4f} s), medians [s]:")
    print(f"  widget callback (plan, summary, figure in place, live 3-D page): {update:.3f}"
          f"  {'<=' if update <= TARGET else '>'} {TARGET} s target")
    print(f"  ... plus rendering the figure once:                            {full:.3f}"
          f"  {'<=' if full <= TARGET else '>'} {TARGET} s target")
    print(f"  the plan alone:                                                {median('plan'):.3f}")
    print(f"  reference, the old way (new overview PNG + new page, the plan excluded): "
          f"{median('old'):.3f} (PNG {rows[0]['png'] / 1e3:.0f} kB, page "
          f"{rows[0]['page'] / 1e6:.2f} MB per change)")


if __name__ == "__main__":
    main()
