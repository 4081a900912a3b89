"""The skwrinkle command: files written, summary keys, clear errors, figure scripts run."""
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import meshio
import numpy as np
import pytest

import skwrinkle.cli as cli
import skwrinkle.preflight as preflight
import skwrinkle.reproduce as reproduce
from skwrinkle.cli import figure_scripts, main
from skwrinkle.problems.corner import CornerMembrane
from skwrinkle.solvers import read_checkpoint


def test_global_writes_map_vtu_and_summary(tmp_path, capsys):
    assert main(["global", "--out", str(tmp_path), "--quiet"]) == 0
    for name in ("wrinkle_map.png", "global.vtu", "summary.json"):
        assert (tmp_path / name).stat().st_size > 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert set(summary["wrinkled_area_mm2"]) == {"corner1", "corner2", "corner3", "corner4"}
    assert summary["counts"]["membrane_elements"] == 5180
    assert summary["parameters"]["T2"] == 30.0 and summary["max_abs_reaction_N"] < 1e-6
    assert {"build", "solve", "total"} <= set(summary["wall_time_s"])
    assert "wrote" in capsys.readouterr().out


def test_thin_variant_and_bad_input(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["global", "--thin", "--T2", "-1", "--out", str(tmp_path)])
    assert stop.value.code == 2
    assert "T2 = -1.0 is not allowed" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["local", "--lbc", "LBC9"])


@pytest.mark.parametrize("amplitude", ["0", "2"])
def test_conventional_imperfection_refused_before_the_output_folder(tmp_path, capsys, amplitude):
    (tmp_path / "summary.json").write_text("{}")
    with pytest.raises(SystemExit) as stop:
        main(["conventional", "--imperfection", amplitude, "--out", str(tmp_path)])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "imperfection = " in err and "is not allowed" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]


def test_reproduce_finds_the_figure_scripts(capsys):
    targets = figure_scripts()
    assert "fig1" in targets and "table1" in targets and targets["table1"] == targets["table2"]
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "fig99"])
    assert stop.value.code == 2 and "unknown figure" in capsys.readouterr().err


def test_reproduce_runs_a_script_that_imports_its_neighbours(tmp_path, monkeypatch):
    """A figure script imports the helpers beside it (figures/common.py) as it does
    when run as ``python figures/<script>.py``."""
    import sys

    import skwrinkle.reproduce as reproduce

    (tmp_path / "neighbour_helper.py").write_text("def write(path):\n    path.write_text('ok')\n")
    script = tmp_path / "fig99_test.py"
    script.write_text("import sys\nfrom pathlib import Path\nimport neighbour_helper\n"
                      "neighbour_helper.write(Path(__file__).with_suffix('.out'))\n"
                      "assert sys.argv[1:] == ['--quick', '--out', 'skwrinkle-out/reproduce']\n")
    monkeypatch.setattr(reproduce, "figure_scripts", lambda: {"fig99": [script]})
    path = list(sys.path)
    try:
        assert main(["reproduce", "fig99", "--quick"]) == 0
    finally:
        sys.modules.pop("neighbour_helper", None)
    assert (tmp_path / "fig99_test.out").read_text() == "ok"
    assert sys.path == path


# ------------------------------------------------------------ a folder per run, checks, signals

#: a 100 mm membrane that wrinkles and whose global, local and conventional runs take
#: seconds (CornerMembrane.small_wrinkling)
SMALL_LOCAL = ["--density", "1", "--size", "50", "--quiet", "--solver", "scipy"]


@pytest.fixture
def small(monkeypatch):
    """The command's problem is the small wrinkling membrane."""
    monkeypatch.setattr(cli, "_problem",
                        lambda args, density=1: CornerMembrane.small_wrinkling(density=density))


def git_head():
    root = Path(cli.__file__).resolve().parents[1]
    return subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip() or None


def numbers(summary):
    """A summary without what differs between equal runs (times, versions)."""
    if not isinstance(summary, dict):
        return summary
    return {k: numbers(v) for k, v in summary.items()
            if k not in ("wall_time_s", "provenance", "library")}


