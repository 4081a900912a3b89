"""`skwrinkle run` and `skwrinkle sweep`: a case file reproduces its command to the last
digit, a sweep runs the product of its variations over the studies' executors and cache
(a second sweep reads every case back), and a lost case is solved again alone."""
import concurrent.futures as cf
import json
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

import meshio
import numpy as np
import pytest

import skwrinkle.cli as cli
from skwrinkle import __version__
from skwrinkle.casefile import read_case
from skwrinkle.cli import main
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.studies.sweep import key_results, run_sweep, sweep_of

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

#: `skwrinkle local` on the small wrinkling membrane, and the same inputs as a case file
SMALL_LOCAL = ["--density", "1", "--size", "50", "--quiet", "--solver", "scipy"]
SMALL_CASE = """
[problem]
builtin = "corner"
variant = "small_wrinkling"
[analysis]
stage = "local"
[local]
density = 1
size = 50.0
[solver]
linear = "scipy"
"""
SMALL_GLOBAL = """
[problem]
builtin = "corner"
variant = "small_wrinkling"
[analysis]
stage = "global"
[output]
vtu = false
"""


def numbers(summary):
    """A summary without what differs between equal runs (times, versions) and what
    only a case file's run records (the case file)."""
    if not isinstance(summary, dict):
        return summary
    return {k: numbers(v) for k, v in summary.items()
            if k not in ("wall_time_s", "provenance", "library", "case_file")}


def vtu_arrays(path):
    mesh = meshio.read(path)
    return {"points": mesh.points, **{f"point:{k}": v for k, v in mesh.point_data.items()},
            **{f"cell:{k}": v[0] for k, v in mesh.cell_data.items()}}


@pytest.fixture(scope="module")
def small_runs(tmp_path_factory):
    """The small local case run by `skwrinkle run` and by `skwrinkle local` (its problem
    the small wrinkling membrane, as the case's variant)."""
    folder = tmp_path_factory.mktemp("run")
    case = folder / "small.toml"
    case.write_text(SMALL_CASE)
    assert main(["run", str(case), "--out", str(folder / "run"), "--quiet"]) == 0
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(cli, "_problem",
                      lambda args, density=1: CornerMembrane.small_wrinkling(density=density))
        assert main(["local", "--out", str(folder / "local"), *SMALL_LOCAL]) == 0
    return folder


def test_run_reproduces_the_command_to_the_last_digit(small_runs):
    """Every number of the summary and every array of both VTU files equal, bit for bit."""
    run, local = small_runs / "run", small_runs / "local"
    ran = json.loads((run / "summary.json").read_text())
    commanded = json.loads((local / "summary.json").read_text())
    assert numbers(ran) == numbers(commanded)
    assert ran["local"]["max_wrinkle_height_um"] > 10 and ran["local"]["wrinkle_count_AA"] >= 1
    for name in ("global.vtu", "local_shell.vtu"):
        a, b = vtu_arrays(run / name), vtu_arrays(local / name)
        assert a.keys() == b.keys() and len(a) > 3
        for key in a:
            assert np.array_equal(a[key], b[key]), (name, key)
    assert sorted(p.name for p in run.iterdir()) == sorted(p.name for p in local.iterdir())
    recorded = ran["case_file"]
    assert recorded == {"path": str((small_runs / "small.toml").resolve()), "text": SMALL_CASE,
                        "stage": "local", "skwrinkle": __version__}
    assert ran["complete"] is True and not (run / "INCOMPLETE").exists()


