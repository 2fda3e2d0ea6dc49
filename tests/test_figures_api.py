"""The public figure API (#22 part 6): ``r.figure(kind)`` and ``rp.figures(r)`` are the PNGs'
figures as matplotlib Figures, and the notebooks reach robopath through ``rp`` alone."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import numpy as np
import pytest

import robopath as rp
from robopath.output.canvas import drawing_style, save_png

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"


@pytest.fixture(scope="module")
def result():
    return rp.plan(ROOT / "configs" / "example1_bezier.toml", method="slsqp")


def test_a_figure_is_the_png_that_plot_writes(result, tmp_path):
    written = {p.name: p for p in rp.plot(result, tmp_path / "png", dpi=120)}
    for kind, name in (("velocity", "joint_velocities.png"), ("torque", "joint_torques.png"),
                       ("path", "path.png"), ("overview", "overview.png")):
        fig = result.figure(kind, dpi=120)
        with drawing_style():           # the PNGs' text rendering (no hinting)
            save_png(fig, tmp_path / f"again_{name}", 120)
        assert (tmp_path / f"again_{name}").read_bytes() == written[name].read_bytes(), kind


def test_every_figure_of_plot_and_their_names(result, tmp_path):
    figs = rp.figures(result)
    written = [p.name for p in rp.plot(result, tmp_path)]
    from robopath.output.plots import plot_files

    assert [plot_files()[k] for k in figs] == written
    assert list(figs)[:5] == ["position", "velocity", "acceleration", "jerk", "torque"]
    # A PNG's stem names the same figure; the figures are distinct objects.
    a, b = result.figure("joint_velocities"), result.figure("velocity")
    assert a is not b and a.axes[0].get_ylabel() == b.axes[0].get_ylabel() == \
        "joint velocity [deg/s]"
    assert len({id(f) for f in figs.values()}) == len(figs)
    with pytest.raises(rp.InputError, match="unknown figure 'speed'"):
        result.figure("speed")


def test_the_figure_draws_the_trajectory(result):
    fig = result.figure("velocity")
    line = next(ln for ln in fig.axes[0].get_lines() if ln.get_label() == "joint1")
    t, y = (np.asarray(v, dtype=float) for v in line.get_data())
    np.testing.assert_allclose(y, np.degrees(result.spline(t, 1)[:, 0]), atol=1e-9)
    assert t[-1] == pytest.approx(result.total_time)
    from test_unit_system import example1

    si = rp.plan(example1(True))                  # Example 1's limits in rad, rad/s, ...
    assert si.total_time == pytest.approx(result.total_time, rel=1e-9)
    ax = si.figure("acceleration").axes[0]
    assert ax.get_ylabel() == "joint acceleration [rad/s²]"


def test_a_figure_the_result_cannot_have_is_told(result, tmp_path):
    data = json.loads(result.to_json())
    data["robot"]["urdf"] = str(tmp_path / "gone.urdf")      # no robot model: no torques
    with pytest.warns(rp.RobopathWarning, match="left out"):
        figs = rp.figures(data, ["torque", "velocity"])
    assert list(figs) == ["velocity"]


def _robopath_imports(source: str) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names if a.name.startswith("robopath")]
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("robopath"):
            names.append(node.module)
    return names


@pytest.mark.parametrize("name", sorted(p.name for p in NOTEBOOKS.glob("*.ipynb")))
def test_notebooks_use_the_public_api_only(name):
    nb = json.loads((NOTEBOOKS / name).read_text())
    code = "\n".join("".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code")
    code = "\n".join(line for line in code.splitlines() if not line.startswith("%"))
    assert _robopath_imports(code) == ["robopath"], name    # `import robopath as rp`, only
    for internal in ("plots.", "trajectory_from_result", "build_problem", "RobotModel",
                     "make_curve", "rebuild", "robopath.output"):
        assert internal not in code, (name, internal)


def test_a_figure_redrawn_in_place_is_the_fresh_figure(result):
    """fig=: the kind drawn into the given Figure (a bare one gets the Agg canvas); a
    per-joint figure drawn again keeps its Axes and draws the same pixels as a fresh one;
    whatever a user added, or another kind, makes it start from an empty figure."""
    from matplotlib.figure import Figure
    from matplotlib.offsetbox import AnchoredText

    from robopath.output import canvas

    def pixels(f):
        with drawing_style():
            f.canvas.draw()
            return np.asarray(f.canvas.buffer_rgba()).copy()

    fig = Figure(figsize=(10, 5), dpi=72)
    assert result.figure("acceleration", fig=fig) is fig and len(fig.axes) == 2
    axes = list(fig.axes)
    result.figure("velocity", fig=fig)
    assert fig.axes == axes and fig.axes[0].get_ylabel() == "joint velocity [deg/s]"
    fresh = result.figure("velocity", fig=Figure(figsize=(10, 5), dpi=72))
    np.testing.assert_array_equal(pixels(fig), pixels(fresh))
    fig.axes[0].add_artist(AnchoredText("a note", loc="center"))
    fig.text(0.5, 0.5, "mine")
    result.figure("jerk", fig=fig)
    assert fig.axes[0] not in axes and not fig.axes[0].artists
    texts = [t.get_text() for t in fig.texts]
    assert "mine" not in texts and len(texts) == 1 and "Optimum joint jerks" in texts[0]
    result.figure("overview", fig=fig)
    assert len(fig.axes) == 6
    result.figure("acceleration", fig=fig)
    assert len(fig.axes) == 2
    from robopath.output.plots import figures_of

    with pytest.raises(rp.InputError, match="one kind"):
        figures_of(result.to_dict(), figures=["velocity", "jerk"], into=fig)
    with pytest.raises(rp.InputError):
        result.figure("nope", fig=fig)
    assert canvas._TARGET.get() is None                 # nothing left for the next figure
