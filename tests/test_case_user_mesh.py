"""A user's Gmsh mesh through the local stage (issue 19, item 5): examples/trapezoid.toml
on the trapezoid meshed 10 x 6 by examples/make_trapezoid_msh.py, `skwrinkle run --stage
local`."""
import importlib.util
import json
from pathlib import Path

from skwrinkle.cli import main
from skwrinkle.meshes.gmsh import write_gmsh

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def coarse_trapezoid(folder: Path) -> Path:
    """examples/trapezoid.toml on the trapezoid meshed 10 x 6 (make_trapezoid_msh.py)."""
    spec = importlib.util.spec_from_file_location("make_trapezoid_msh",
                                                  EXAMPLES / "make_trapezoid_msh.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    write_gmsh(module.trapezoid(10, 6), folder / "coarse.msh",
               points={"peak": tuple(module.CORNERS[2])}, surface="panel")
    text = (EXAMPLES / "trapezoid.toml").read_text().replace('"trapezoid.msh"', '"coarse.msh"')
    case = folder / "coarse.toml"
    case.write_text(text.replace('region = "all"', 'region = 0') +
                    '\n[solver]\nlinear = "scipy"\n')
    return case


def test_the_user_mesh_runs_through_the_local_stage(tmp_path, monkeypatch):
    """The largest wrinkled region of the coarse trapezoid holds the pin (its cable, the
    head's load) and buckles; summary.json records the stage run."""
    case = coarse_trapezoid(tmp_path)
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(case), "--stage", "local", "--quiet"]) == 0
    summary = json.loads((tmp_path / "trapezoid-out" / "summary.json").read_text())
    assert summary["case_file"]["stage"] == "local"
    local = summary["local"]
    assert local["counts"]["rod_elements"] == 1 and local["stable"]
    assert local["max_wrinkle_height_um"] > 100 * 0.025                # >> the 1e-4 t seed


