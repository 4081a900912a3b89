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
    with pytest.raises(ValueError, match="prefix must be 10um: or 2um:"):
        figure.stabilisation_for(argparse.Namespace(stabilisation=["5um:line_search=true"]), 5.0)
