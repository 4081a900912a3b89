"""A user's membrane from Gmsh through a case file: examples/trapezoid.msh (its physical
curves, point and surface) solved as examples/trapezoid.toml describes it."""
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from skwrinkle.casefile import read_case, run_case
from skwrinkle.meshes.gmsh import read_gmsh

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_the_committed_mesh_is_what_the_script_makes():
    spec = importlib.util.spec_from_file_location("make_trapezoid", EXAMPLES / "make_trapezoid_msh.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    made = script.trapezoid()
    read = read_gmsh(EXAMPLES / "trapezoid.msh", boundaries=("foot", "pin"), points=("peak",))
    assert np.allclose(read.mesh.p, made.p) and np.array_equal(read.mesh.t, made.t)
    assert read.boundaries == ["foot", "head", "leech", "luff", "pin"]
    for name in read.boundaries:
        assert np.array_equal(np.sort(read.mesh.boundaries[name]), np.sort(made.boundaries[name]))
    assert read.points == {"peak": (320.0, 240.0)}
    assert sorted(read.mesh.subdomains) == ["panel"]


def test_trapezoid_case_runs_and_balances(tmp_path):
    """Dead loads: the foot's reactions balance the cable's 20 N and the peak's 5 N, the
    cable carries its tip load, and the panel wrinkles."""
    case = read_case(EXAMPLES / "trapezoid.toml")
    summary = run_case(case, tmp_path)
    n = np.array([60.0, 320.0]) / np.hypot(60.0, 320.0)          # the head's outward normal
    r = summary["reactions_N"]
    assert r["foot_u"] == pytest.approx(-(20.0 * n[0] + 5.0), rel=1e-8)
    assert r["foot_v"] == pytest.approx(-20.0 * n[1], rel=1e-8)
    assert summary["cable_tension_N"]["pin"] == pytest.approx(20.0, rel=1e-6)
    assert summary["wrinkled_area_mm2"] > 0
    assert summary["wrinkled_area_by_subdomain_mm2"]["panel"] == pytest.approx(
        summary["wrinkled_area_mm2"])
    assert (tmp_path / "summary.json").exists() and (tmp_path / "global.vtu").exists()
