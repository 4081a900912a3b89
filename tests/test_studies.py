"""Studies: cases run on an executor, results cached on disk, a Dask executor unchanged."""
import concurrent.futures as cf
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from skwrinkle.globallocal import LocalOptions
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.studies import (Case, InlineExecutor, boundary_condition_study, mesh_convergence,
                               run_study, thickness_study)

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
    from skwrinkle.studies import cache_entries, code_hash
    entries = cache_entries(tmp_path)
    assert [(e.kind, e.current) for e in entries] == [("case", True)] * 2
    assert {e.heights_um["region"] for e in entries} == {r.max_height_um for r in first}
    assert all(r.summary["code_hash"] == code_hash() for r in first)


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


def test_cache_names_are_the_settings_keys_and_the_code_hash():
    """Regression pin of hashes (not of results): the part of each name made from the
    settings is the name the caches had before the code hash joined it (figures/_cache,
    with and without --stabilisation, and figures/cache_fig04_05); the code hash is a
    part of its own (issue 21: results of other code are not read back), so a listing
    tells stale entries from current ones. A new version number changes the case keys on
    purpose."""
    from pathlib import Path

    from skwrinkle import __version__
    from skwrinkle.solvers import Stabilisation
    from skwrinkle.studies import cache_file, code_hash, pairs

    code = f"-code-{code_hash()}"

    assert __version__ == "0.2.0"
    assert Case().key() == "1e1f0730ce69825d"
    assert Case(CornerMembrane.thin(), LocalOptions(density=5)).key() == "df03de752d8c038f"
    assert cache_file(Case(), "c") == Path(f"c/case-1e1f0730ce69825d{code}.npz")
    assert cache_file(Case(stabilisation=Stabilisation(trust_region="always")), "c").name == \
        f"case-1e1f0730ce69825d-stabilisation-338fb09e{code}.npz"
    reduced = Case(CornerMembrane(T2=3.0), LocalOptions(density=5, size=175.0),
                   stabilisation=Stabilisation(trust_region="always", gradient_length=2.0))
    assert cache_file(reduced, "c").name == \
        f"case-662be465c1e6690e-stabilisation-d35dafdc{code}.npz"
    problem = pairs.paper_problem()
    given = Stabilisation(gradient_length=2.0, max_damping_increases=0)
    names = {(kind, stab): pairs.cache_path(Path("c"), pairs.case_settings(
        kind, 5, problem, stabilisation=stab)).name
        for kind in pairs.KINDS for stab in (None, given)}
    assert names == {("local", None): f"local_d5_d7b3bf59e718{code}.npz",
                     ("local", given): f"local_d5_6465d4720867{code}.npz",
                     ("conventional", None): f"conventional_d5_2d9491864409{code}.npz",
                     ("conventional", given): f"conventional_d5_9fab865bde5c{code}.npz"}
    assert pairs.cache_path(Path("c"), pairs.case_settings(
        "local", 5, problem, region_size=243.0)).name == f"local_d5_d62e07173205{code}.npz"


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
    from skwrinkle.studies import InlineExecutor, cache_file, code_hash

    plain = small_cases()[0]
    given = replace(plain, stabilisation=Stabilisation(line_search=True))
    messages = []
    first, second = run_study([plain, given], tmp_path, InlineExecutor(), messages.append)
    assert cache_file(given, tmp_path).name == f"case-{plain.key()}-stabilisation-" \
        f"{Stabilisation(line_search=True).key()}-code-{code_hash()}.npz"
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


# ------------------------------------------------------------------ the code in the cache key

