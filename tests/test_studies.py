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
    from skwrinkle.solvers import Stabilisation
    from skwrinkle.studies import stabilisation_for

    items = ["line_search=true", "2um:gradient_length=2", "2um:energy_extrapolation=linear"]
    assert stabilisation_for(items, 10.0) == Stabilisation(line_search=True)
    assert stabilisation_for(items, 2.0) == Stabilisation(
        line_search=True, gradient_length=2.0, energy_extrapolation="linear")
    assert stabilisation_for(["2um:line_search=true"], 10.0) is None
    one_mesh = ["2um:gradient_length=2", "10um/LM9:max_damping_increases=0"]
    assert stabilisation_for(one_mesh, 10.0, "LM9") == Stabilisation(max_damping_increases=0)
    assert stabilisation_for(one_mesh, 10.0, "LM8") is None
    assert stabilisation_for(one_mesh, 2.0, "LM9") == Stabilisation(gradient_length=2.0)
    for bad in ("5um:line_search=true", "10um/9:line_search=true"):
        with pytest.raises(ValueError, match="prefix must be 10um:, 2um: or one with a local mesh"):
            stabilisation_for([bad], 5.0)


def test_pairs_script_compares_a_larger_patch_along_its_own_line():
    """fig04_05 --region-size: the local case is keyed by its patch, the conventional one
    is not, and the conventional w is read along the local patch's AA' (exact for a w
    linear in x, y on its triangles)."""
    from skfem import MeshTri

    from skwrinkle.studies import pairs as figure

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


def test_cache_names_of_the_existing_caches_are_kept():
    """Regression pin of hashes (not of results): the file names the caches had before
    the studies package (figures/_cache, with and without --stabilisation, and
    figures/cache_fig04_05) are still the names looked up, so nothing cached re-solves.
    A new version number changes the case keys on purpose."""
    from pathlib import Path

    from skwrinkle import __version__
    from skwrinkle.solvers import Stabilisation
    from skwrinkle.studies import cache_file, pairs

    assert __version__ == "0.1.0"
    assert Case().key() == "55ab80ce0a617b5a"
    assert Case(CornerMembrane.thin(), LocalOptions(density=5)).key() == "c9d2494524c5ad89"
    assert cache_file(Case(), "c") == Path("c/case-55ab80ce0a617b5a.npz")
    assert cache_file(Case(stabilisation=Stabilisation(trust_region="always")), "c").name == \
        "case-55ab80ce0a617b5a-stabilisation-338fb09e.npz"
    reduced = Case(CornerMembrane(T2=3.0), LocalOptions(density=5, size=175.0),
                   stabilisation=Stabilisation(trust_region="always", gradient_length=2.0))
    assert cache_file(reduced, "c").name == "case-7319ba828be223ea-stabilisation-d35dafdc.npz"
    problem = pairs.paper_problem()
    given = Stabilisation(gradient_length=2.0, max_damping_increases=0)
    names = {(kind, stab): pairs.cache_path(Path("c"), pairs.case_settings(
        kind, 5, problem, stabilisation=stab)).name
        for kind in pairs.KINDS for stab in (None, given)}
    assert names == {("local", None): "local_d5_d7b3bf59e718.npz",
                     ("local", given): "local_d5_6465d4720867.npz",
                     ("conventional", None): "conventional_d5_2d9491864409.npz",
                     ("conventional", given): "conventional_d5_9fab865bde5c.npz"}
    assert pairs.cache_path(Path("c"), pairs.case_settings(
        "local", 5, problem, region_size=243.0)).name == "local_d5_d62e07173205.npz"


def test_cache_stores_a_document_beside_arrays(tmp_path):
    from skwrinkle.studies import Cache

    cache = Cache(tmp_path / "c", document="numbers")
    assert "x" not in cache and cache.names() == []
    cache.save("x", {"n": np.int64(3), "a": np.arange(2), "f": np.float32(0.5)},
               {"p": np.eye(2)})
    numbers, arrays = cache.load("x")
    assert numbers == {"n": 3, "a": [0, 1], "f": 0.5}
    np.testing.assert_array_equal(arrays["p"], np.eye(2))
    assert "x" in cache and cache.names() == ["x"]


