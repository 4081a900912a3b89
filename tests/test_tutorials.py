"""Every tutorial runs top to bottom at a small size and writes its figures."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

TUTORIALS = sorted((Path(__file__).parents[1] / "tutorials").glob("[0-9]*.py"))


@pytest.mark.parametrize("script", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs_small(script, tmp_path):
    env = dict(os.environ, SKWRINKLE_TUTORIAL_SIZE="small", SKWRINKLE_TUTORIAL_OUT=str(tmp_path),
               MPLBACKEND="Agg")
    done = subprocess.run([sys.executable, str(script)], env=env, capture_output=True,
                          text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    assert list(tmp_path.glob("*.png")), "the tutorial wrote no figure"


def test_tutorials_are_jupytext_percent_scripts():
    assert TUTORIALS
    for script in TUTORIALS:
        text = script.read_text()
        assert "format_name: percent" in text and text.count("# %%") >= 4, script.name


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
