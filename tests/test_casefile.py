"""Case files: the demo's case reads into the demo's inputs, a user's mesh with loads and
supports by name runs through the description, and --vary makes the cases of a sweep."""
import json

import numpy as np
import pytest
from skfem import MeshTri

from skwrinkle.casefile import parse_variations, read_case, run_case, sweep_cases, varied
from skwrinkle.globallocal import LocalOptions
from skwrinkle.meshes.gmsh import read_gmsh, write_gmsh
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.problems.description import MembraneProblem

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"

RECTANGLE_CASE = """
[problem]
mesh = "strip.msh"
name = "strip"
E = 1000.0
nu = 0.3
thickness = 0.1
[[problem.loads]]
type = "traction"
boundary = "right"
normal = 0.2
[[problem.supports]]
type = "fixed"
where = "left"
components = ["u"]
[[problem.supports]]
type = "fixed"
where = "origin"
components = ["v"]
[global]
increment = 0.5
[output]
vtu = false
"""


@pytest.fixture
def strip(tmp_path):
    mesh = MeshTri.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 1, 5)).with_defaults()
    write_gmsh(mesh, tmp_path / "strip.msh", points={"origin": (0.0, 0.0)})
    (tmp_path / "case.toml").write_text(RECTANGLE_CASE)
    return tmp_path


def test_corner_example_is_the_demo():
    """examples/corner.toml holds exactly what `skwrinkle demo` runs: CornerMembrane()
    and LocalOptions(density=2) with the automatic linear solver, the local stage."""
    case = read_case(EXAMPLES / "corner.toml")
    assert case.problem == CornerMembrane()
    assert case.local == LocalOptions(density=2)
    assert case.stage == "local" and case.solver["linear"] == "auto"
    assert len(case.description().pins) == 4


def test_gmsh_round_trip_keeps_the_names(strip):
    g = read_gmsh(strip / "strip.msh", boundaries=("left", "right"), points=("origin",))
    assert g.boundaries == ["bottom", "left", "right", "top"]
    assert g.points == {"origin": (0.0, 0.0)}
    assert sorted(g.mesh.subdomains) == ["membrane"]
    mesh = MeshTri.init_tensor(np.linspace(0, 2, 9), np.linspace(0, 1, 5)).with_defaults()
    for name, facets in mesh.boundaries.items():
        midpoints = np.sort(mesh.p[:, mesh.facets[:, facets]].mean(axis=1), axis=1)
        again = np.sort(g.mesh.p[:, g.mesh.facets[:, g.mesh.boundaries[name]]].mean(axis=1), axis=1)
        assert np.allclose(midpoints, again)


def test_a_user_mesh_case_runs_the_description(strip):
    """Uniaxial dead tension 0.2 N/mm: the reaction of the held edge is -0.2 N/mm x 1 mm."""
    case = read_case(strip / "case.toml")
    assert isinstance(case.problem, MembraneProblem) and case.stepping == {"increment": 0.5}
    out = strip / "out"
    out.mkdir()
    summary = run_case(case, out)
    assert summary["reactions_N"]["left_u"] == pytest.approx(-0.2, rel=1e-8)
    written = json.loads((out / "summary.json").read_text())
    assert written["complete"] and (out / "wrinkle_map.png").exists()
    assert not (out / "global.vtu").exists()


def test_vary_makes_the_cases_of_a_sweep(strip):
    corner = read_case(EXAMPLES / "corner.toml")
    variations = parse_variations(["thickness=0.01,0.005", "T2=3.0,30.0"])
    assert variations == {"thickness": [0.01, 0.005], "T2": [3.0, 30.0]}
    assert parse_variations(["local.lbc=LBC1, LBC3"]) == {"local.lbc": ["LBC1", "LBC3"]}
    cases = sweep_cases(corner, variations)
    assert [changes for changes, _ in cases] == [
        {"thickness": 0.01, "T2": 3.0}, {"thickness": 0.01, "T2": 30.0},
        {"thickness": 0.005, "T2": 3.0}, {"thickness": 0.005, "T2": 30.0}]
    assert [(c.problem.thickness, c.problem.T2) for _, c in cases] == [
        (0.01, 3.0), (0.01, 30.0), (0.005, 3.0), (0.005, 30.0)]
    assert varied(corner, "local.density", 3).local.density == 3
    described = varied(read_case(strip / "case.toml"), "thickness", 0.05)
    assert described.problem.thickness == 0.05


def test_every_example_reads(tmp_path):
    """Each case file in examples/ is valid."""
    files = sorted(EXAMPLES.glob("*.toml"))
    assert files
    for path in files:
        read_case(path)