def package_copy(tmp_path):
    """A copy of the package's source files to change (no __pycache__)."""
    import shutil

    import skwrinkle

    root = tmp_path / "skwrinkle"
    shutil.copytree(Path(skwrinkle.__file__).parent, root,
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return root


def test_code_hash_follows_the_numerics_not_the_command_line_or_plots(tmp_path):
    """The source hash changes with any file that computes results (its contents, its
    relative path, a file added) and not with cli.py, plotting.py or the cache's own
    naming and listing code; the same files give the same hash."""
    from skwrinkle.studies.cache import NOT_NUMERICS, numerics_files, source_hash

    root = package_copy(tmp_path)
    files = numerics_files(root)
    assert "solvers/newton.py" in files and "studies/run.py" in files
    assert not set(NOT_NUMERICS) & set(files) and files == sorted(files)
    before = source_hash(root)
    assert source_hash(package_copy(tmp_path / "again")) == before
    for name in NOT_NUMERICS:
        (root / name).write_text((root / name).read_text() + "\n# a change of reporting\n")
    assert source_hash(root) == before
    newton = root / "solvers" / "newton.py"
    newton.write_text(newton.read_text().replace("\n", "\n ", 1).replace("\n ", "\n", 1)
                      + "TOLERANCE_CHANGED = 1\n")
    changed = source_hash(root)
    assert changed != before
    newton.rename(root / "solvers" / "newton2.py")
    assert source_hash(root) not in (before, changed)
    (root / "solvers" / "newton2.py").rename(newton)
    assert source_hash(root) == changed
    (root / "shell" / "extra.py").write_text("")
    assert source_hash(root) != changed


def test_cache_names_and_read_back_follow_the_code_hash(tmp_path, monkeypatch):
    """Both caches (cases and pairs) name their files with the code hash: a result saved
    by other code is not read back, and the same code reads it back."""
    import skwrinkle.studies.cache as cache_module
    from skwrinkle.studies import Cache, cache_file, cache_name, load_cached, pairs

    case = small_cases()[0]
    settings = pairs.case_settings("local", 1, SMALL)
    arrays = {"s": np.zeros(2), "w_line": np.zeros(2), "points": np.zeros((2, 3)),
              "triangles": np.zeros((3, 1), dtype=int), "w": np.zeros(3)}
    monkeypatch.setattr(cache_module, "code_hash", lambda: "0123456789ab")
    old = cache_name(case)
    assert old == f"case-{case.key()}-code-0123456789ab"
    assert pairs.case_name(settings).endswith("-code-0123456789ab")
    Cache(tmp_path).save(old, {"max_wrinkle_height_um": 1.0}, arrays)
    pairs.pair_cache(tmp_path).save(pairs.case_name(settings), {"n": 1}, {})
    assert load_cached(case, tmp_path).max_height_um == 1.0
    monkeypatch.setattr(cache_module, "code_hash", lambda: "ba9876543210")
    assert cache_name(case) != old and not cache_file(case, tmp_path).exists()
    assert load_cached(case, tmp_path) is None
    assert pairs.case_name(settings) not in pairs.pair_cache(tmp_path)


def test_code_hash_is_the_same_in_every_process():
    import subprocess
    import sys

    from skwrinkle.studies import cache_name, code_hash

    code = ("from skwrinkle.studies import Case, cache_name, code_hash; "
            "print(code_hash(), cache_name(Case()))")
    other = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout.split()
    assert other == [code_hash(), cache_name(Case())]
    assert len(code_hash()) == 12 and int(code_hash(), 16) >= 0


def test_cache_entries_and_clear_cache(tmp_path):
    """The listing tells current entries from stale ones (other code, a name without the
    code hash, unreadable), describes each result; clearing removes the stale ones (or
    all), never a file that is not a cache entry."""
    from skwrinkle.studies import Cache, cache_entries, cache_name, clear_cache, code_hash, pairs

    case = small_cases()[0]
    summary = {"parameters": SMALL.as_dict(), "local_options": {"density": 1, "lbc": "LBC1"},
               "max_wrinkle_height_um": 2.5, "local": {"max_wrinkle_height_AA_um": 1.5}}
    settings = pairs.case_settings("conventional", 2, SMALL)
    numbers = {"settings": settings, "aa_metrics": {"max_height_um": 0.75}}
    cases, pair = Cache(tmp_path), pairs.pair_cache(tmp_path)
    current = cache_name(case)
    cases.save(current, summary, {})
    cases.save(f"case-{case.key()}", summary, {})                    # named before the code hash
    pair.save(pairs.case_name(settings), numbers, {})
    pair.save(pairs.case_name(settings).replace(code_hash(), "000000000000"), numbers, {})
    checkpoint = pairs.checkpoint_path(pairs.cache_path(tmp_path, settings))
    checkpoint.write_bytes(b"a checkpoint")
    garbled = current.replace(case.key()[:4], "ffff")
    (tmp_path / f"{garbled}.npz").write_bytes(b"truncated")
    older = current.replace(case.key()[:4], "eeee")              # a document of another layout
    cases.save(older, {"n": 1}, {})
    for other in ("notes.npz", "case-x.npz", "summary.json"):
        (tmp_path / other).write_text("not a cache entry")

    entries = {e.name: e for e in cache_entries(tmp_path)}
    assert list(entries) == sorted(entries) and len(entries) == 7
    assert {n: (e.kind, e.current) for n, e in entries.items()} == {
        current: ("case", True), f"case-{case.key()}": ("case", False),
        garbled: ("case", False), older: ("case", True),
        pairs.case_name(settings): ("conventional", True),
        pairs.case_name(settings).replace(code_hash(), "000000000000"): ("conventional", False),
        checkpoint.name[:-4]: ("checkpoint", True)}
    mine = entries[current]
    assert mine.code == code_hash() and entries[f"case-{case.key()}"].code is None
    assert mine.description == "t = 50 µm, T1 = 22.5 N, T2 = 30 N, density 1, LBC1"
    assert mine.heights_um == {"region": 2.5, "AA": 1.5}
    assert mine.size == mine.path.stat().st_size and mine.modified == mine.path.stat().st_mtime
    assert entries[pairs.case_name(settings)].heights_um == {"AA": 0.75}
    assert entries[older].description is None and entries[older].error is None
    assert entries[garbled].error.endswith("is not an .npz archive (truncated, or another "
                                           "kind of file)") and entries[garbled].heights_um is None

    assert clear_cache(tmp_path) == 3
    assert sorted(e.name for e in cache_entries(tmp_path)) == sorted(
        n for n, e in entries.items() if e.current)
    assert clear_cache(tmp_path, stale_only=False) == 4
    assert cache_entries(tmp_path) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case-x.npz", "notes.npz",
                                                          "summary.json"]


