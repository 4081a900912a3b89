"""Studies: cases run on an executor, results cached on disk, a Dask executor unchanged."""
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

from skwrinkle.globallocal import LocalOptions
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.studies import (Case, boundary_condition_study, mesh_convergence, run_study,
                               thickness_study)

SMALL = CornerMembrane.small(thickness=0.05, T1=22.5, T2=30.0)
OPTIONS = LocalOptions(density=1, size=30.0)


def small_cases():
    return [Case(SMALL, replace(OPTIONS, lbc=lbc), label=lbc) for lbc in ("LBC1", "LBC3")]


def test_results_are_cached_and_read_back_identically(tmp_path):
    first = run_study(small_cases(), tmp_path, executor=ThreadPoolExecutor(2), progress=None)
    assert len(list(tmp_path.glob("case-*.npz"))) == 2 and not any(r.cached for r in first)
    again = run_study(small_cases(), tmp_path, progress=None)
    assert all(r.cached for r in again)
    for a, b in zip(first, again):
        assert np.array_equal(a.w_line, b.w_line) and np.array_equal(a.w, b.w)
        assert a.summary["local"]["counts"] == b.summary["local"]["counts"]
    assert first[0].summary["local_options"]["lbc"] == "LBC1"


def test_keys_change_with_every_result_parameter():
    a, b = small_cases()
    assert a.key() != b.key()
    assert a.key() == replace(a, label="other", solver="scipy").key()
    assert a.key() != replace(a, problem=replace(SMALL, T2=31.0)).key()


def test_dask_distributed_executor_works_unchanged(tmp_path):
    import distributed                        # in the test extra, so it always runs
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        results = run_study(small_cases()[:1], tmp_path, executor=client.get_executor(),
                            progress=None)
    local = run_study(small_cases()[:1], tmp_path / "local", executor=ThreadPoolExecutor(1),
                      progress=None)
    assert np.array_equal(results[0].w_line, local[0].w_line)


def test_paper_study_builders():
    conv = mesh_convergence()
    assert [c.options.density for c in conv] == [1, 2, 3, 4, 5, 6, 8, 10, 12]
    assert [c.label for c in conv][:2] == ["LM1", "LM2"]
    assert [c.options.lbc for c in boundary_condition_study()] == ["LBC1", "LBC2", "LBC3"]
    thin = thickness_study()[1].problem
    assert (thin.thickness, thin.T1, thin.T2) == pytest.approx((0.002, 4.5, 6.0))


def test_figure_scripts_take_stabilisation_options_per_thickness():
    import argparse
    import importlib.util
    from pathlib import Path

    from skwrinkle.solvers import Stabilisation

    path = Path(__file__).parents[1] / "figures" / "fig06_07_mesh_convergence.py"
    spec = importlib.util.spec_from_file_location("fig06_07", path)
    figure = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figure)
    args = argparse.Namespace(stabilisation=["line_search=true", "2um:gradient_length=2",
                                             "2um:energy_extrapolation=linear"])
    assert figure.stabilisation_for(args, 10.0) == Stabilisation(line_search=True)
    assert figure.stabilisation_for(args, 2.0) == Stabilisation(
        line_search=True, gradient_length=2.0, energy_extrapolation="linear")
    assert figure.stabilisation_for(argparse.Namespace(stabilisation=["2um:line_search=true"]),
                                    10.0) is None
    one_mesh = argparse.Namespace(stabilisation=["2um:gradient_length=2",
                                                 "10um/LM9:max_damping_increases=0"])
    assert figure.stabilisation_for(one_mesh, 10.0, "LM9") == Stabilisation(max_damping_increases=0)
    assert figure.stabilisation_for(one_mesh, 10.0, "LM8") is None
    assert figure.stabilisation_for(one_mesh, 2.0, "LM9") == Stabilisation(gradient_length=2.0)
    for bad in ("5um:line_search=true", "10um/9:line_search=true"):
        with pytest.raises(ValueError, match="prefix must be 10um:, 2um: or one with a local mesh"):
            figure.stabilisation_for(argparse.Namespace(stabilisation=[bad]), 5.0)


def test_pairs_script_compares_a_larger_patch_along_its_own_line():
    """fig04_05 --region-size: the local case is keyed by its patch, the conventional one
    is not, and the conventional w is read along the local patch's AA' (exact for a w
    linear in x, y on its triangles)."""
    import importlib.util
    from pathlib import Path

    from skfem import MeshTri

    path = Path(__file__).parents[1] / "figures" / "fig04_05_global_local_vs_conventional.py"
    spec = importlib.util.spec_from_file_location("fig04_05", path)
    figure = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figure)
    problem = CornerMembrane()
    local = figure.case_settings("local", 5, problem)
    assert figure.case_settings("local", 5, problem, region_size=243.0) != local
    assert figure.case_settings("local", 5, problem, region_size=None) == local
    with pytest.raises(ValueError, match="region_size is a setting of the local model only"):
        figure.case_settings("conventional", 5, problem, region_size=243.0)

    mesh = MeshTri.init_sqsymmetric().refined(3).scaled(500.0)
    w = 2.0 + 0.01 * mesh.p[0] - 0.003 * mesh.p[1]
    s = np.linspace(0.0, np.sqrt(2) * 200.0, 9)
    conventional = {"p": mesh.p, "t": mesh.t, "w": w, "s": s, "w_line": np.zeros(9),
                    "line": np.array([[326.0, 500.0], [500.0, 326.0]])}
    same = {"s": s, "line": conventional["line"].copy()}
    assert figure.conventional_along(same, conventional) is conventional
    larger = {"s": s, "line": np.array([[300.0, 500.0], [500.0, 300.0]])}
    along = figure.conventional_along(larger, conventional)
    x = 300.0 + 200.0 * s / s[-1]
    np.testing.assert_allclose(along["w_line"], 2.0 + 0.01 * x - 0.003 * (800.0 - x), rtol=1e-12)
    np.testing.assert_array_equal(along["line"], larger["line"])
    with pytest.raises(ValueError, match="different AA' lines"):
        figure.compare(({}, larger), ({}, conventional), problem)