def test_a_sweep_of_one_value_is_the_run(small_runs, tmp_path):
    """`sweep --vary local.lbc=LBC1` of the same case gives the run's numbers, its files
    in cases/<label>/ and the local stage's row in the table; a second sweep reads it
    from the cache."""
    out, cache = tmp_path / "sweep", tmp_path / "cache"
    argv = ["sweep", str(small_runs / "small.toml"), "--vary", "local.lbc=LBC1", "--out",
            str(out), "--cache", str(cache), "--quiet"]
    assert main(argv + ["--jobs", "1"]) == 0
    folder = out / "cases" / "01_local.lbc=LBC1"
    swept = json.loads((folder / "summary.json").read_text())
    ran = json.loads((small_runs / "run" / "summary.json").read_text())
    assert numbers(swept) == dict(numbers(ran), sweep_changes={"local.lbc": "LBC1"})
    assert "load factor" in (folder / "log.txt").read_text().lower()
    table = json.loads((out / "sweep.json").read_text())["cases"]
    assert table == [{"case": "01_local.lbc=LBC1", "local.lbc": "LBC1", "cached": False,
                      **key_results(ran, "local")}]
    assert table[0]["max height, interior [um]"] == ran["max_wrinkle_height_interior_um"]
    assert table[0]["wrinkles along AA'"] == ran["wrinkle_count_AA"]
    first = (folder / "local_shell.vtu").read_bytes()
    assert main(argv) == 0
    again = json.loads((out / "sweep.json").read_text())["cases"]
    assert again == [dict(table[0], cached=True)]
    assert (folder / "local_shell.vtu").read_bytes() == first
    assert (out / "previous" / "sweep.json").exists()


def test_a_global_sweep_over_two_processes_then_from_the_cache(tmp_path, capsys):
    """The product of two variations of a global case, solved by two worker processes,
    each case as its own `skwrinkle run` gives it; the same sweep again (one job) reads
    all four back from the cache and writes the same table."""
    case = tmp_path / "global.toml"
    case.write_text(SMALL_GLOBAL)
    out, cache = tmp_path / "sweep", tmp_path / "cache"
    argv = ["sweep", str(case), "--vary", "T2=30,36", "--vary", "thickness=0.02,0.03",
            "--out", str(out), "--cache", str(cache)]
    assert main(argv + ["--jobs", "2"]) == 0
    table = json.loads((out / "sweep.json").read_text())["cases"]
    assert [(r["T2"], r["thickness"], r["cached"]) for r in table] == [
        (30, 0.02, False), (30, 0.03, False), (36, 0.02, False), (36, 0.03, False)]
    assert all(r["wrinkled area [mm^2]"] > 0 for r in table)
    stresses = [r["max principal stress [MPa]"] for r in table]      # thicker: less; more load: more
    assert stresses[1] < stresses[0] < stresses[2] and stresses[3] < stresses[2]
    one = tmp_path / "one.toml"
    one.write_text(SMALL_GLOBAL.replace('"small_wrinkling"', '"small_wrinkling"\n'
                                        '[problem.parameters]\nT2 = 36\nthickness = 0.03'))
    assert main(["run", str(one), "--out", str(tmp_path / "one"), "--quiet"]) == 0
    alone = json.loads((tmp_path / "one" / "summary.json").read_text())
    swept = json.loads((out / "cases" / "04_T2=36_thickness=0.03" / "summary.json").read_text())
    assert numbers(swept) == dict(numbers(alone), sweep_changes={"T2": 36, "thickness": 0.03})
    assert table[3] == {"case": "04_T2=36_thickness=0.03", "T2": 36, "thickness": 0.03,
                        "cached": False, **key_results(alone, "global")}
    assert "| case | T2 | thickness | cached | wrinkled area [mm^2] |" in (
        out / "sweep.md").read_text()
    capsys.readouterr()
    assert main(argv + ["--jobs", "1"]) == 0
    assert json.loads((out / "sweep.json").read_text())["cases"] == [
        dict(row, cached=True) for row in table]
    assert capsys.readouterr().out.count(": cached; wrinkled area") == 4
    from skwrinkle.studies import cache_entries
    described = sorted(e.description for e in cache_entries(cache) if e.kind == "case")
    assert len(described) == 4 and all(d.startswith("sweep of ") for d in described)
    assert any("T2 = " in d and "thickness = " in d for d in described), described


class BreakingPool(cf.Executor):
    """A pool whose worker dies while it runs the case labelled ``dies``: its future
    raises BrokenProcessPool; the other cases run at once."""

    def __init__(self, dies):
        self.dies = dies

    def submit(self, fn, case, *args, **kwargs):
        future = cf.Future()
        if case.label == self.dies:
            future.set_exception(BrokenProcessPool("A child process terminated abruptly"))
        else:
            future.set_result(fn(case, *args, **kwargs))
        return future