def test_a_stabilisation_given_is_cached_apart_and_recorded(tmp_path):
    from skwrinkle.solvers import Stabilisation
    from skwrinkle.studies import InlineExecutor, cache_file

    plain = small_cases()[0]
    given = replace(plain, stabilisation=Stabilisation(line_search=True))
    messages = []
    first, second = run_study([plain, given], tmp_path, InlineExecutor(), messages.append)
    assert cache_file(given, tmp_path).name == f"case-{plain.key()}-stabilisation-" \
        f"{Stabilisation(line_search=True).key()}.npz"
    assert cache_file(plain, tmp_path).exists() and cache_file(given, tmp_path).exists()
    assert first.summary["local"]["stabilisation_given"] is None
    assert second.summary["local"]["stabilisation_given"] == {"line_search": True}
    assert second.summary["local"]["static_equilibrium"] is True
    assert second.summary["local"]["damping_fallback"] is None
    assert [m.split(": ", 1)[1].split(",")[0] for m in messages] == ["solving", "solved"] * 2
    again = run_study([plain, given, replace(plain, label="other", options=replace(
        plain.options, seed=7))], tmp_path, InlineExecutor(), None, cached_only=True)
    assert again[0].cached and again[1].cached and again[2] is None


def test_run_case_falls_back_to_a_given_damping_and_to_the_stabilised_state(tmp_path,
                                                                            monkeypatch):
    """The two fallbacks of run_case, the failures simulated around the real solve: a
    damping factor that cannot be chosen (solved again with FALLBACK_DAMPING scaled by
    the thickness), and a damping that cannot be released (the state kept, summarised
    as a solved one)."""
    import skwrinkle.globallocal as globallocal
    from skwrinkle.solvers import NonConvergenceError
    from skwrinkle.studies import FALLBACK_DAMPING, run_case

    solve_local = globallocal.solve_local
    given = []

    def damping_not_chosen(model, stabilisation=None, **options):
        given.append(stabilisation)
        if stabilisation is None:
            raise ValueError("cannot choose the damping factor from the first increment")
        return solve_local(model, stabilisation=stabilisation, **options)

    monkeypatch.setattr(globallocal, "solve_local", damping_not_chosen)
    case = small_cases()[0]
    with pytest.warns(RuntimeWarning, match="solving again with c"):
        result = run_case(case, tmp_path / "a")
    c = FALLBACK_DAMPING * SMALL.thickness / 0.01
    assert given[0] is None and given[1].damping_factor == pytest.approx(c)
    fallback = result.summary["local"]["damping_fallback"]
    assert fallback["damping_factor"] == pytest.approx(c)
    assert "cannot choose" in fallback["reason"]
    assert result.summary["local"]["static_equilibrium"] is True

    solved = {}

    def not_released(model, **options):
        solved["result"] = r = solve_local(model, **options)
        raise NonConvergenceError("plain Newton diverged", r.x, 1.0, r.path.table)

    monkeypatch.setattr(globallocal, "solve_local", not_released)
    with pytest.warns(RuntimeWarning, match="damping not released"):
        kept = run_case(case, tmp_path / "b")
    local, real = kept.summary["local"], solved["result"]
    np.testing.assert_array_equal(kept.w, real.w)
    np.testing.assert_array_equal(kept.w_line, real.w_line)
    assert local["static_equilibrium"] is False and local["stable"] is None
    assert local["stabilised"]["reason"] == "plain Newton diverged"
    assert local["newton"]["iterations"] == real.path.newton_iterations
    assert local["max_wrinkle_height_um"] == pytest.approx(np.abs(real.w).max() * 1e3)
    with pytest.raises(NonConvergenceError):
        run_case(case, tmp_path / "c", fallbacks=False)
