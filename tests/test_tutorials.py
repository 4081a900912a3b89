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
