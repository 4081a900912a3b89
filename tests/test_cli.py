"""The skwrinkle command: files written, summary keys, clear errors."""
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
