"""``skwrinkle local --coupling``: the two-way analyses from the command line on the small
wrinkling membrane, their summary, progress lines and the resume of an iteration."""
import json

import pytest

import skwrinkle.cli as cli
from skwrinkle.cli import main
from skwrinkle.problems.corner import CornerMembrane

SMALL_LOCAL = ["--density", "1", "--size", "50", "--solver", "scipy"]


@pytest.fixture
def small(monkeypatch):
    monkeypatch.setattr(cli, "_problem",
                        lambda args, density=1: CornerMembrane.small_wrinkling(density=density))


def test_local_with_each_two_way_coupling_writes_its_summary(tmp_path, small, capsys):
    heights = {}
    for coupling in ("mixed", "iterative"):
        out = tmp_path / coupling
        assert main(["local", "--out", str(out), "--coupling", coupling, *SMALL_LOCAL]) == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["local_options"]["coupling"] == coupling
        assert summary["coupling"]["kind"] == coupling and summary["coupling"]["gamma_shift_um"] > 1
        heights[coupling] = summary["max_wrinkle_height_um"]
        printed = capsys.readouterr().out
        assert f"{coupling} two-way coupling: Gamma moved" in printed
    assert "coupling iteration   2: mismatch" in printed
    assert summary["coupling"]["iterations"] == len(summary["coupling"]["mismatch_history"]) > 2
    assert heights["iterative"] == pytest.approx(heights["mixed"], rel=1e-2)   # LM1: see test_coupling


def test_an_iteration_resumes_from_its_checkpoint(tmp_path, small, monkeypatch):
    """Stopped in coupling iteration 3, ``--resume`` ends where an uninterrupted run does."""
    full = tmp_path / "full"
    run = ["local", "--coupling", "iterative", "--quiet", *SMALL_LOCAL]
    assert main(run + ["--out", str(full)]) == 0
    from skwrinkle.globallocal import coupling

    def stop(step):
        if step.iteration == 3:
            raise KeyboardInterrupt
    monkeypatch.setattr(coupling, "print_coupling_progress", stop)
    monkeypatch.setattr(cli, "_progress", lambda args: lambda row: None)
    out, target = tmp_path / "out", tmp_path / "run.npz"
    with pytest.raises(SystemExit):
        main(run + ["--out", str(out), "--checkpoint", str(target)])
    assert (tmp_path / "run.npz.coupling.npz").exists()
    monkeypatch.undo()
    monkeypatch.setattr(cli, "_problem",
                        lambda args, density=1: CornerMembrane.small_wrinkling(density=density))
    assert main(run + ["--out", str(out), "--checkpoint", str(target), "--resume"]) == 0
    first, again = (json.loads((p / "summary.json").read_text()) for p in (full, out))
    assert again["coupling"]["mismatch_history"] == first["coupling"]["mismatch_history"]
    assert again["max_wrinkle_height_um"] == first["max_wrinkle_height_um"]


def test_a_coupling_study_runs_and_caches_its_cases(tmp_path):
    """coupling_study: one case per coupling; the one-way key is the key it had before
    the field existed, the two-way summaries carry the iteration."""

    from skwrinkle.globallocal import LocalOptions
    from skwrinkle.studies import run_case
    from skwrinkle.studies.cases import coupling_study

    problem = CornerMembrane.small_wrinkling()
    cases = coupling_study(problem, 1, LocalOptions(size=50.0))
    assert [c.options.coupling for c in cases] == ["one-way", "mixed", "iterative"]
    assert len({c.key() for c in cases}) == 3
    result = run_case(cases[2], tmp_path)
    assert result.summary["coupling"]["kind"] == "iterative"
    assert result.summary["coupling"]["iterations"] > 2
    again = run_case(cases[2], tmp_path)
    assert again.cached and again.summary["coupling"] == result.summary["coupling"]
