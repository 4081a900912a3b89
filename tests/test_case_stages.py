"""`skwrinkle run` through the local and conventional stages for the built-in descriptions
(issue 19, item 3), at small sizes: the twisted hub's ring, the sheared rectangle's
wrinkled panel; the examples hold the local settings `--stage local` runs."""
import json
from pathlib import Path

import pytest

from skwrinkle.casefile import case_from_dict, read_case, run_case
from skwrinkle.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
HUB = """
[problem]
builtin = "twisted_hub"
[problem.parameters]
radial_divisions = 8
[analysis]
stage = "global"
[local]
density = 1
[solver]
linear = "scipy"
"""


def test_run_stage_local_of_the_twisted_hub(tmp_path):
    case = tmp_path / "hub.toml"
    case.write_text(HUB)
    out = tmp_path / "out"
    assert main(["run", str(case), "--stage", "local", "--out", str(out), "--quiet"]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert {"local_boundaries.png", "local_shell.vtu", "local_w_AA.png", "summary.json",
            "wrinkle_map.png", "global.vtu"} <= set(names)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case_file"]["stage"] == "local" and summary["case_file"]["text"] == HUB
    region = summary["local_region"]
    assert region["corner"] is None and len(region["section_mm"]) == 2
    assert [kind for _, kind, *_ in region["gamma_segments"]] == ["taut"]   # a taut ring
    assert summary["local"]["counts"]["beam_elements"] == 0 and summary["local"]["stable"]


def test_run_stage_conventional_of_the_sheared_rectangle(tmp_path):
    raw = {"problem": {"builtin": "sheared_rectangle",
                       "parameters": {"cells_x": 12, "cells_y": 4}},
           "analysis": {"stage": "conventional"}, "conventional": {"density": 1},
           "solver": {"linear": "scipy"}}
    summary = run_case(case_from_dict(raw), tmp_path)
    assert summary["counts"]["shell_elements"] == 96                  # 48 quads, triangulated
    assert summary["max_wrinkle_height_um"] > 100 * 0.025            # wrinkled: >> 1e-4 t
    assert summary["wrinkle_count_AA"] >= 2 and summary["stable"]
    assert (tmp_path / "conventional_shell.vtu").is_file()


@pytest.mark.parametrize("name", ["twisted_hub", "sheared_rectangle", "trapezoid"])
def test_the_examples_hold_their_local_settings(name):
    case = read_case(EXAMPLES / f"{name}.toml")
    assert case.stage == "global" and case.raw["local"]["density"] == 1   # --stage local
    assert case.local.region == ("all" if name == "trapezoid" else 0)
