"""The skwrinkle command: files written, summary keys, clear errors, figure scripts run."""
import json

import pytest

from skwrinkle.cli import figure_scripts, main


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

    import skwrinkle.cli as cli

    (tmp_path / "neighbour_helper.py").write_text("def write(path):\n    path.write_text('ok')\n")
    script = tmp_path / "fig99_test.py"
    script.write_text("import sys\nfrom pathlib import Path\nimport neighbour_helper\n"
                      "neighbour_helper.write(Path(__file__).with_suffix('.out'))\n"
                      "assert sys.argv[1:] == ['--quick']\n")
    monkeypatch.setattr(cli, "figure_scripts", lambda: {"fig99": [script]})
    path = list(sys.path)
    try:
        assert main(["reproduce", "fig99", "--quick"]) == 0
    finally:
        sys.modules.pop("neighbour_helper", None)
    assert (tmp_path / "fig99_test.out").read_text() == "ok"
    assert sys.path == path