def test_a_case_lost_to_a_dead_worker_is_solved_again_in_a_fresh_process(tmp_path):
    case = tmp_path / "hub.toml"
    case.write_text((EXAMPLES / "twisted_hub.toml").read_text().replace(
        "radial_divisions = 32", "radial_divisions = 8"))
    cases = sweep_of(read_case(case), {"torque": [0.1, 0.12]})
    messages = []
    results = run_sweep(cases, tmp_path / "out", tmp_path / "cache", BreakingPool(
        cases[1].label), messages.append)
    assert results.failures == {} and [r.cached for r in results] == [False, False]
    assert f"[2/2] {cases[1].label}: lost: its worker process died; it is solved again " \
           "alone" in messages
    assert (tmp_path / "out" / "cases" / cases[1].label / "summary.json").exists()
    assert [r.summary["sweep_changes"] for r in results] == [{"torque": 0.1}, {"torque": 0.12}]
    assert results[1].summary["wrinkled_area_mm2"] > 0


def test_the_user_mesh_example_runs_into_its_output_folder(tmp_path, monkeypatch):
    """`skwrinkle run examples/trapezoid.toml`: the case's [output] folder, relative to the
    current folder, holds the map, the VTU and the summary recording the case file."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(EXAMPLES / "trapezoid.toml"), "--quiet"]) == 0
    out = tmp_path / "trapezoid-out"
    assert sorted(p.name for p in out.iterdir()) == ["global.vtu", "summary.json",
                                                     "wrinkle_map.png"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case_file"]["text"] == (EXAMPLES / "trapezoid.toml").read_text()
    assert summary["wrinkled_area_mm2"] > 0 and summary["max_principal_stress_MPa"] > 0
    normal = np.array([60.0, 320.0]) / np.hypot(60.0, 320.0)     # the head C-D's outward normal
    applied = np.array([5.0, 0.0]) + 20.0 * normal                 # the peak's force, the cable's
    reaction = np.array([summary["reactions_N"]["foot_u"], summary["reactions_N"]["foot_v"]])
    assert np.allclose(reaction, -applied, rtol=0, atol=1e-6)


def test_a_sweep_on_a_dask_cluster(tmp_path):
    import distributed
    case = tmp_path / "hub.toml"
    case.write_text((EXAMPLES / "twisted_hub.toml").read_text().replace(
        "radial_divisions = 32", "radial_divisions = 8"))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        assert main(["sweep", str(case), "--vary", "torque=0.1", "--dask",
                     cluster.scheduler_address, "--out", str(tmp_path / "out"), "--cache",
                     str(tmp_path / "cache"), "--quiet"]) == 0
    row, = json.loads((tmp_path / "out" / "sweep.json").read_text())["cases"]
    assert row["torque"] == 0.1 and not row["cached"] and row["wrinkled area [mm^2]"] > 0


def test_a_failed_case_does_not_stop_the_sweep(tmp_path, capsys):
    """One case does not converge (one Newton iteration allowed): the other is solved,
    written and cached, the table gives the failure's reason in its row, and the command
    ends with status 1 naming the case."""
    case = tmp_path / "panel.toml"
    case.write_text((EXAMPLES / "trapezoid.toml").read_text().replace(
        'mesh = "trapezoid.msh"', f'mesh = "{(EXAMPLES / "trapezoid.msh").as_posix()}"'))
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as stop:
        main(["sweep", str(case), "--vary", "global.max_iter=1,30", "--out", str(out),
              "--cache", str(tmp_path / "cache"), "--quiet"])
    assert str(stop.value.code).startswith("skwrinkle sweep: error: 1 of 2 cases failed: "
                                           "01_global.max_iter=1: NonConvergenceError")
    failed, solved = json.loads((out / "sweep.json").read_text())["cases"]
    assert failed["failed"].startswith("NonConvergenceError") and "cached" in failed
    assert solved["wrinkled area [mm^2]"] > 0 and not (out / "cases" / failed["case"]).exists()
    assert (out / "cases" / solved["case"] / "summary.json").exists()
    assert "NonConvergenceError" in (out / "sweep.md").read_text()
