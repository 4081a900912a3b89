"""Atomic writes: nothing half-written is left behind, the usual file mode is kept; the
deprecated script loader still works."""
import json
import os

import numpy as np
import pytest

from skwrinkle.io import atomic_write, save_json


def test_atomic_write_replaces_only_on_success(tmp_path):
    target = tmp_path / "result.json"
    save_json(target, {"a": np.float64(1.5), "b": np.arange(3), "c": float("nan")})
    assert json.loads(target.read_text()) == {"a": 1.5, "b": [0, 1, 2], "c": None}
    with pytest.raises(RuntimeError):
        with atomic_write(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("interrupted")
    assert json.loads(target.read_text())["a"] == 1.5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]


def test_written_files_have_the_usual_mode(tmp_path):
    umask = os.umask(0o022)
    try:
        path = save_json(tmp_path / "x.json", {})
    finally:
        os.umask(umask)
    assert (path.stat().st_mode & 0o777) == 0o644


def test_load_script_still_loads_a_file_but_is_deprecated(tmp_path):
    from skwrinkle.io import load_script

    (tmp_path / "script.py").write_text("ANSWER = 42\n")
    with pytest.warns(DeprecationWarning, match="load_script is deprecated"):
        module = load_script(tmp_path / "script.py", "_skwrinkle_test_script")
    assert module.ANSWER == 42


def strict(text):
    """JSON as a strict parser reads it: NaN, Infinity and -Infinity are errors."""
    def refuse(token):
        raise ValueError(f"{token} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_numpy_nan_and_infinities_are_written_as_null(tmp_path):
    data = {"nan": np.float64("nan"), "inf": np.float32("inf"), "ninf": -np.inf,
            "list": [np.float64(1.5), np.float64("-inf")], "array": np.array([np.nan, 2.0]),
            "bool": np.bool_(True), "int": np.int64(3)}
    path = save_json(tmp_path / "x.json", data)
    assert strict(path.read_text()) == {"nan": None, "inf": None, "ninf": None,
                                        "list": [1.5, None], "array": [None, 2.0],
                                        "bool": True, "int": 3}


def test_the_shell_vtu_carries_displacement_imperfection_forces_and_moments(tmp_path):
    import meshio
    from skfem import MeshTri

    from skwrinkle.io import write_shell_vtu
    from skwrinkle.materials import Elastic
    from skwrinkle.shell import shell_model

    mesh = MeshTri.init_symmetric().refined(2)
    w0 = np.zeros((3, mesh.nvertices))
    w0[0] = np.random.default_rng(0).uniform(-1e-3, 1e-3, mesh.nvertices)
    shell = shell_model(mesh, Elastic(3500.0, 0.3, 0.01), w0=w0)
    x = np.random.default_rng(1).normal(0.0, 1e-3, shell.ndofs)
    vtu = meshio.read(write_shell_vtu(tmp_path / "shell.vtu", shell, x))
    data = vtu.point_data
    u, v = shell.dofs.in_plane_values(x)
    w = shell.total_deflection(x)[0]
    assert np.allclose(data["displacement"], np.column_stack([u, v, w]))
    assert np.allclose(data["w0"], w0[0]) and np.allclose(data["w"], w)
    for name, values in (("N", shell.nodal_membrane_forces(x)), ("M", shell.nodal_moments(x))):
        for i, component in enumerate(("xx", "yy", "xy")):
            assert np.allclose(data[f"{name}_{component}"], values[i])


def test_a_run_folder_holds_one_run_or_says_it_is_incomplete(tmp_path):
    from skwrinkle.io import INCOMPLETE, one_run

    folder = tmp_path / "out"
    folder.mkdir()
    for name in ("summary.json", "a.vtu", "mine.txt"):
        (folder / name).write_text("old")
    with one_run(folder, ("summary.json", "a.vtu", "b.png"), "test run"):
        assert "test run, started" in (folder / INCOMPLETE).read_text()
        assert sorted(p.name for p in (folder / "previous").iterdir()) == ["a.vtu", "summary.json"]
        (folder / "a.vtu").write_text("new")
    assert sorted(p.name for p in folder.iterdir()) == ["a.vtu", "mine.txt", "previous"]
    with pytest.raises(RuntimeError):
        with one_run(folder, ("summary.json", "a.vtu", "b.png"), "test run"):
            (folder / "b.png").write_text("new")
            raise RuntimeError("lost the solver")
    assert "The run failed: RuntimeError: lost the solver" in (folder / INCOMPLETE).read_text()
    assert sorted(p.name for p in (folder / "previous").iterdir()) == ["a.vtu"]   # the last run's
    assert (folder / "previous" / "a.vtu").read_text() == "new"
    assert sorted(p.name for p in folder.iterdir()) == [INCOMPLETE, "b.png", "mine.txt", "previous"]
    with one_run(folder, ("summary.json", "a.vtu", "b.png"), "test run"):
        assert sorted(p.name for p in (folder / "previous").iterdir()) == [INCOMPLETE, "b.png"]
    assert not (folder / INCOMPLETE).exists()