def test_an_unreadable_cache_file_is_reported_and_solved_again(tmp_path):
    from skwrinkle.studies import cache_file, load_cached

    case = small_cases()[0]
    cache_file(case, tmp_path).write_bytes(b"truncated by a full disk")
    with pytest.warns(RuntimeWarning, match="cannot be read .*solving its case again"):
        assert load_cached(case, tmp_path) is None


# ------------------------------------------------------------------ failures in a study

def quick_result(case):
    """A CaseResult as run_case gives one, without solving."""
    from skwrinkle.studies import CaseResult

    summary = {"local": {"counts": {"dofs": 10}, "newton": {"iterations": 3},
                         "wall_time_s": 0.0}, "max_wrinkle_height_um": 1.0}
    return CaseResult(case, summary, *(np.zeros(1),) * 5)


def labelled_cases(*labels):
    return [replace(small_cases()[0], label=label, options=replace(OPTIONS, seed=i))
            for i, label in enumerate(labels)]


class BreakingPool(cf.Executor):
    """A process pool whose worker dies while it runs the cases labelled ``dies``: their
    futures (and those of the cases running beside them, ``beside``) raise
    BrokenProcessPool; the other cases run at once. ``broken_at_submit``: each later
    submission raises it, as a broken pool's does."""

    def __init__(self, dies=(), beside=(), broken_at_submit=False):
        self.dies, self.beside, self.broken_at_submit = set(dies), set(beside), broken_at_submit
        self.broken = False

    def submit(self, fn, case, *args, **kwargs):
        if self.broken and self.broken_at_submit:
            raise BrokenProcessPool("A child process terminated abruptly")
        future = cf.Future()
        if case.label in self.dies | self.beside:
            self.broken = True
            future.set_exception(BrokenProcessPool("A child process terminated abruptly"))
        else:
            future.set_result(fn(case, *args, **kwargs))
        return future


