"""Every tutorial and assignment runs top to bottom as a notebook (converted from its
jupytext percent script) at the small size, shows its figures inline and saves them."""
import os
import re
from pathlib import Path

import jupytext
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).parents[1] / "tutorials"
TUTORIALS = sorted(ROOT.glob("[0-9]*.py"))
ASSIGNMENTS = sorted((ROOT / "assignments").glob("a[0-9]_*.py"))


def execute(notebook, tmp_path, monkeypatch):
    """Run ``notebook`` in a fresh python3 kernel in ``tmp_path`` at the small size; an
    exception in any cell (a failed assert among them) fails the test."""
    monkeypatch.setenv("SKWRINKLE_TUTORIAL_SIZE", "small")
    monkeypatch.setenv("SKWRINKLE_TUTORIAL_OUT", str(tmp_path))
    monkeypatch.delenv("MPLBACKEND", raising=False)      # the kernel draws inline, as in Jupyter
    # the kernel inherits the environment: skwrinkle (installed, or on PYTHONPATH) and the
    # checker and model solutions of the assignments
    paths = [str(ROOT / "assignments"), str(ROOT / "solutions"), os.environ.get("PYTHONPATH", "")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in paths if p))
    NotebookClient(notebook, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    cells = [c for c in notebook.cells if c.cell_type == "code"]
    assert cells and all(c.execution_count for c in cells), "a code cell did not run"
    return cells


def outputs(cells, kind):
    return [o for c in cells for o in c.outputs if kind in o.get("data", {})]


def printed(cells):
    return "".join(o.get("text", "") for c in cells for o in c.outputs if o.output_type == "stream")


@pytest.mark.parametrize("script", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs_as_a_notebook(script, tmp_path, monkeypatch):
    cells = execute(jupytext.read(script), tmp_path, monkeypatch)
    assert outputs(cells, "image/png"), "the notebook shows no figure"
    assert list(tmp_path.glob("*.png")), "the tutorial saved no figure"


@pytest.mark.parametrize("task", ASSIGNMENTS, ids=[p.stem for p in ASSIGNMENTS])
def test_assignment_runs_as_a_notebook_once_answered(task, tmp_path, monkeypatch):
    """The starter cell raises NotImplementedError until a student answers: here the model
    solution answers in its place, and the notebook's last cell must print PASS."""
    number = task.name[1]
    solution = next((ROOT / "solutions").glob(f"s{number}_*.py")).stem
    notebook = jupytext.read(task)
    starters = [c for c in notebook.cells if "raise NotImplementedError" in c.source]
    assert len(starters) == 1 and starters[0].cell_type == "code"
    starters[0].source = re.sub(r"raise NotImplementedError\(.*\)",
                                f"from {solution} import answer as model_answer\n"
                                "answer = model_answer(small=True)", starters[0].source)
    cells = execute(notebook, tmp_path, monkeypatch)
    assert f"Assignment {number}: PASS" in printed(cells), printed(cells)[-3000:]
    assert outputs(cells, "image/png"), "the notebook shows no figure"
    assert (tmp_path / f"answer_{number}.json").exists()


def test_tutorials_are_jupytext_percent_scripts():
    assert TUTORIALS and ASSIGNMENTS
    for script in TUTORIALS + ASSIGNMENTS:
        text = script.read_text()
        assert "format_name: percent" in text and text.count("# %%") >= 4, script.name


def test_notebooks_do_not_use___file__():
    """A notebook has no __file__: the tutorials and assignments must not read it."""
    for script in TUTORIALS + ASSIGNMENTS:
        assert "__file__" not in script.read_text(), script.name


def test_wrinkle_map_keeps_its_class_legend_beside_another_legend(tmp_path):
    """Tutorial 1 adds a legend for its dashed circle: the taut / wrinkled / slack legend
    must stay, inside the saved picture."""
    import matplotlib.pyplot as plt
    from matplotlib.legend import Legend

    from skwrinkle import plotting
    from skwrinkle.problems.annulus import LameAnnulus

    result, _ = LameAnnulus(radial_divisions=6).solve(increment=1.0)
    fig, ax = plt.subplots(figsize=(6, 6), constrained_layout=True)
    plotting.wrinkle_map(result, ax)
    ax.plot([0, 1], [0, 1], "k--", label="a line")
    ax.legend(loc="upper right")
    fig.canvas.draw()
    legends = {tuple(t.get_text() for t in a.get_texts()): a
               for a in ax.get_children() if isinstance(a, Legend)}
    classes = legends.get(("taut", "partly wrinkled", "wrinkled", "slack"))
    assert classes is not None and ("a line",) in legends, list(legends)
    box, page = classes.get_window_extent(), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
    plotting.save_figure(fig, tmp_path / "map.png")
    assert not plt.fignum_exists(fig.number)        # a script's figure is closed once saved


def test_save_figure_keeps_a_notebook_figure_open(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from skwrinkle import plotting

    monkeypatch.setattr(plotting, "_inline_backend", lambda: True)
    fig, ax = plt.subplots()
    plotting.save_figure(fig, tmp_path / "open.png")
    assert plt.fignum_exists(fig.number) and (tmp_path / "open.png").exists()
    plotting.save_figure(fig, tmp_path / "closed.png", close=True)
    assert not plt.fignum_exists(fig.number)