def test_conventional_writes_its_summary_and_a_vtu_for_paraview(tmp_path, small):
    out = tmp_path / "out"
    assert main(["conventional", "--out", str(out), "--quiet", "--solver", "scipy"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["density"] == 1
    assert summary["wall_time_s"]["total"] >= summary["wall_time_s"]["solve"] > 0
    assert summary["library"]["commit"] == git_head()
    assert sorted(p.name for p in out.iterdir()) == [
        "conventional_shell.vtu", "conventional_w_AA.png", "conventional_w_contour.png",
        "summary.json"]
    vtu = meshio.read(out / "conventional_shell.vtu")
    data = vtu.point_data
    assert data["displacement"].shape == (len(vtu.points), 3)
    assert np.array_equal(data["displacement"][:, 2], data["w"])
    assert np.array_equal(data["displacement"][:, :2], data["u"])
    assert np.abs(data["w0"]).max() > 0 and np.abs(data["w"]).max() > np.abs(data["w0"]).max()
    for name in ("N_xx", "N_yy", "N_xy", "M_xx", "M_yy", "M_xy"):
        assert data[name].shape == (len(vtu.points),) and np.abs(data[name]).max() > 0


def test_global_and_local_summaries_record_the_library_commit(tmp_path, small):
    for command, extra in (("global", ["--quiet"]), ("local", SMALL_LOCAL)):
        out = tmp_path / command
        assert main([command, "--out", str(out), *extra]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["library"]["commit"] == git_head() and summary["complete"] is True
        assert not (out / "INCOMPLETE").exists()


def test_an_interrupted_local_run_resumes_bit_identically_and_only_with_its_settings(
        tmp_path, small, monkeypatch, capsys):
    full = tmp_path / "full"
    assert main(["local", "--out", str(full), *SMALL_LOCAL]) == 0
    accepted = []

    def interrupt(row):                      # the 12th damped (local) increment
        accepted.append(row.accepted and row.damping > 0)
        if sum(accepted) >= 12:
            raise KeyboardInterrupt
    monkeypatch.setattr(cli, "_progress", lambda args: interrupt)
    out, target = tmp_path / "out", tmp_path / "out" / "run.npz"
    run = ["local", "--out", str(out), "--checkpoint", str(target), *SMALL_LOCAL]
    with pytest.raises(SystemExit) as stop:
        main(run)
    assert stop.value.code == 130
    assert capsys.readouterr().err.strip() == (
        f"skwrinkle local: interrupted by SIGINT; no temporary file is left; go on with "
        f"--checkpoint {target} --resume")
    assert "The run interrupted" in (out / "INCOMPLETE").read_text()
    assert read_checkpoint(target)[0]["stage"] == "loading"
    monkeypatch.setattr(cli, "_progress", lambda args: None)
    for other, named in ((["--lbc", "LBC3"], "local.lbc = 'LBC1'; this run has local.lbc = 'LBC3'"),
                         (["--seed", "5"], "local.seed = 0; this run has local.seed = 5")):
        capsys.readouterr()
        with pytest.raises(SystemExit) as stop:
            main(run + ["--resume"] + other)
        assert stop.value.code == 2 and named in capsys.readouterr().err
    assert main(run + ["--resume"]) == 0
    resumed = json.loads((out / "summary.json").read_text())
    assert numbers(resumed) == numbers(json.loads((full / "summary.json").read_text()))
    assert not (out / "INCOMPLETE").exists()


def test_the_seed_of_a_conventional_checkpoint_is_checked_on_resume(tmp_path, small, capsys):
    out, target = tmp_path / "out", tmp_path / "run.npz"
    run = ["conventional", "--out", str(out), "--checkpoint", str(target), "--quiet",
           "--solver", "scipy"]
    assert main(run) == 0
    first = json.loads((out / "summary.json").read_text())
    with pytest.raises(SystemExit) as stop:
        main(run + ["--resume", "--seed", "5"])
    assert stop.value.code == 2
    assert ("cannot resume from checkpoint" in capsys.readouterr().err
            and (out / "summary.json").exists())
    assert main(run + ["--resume"]) == 0
    assert numbers(json.loads((out / "summary.json").read_text())) == numbers(first)


def test_a_rerun_that_fails_after_its_global_stage_leaves_no_mixed_folder(
        tmp_path, small, monkeypatch, capsys):
    from skwrinkle import globallocal
    from skwrinkle.solvers import NonConvergenceError

    out = tmp_path / "out"
    assert main(["local", "--out", str(out), *SMALL_LOCAL]) == 0
    old = {name: (out / name).read_bytes() for name in ("summary.json", "local_shell.vtu")}

    def fail(*args, **kwargs):
        raise NonConvergenceError("load stepping stopped at load factor 0.5", None, 0.5, [])
    monkeypatch.setattr(globallocal, "solve_local", fail)
    with pytest.raises(SystemExit) as stop:
        main(["local", "--out", str(out), *SMALL_LOCAL, "--T1", "20"])
    assert stop.value.code == 1
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "skwrinkle local: error: the solve did not converge: load stepping stopped at load "
        "factor 0.5")
    assert sorted(p.name for p in out.iterdir()) == [
        "INCOMPLETE", "global.vtu", "local_boundaries.png", "previous", "wrinkle_map.png"]
    assert "failed: NonConvergenceError" in (out / "INCOMPLETE").read_text()
    for name, content in old.items():
        assert (out / "previous" / name).read_bytes() == content


def test_sigterm_leaves_no_temporary_file(tmp_path):
    """SIGTERM while a file is being written: the temporary file goes, as on SIGINT."""
    script = tmp_path / "writer.py"
    script.write_text(textwrap.dedent("""
        import sys, time
        import skwrinkle.cli as cli
        from skwrinkle import io

        def writing(problem, out, progress=None):
            with io.atomic_write(out / "global.vtu") as tmp:
                tmp.write_text("half")
                print("writing", flush=True)
                time.sleep(120)
        cli.run_global = writing
        sys.exit(cli.main(["global", "--out", sys.argv[1], "--quiet"]))
    """))
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(Path(cli.__file__).resolve().parents[1]))
    process = subprocess.Popen([sys.executable, str(script), str(out)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert process.stdout.readline().strip() == "writing"
        assert any(p.name.startswith(".global.vtu.") for p in out.iterdir())
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 128 + signal.SIGTERM
    assert err.strip() == "skwrinkle global: interrupted by SIGTERM; no temporary file is left"
    assert sorted(p.name for p in out.iterdir()) == ["INCOMPLETE"]
    assert "interrupted" in (out / "INCOMPLETE").read_text()


def test_reproduce_writes_into_a_folder_of_its_own_unless_told(tmp_path, monkeypatch):
    script = tmp_path / "scripts" / "fig99_args.py"
    script.parent.mkdir()
    script.write_text("import json, sys\nfrom pathlib import Path\n"
                      "Path(__file__).with_suffix('.json').write_text(json.dumps(sys.argv[1:]))\n")
    monkeypatch.setattr(reproduce, "figure_scripts", lambda: {"fig99": [script]})
    monkeypatch.chdir(tmp_path)
    for options, expected in (([], ["--out", "skwrinkle-out/reproduce"]),
                              (["--out", "mine"], ["--out", "mine"]),
                              (["--in-place"], []),
                              (["--out", "figures"], ["--out", "figures"])):
        assert main(["reproduce", "fig99", "--quick", *options]) == 0
        assert json.loads(script.with_suffix(".json").read_text()) == ["--quick", *expected]


def test_reproduce_quick_leaves_the_committed_figures_alone(tmp_path, monkeypatch):
    committed = Path(cli.__file__).resolve().parents[1] / "figures"
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in committed.iterdir()
              if p.is_file()}
    monkeypatch.chdir(tmp_path)
    assert main(["reproduce", "table1", "--quick"]) == 0
    written = tmp_path / "skwrinkle-out" / "reproduce"
    assert sorted(p.name for p in written.iterdir()) == ["table01_02_mesh_counts.json",
                                                         "table01_02_mesh_counts.md"]
    after = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in committed.iterdir()
             if p.is_file()}
    assert after == before


def test_a_negative_number_reaches_its_option():
    assert cli.negative_values_joined(["local", "--imperfection", "-1e-4", "--T1", "-2",
                                       "--quiet", "--size", "5"]) == [
        "local", "--imperfection=-1e-4", "--T1=-2", "--quiet", "--size", "5"]


def test_the_size_check_lets_the_papers_meshes_through_and_its_suggestion_fits(monkeypatch):
    import re

    from skwrinkle.globallocal import LocalOptions

    monkeypatch.setattr(preflight, "physical_memory", lambda: 16 * 2**30)
    paper = CornerMembrane()
    fraction = cli.local_area_fraction(paper, LocalOptions())
    for kind, density, area in (("global", 5, 1.0), ("local", 12, fraction),
                                ("conventional", 12, 1.0)):
        assert cli.check_size(paper, kind, density, area)["unknowns"] > 0
        with pytest.raises(ValueError, match=r"choose --density \d+ or less") as refused:
            cli.check_size(paper, kind, 1000, area)
        largest = int(re.search(r"choose --density (\d+)", str(refused.value)).group(1))
        assert largest >= density
        cli.check_size(paper, kind, largest, area)
        with pytest.raises(ValueError):
            cli.check_size(paper, kind, largest + 1, area)
        assert cli.check_size(paper, kind, 1000, area, force=True)["unknowns"] > 1e9


def test_cache_lists_current_and_stale_entries_and_clears_the_stale(tmp_path, capsys):
    from skwrinkle.studies import Cache, cache_name, code_hash
    from skwrinkle.studies.cases import Case

    case = Case(CornerMembrane.small())
    cache = Cache(tmp_path)
    summary = {"parameters": case.problem.as_dict(), "max_wrinkle_height_um": 1.0}
    cache.save(cache_name(case), summary, {})
    stale = cache_name(case).replace(code_hash(), "0" * len(code_hash()))
    cache.save(stale, summary, {})
    assert main(["cache", "list", "--cache", str(tmp_path)]) == 0
    listing = capsys.readouterr().out
    assert f"{cache_name(case)}  case" in listing and "current" in listing
    assert f"{stale}  case" in listing and "2 entries" in listing and "1 current" in listing
    assert main(["cache", "clear", "--cache", str(tmp_path)]) == 0
    assert "removed 1 files" in capsys.readouterr().out
    assert sorted(p.stem for p in tmp_path.glob("*.npz")) == [cache_name(case)]
    assert main(["cache", "clear", "--all", "--cache", str(tmp_path)]) == 0
    assert not list(tmp_path.glob("*.npz"))
    with pytest.raises(SystemExit) as exit_:
        main(["cache", "list", "--cache", str(tmp_path / "nowhere")])
    assert exit_.value.code == 2 and "error" in capsys.readouterr().err