def test_a_failing_case_does_not_stop_the_study_and_every_result_is_kept(tmp_path, monkeypatch):
    """The first case raises: the second is solved and cached all the same, and the
    StudyError at the end names the failed case and holds the other's result; with
    skip_failed the results are returned, the failure beside them."""
    import skwrinkle.studies.run as run
    from skwrinkle.studies import StudyError, cache_file

    real = run.run_case

    def first_fails(case, *args, **kwargs):
        if case.label == "bad":
            raise ValueError("a simulated failure")
        return real(case, *args, **kwargs)

    monkeypatch.setattr(run, "run_case", first_fails)
    bad, good = labelled_cases("bad", "good")
    messages = []
    with pytest.raises(StudyError, match=r"1 of 2 cases failed: bad: ValueError: a simulated "
                                         r"failure$") as caught:
        run_study([bad, good], tmp_path, ThreadPoolExecutor(2), messages.append)
    results = caught.value.results
    assert results[0] is None and results[1].case == good and not results[1].cached
    assert cache_file(good, tmp_path).exists() and not cache_file(bad, tmp_path).exists()
    assert list(caught.value.failures) == [0] and not caught.value.failures[0].lost
    assert isinstance(caught.value.__cause__, ValueError)
    assert "[1/2] bad: FAILED: ValueError: a simulated failure" in messages
    again = run_study([bad, good], tmp_path, InlineExecutor(), None, skip_failed=True)
    assert again[0] is None and again[1].cached
    assert again.failures[0].message == "ValueError: a simulated failure"


def test_cases_lost_to_a_dead_worker_are_solved_again_alone(tmp_path, monkeypatch):
    """A worker dies: its case and the one running beside it are lost; each is solved
    again in a fresh pool of its own. The one that kills its worker again is reported
    lost, the other solved; the cases finished before are kept."""
    import skwrinkle.studies.run as run
    from skwrinkle.studies import StudyError

    monkeypatch.setattr(run, "run_case", lambda case, *a, **k: quick_result(case))
    fresh = []

    def fresh_pool():
        fresh.append(BreakingPool(dies={"killer"}))
        return fresh[-1]

    monkeypatch.setattr(run, "fresh_process_pool", fresh_pool)
    cases = labelled_cases("done", "killer", "beside", "later")
    messages = []
    with pytest.raises(StudyError, match=r"1 of 4 cases failed: killer: lost: its worker "
                                         r"process died, twice") as caught:
        run_study(cases, tmp_path, BreakingPool({"killer"}, {"beside"}, True), messages.append)
    results, failures = caught.value.results, caught.value.failures
    assert [r is not None for r in results] == [True, False, True, True]
    assert list(failures) == [1] and failures[1].lost
    assert isinstance(failures[1].exception, BrokenProcessPool)
    assert len(fresh) == 3                                     # killer, beside, later
    assert "[2/4] killer: lost: its worker process died; it is solved again alone" in messages
    assert messages[-1].startswith("[4/4] later: solved")

    monkeypatch.setattr(run, "fresh_process_pool", InlineExecutor)
    recovered = run_study(cases, tmp_path / "b", BreakingPool({"killer"}, {"beside"}), None)
    assert all(r is not None for r in recovered) and recovered.failures == {}


def test_a_lost_case_is_solved_again_in_a_real_fresh_process(tmp_path):
    """The retry of a lost case really runs run_case in a new worker process and caches
    its result."""
    from skwrinkle.studies import cache_file

    case = small_cases()[0]
    results = run_study([case], tmp_path, BreakingPool(dies={case.label}), progress=None)
    assert results[0] is not None and not results[0].cached
    assert cache_file(case, tmp_path).exists() and results.failures == {}
