"""The package ships like one (issue 20, item 4): one version, a licence in the wheel,
``python -m skwrinkle``, the entry points at the top level, help for every option."""
import argparse
import importlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import skwrinkle

ROOT = Path(__file__).resolve().parents[1]


def pyproject() -> dict:
    tomllib = pytest.importorskip("tomllib")
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def run_python(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=env,
                          cwd=ROOT, timeout=120)


def test_the_version_is_one_value():
    config = pyproject()
    assert "version" not in config["project"] and "version" in config["project"]["dynamic"]
    assert config["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "skwrinkle.__version__"}
    latest = re.search(r"^## \[(\d+\.\d+\.\d+)\] - \d{4}-\d\d-\d\d$",
                       (ROOT / "CHANGELOG.md").read_text(), re.MULTILINE)
    assert latest and latest.group(1) == skwrinkle.__version__
    citation = (ROOT / "CITATION.cff").read_text()
    assert re.search(r"^version: (.+)$", citation, re.MULTILINE).group(1) == skwrinkle.__version__


def test_python_m_skwrinkle_runs_the_command():
    done = run_python("-m", "skwrinkle", "--version")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"skwrinkle {skwrinkle.__version__}"
    usage = run_python("-m", "skwrinkle", "reproduce", "--help").stdout
    assert usage.startswith("usage: skwrinkle reproduce")


def test_import_skwrinkle_stays_cheap_and_the_entry_points_resolve():
    done = run_python("-c", "import sys, skwrinkle; "
                            "print(sorted(m for m in sys.modules if m.startswith(('skwrinkle', "
                            "'numpy', 'scipy', 'skfem'))))")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "['skwrinkle']"
    for name, module in skwrinkle.ENTRY_POINTS.items():
        assert getattr(skwrinkle, name) is getattr(importlib.import_module(module), name)
        assert name in skwrinkle.__all__ and name in dir(skwrinkle)
    for name in ("solve_global", "CornerMembrane", "local_model", "solve_local", "LocalOptions",
                 "conventional_model", "run_study", "load_stepping"):
        assert name in skwrinkle.ENTRY_POINTS
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        skwrinkle.no_such_name


#: public modules without ``__all__`` yet (plotting.py belongs to the tutorials' change)
WITHOUT_ALL = {"skwrinkle.plotting"}


def public_modules():
    package = ROOT / "skwrinkle"
    files = sorted(package.glob("*.py")) + sorted(package.glob("*/__init__.py"))
    names = [".".join(f.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
             for f in files]
    return [n for n in names if not n.rsplit(".", 1)[-1].startswith("_") or n == "skwrinkle"]


@pytest.mark.parametrize("name", public_modules())
def test_public_modules_declare_their_names(name):
    module = importlib.import_module(name)
    if name in WITHOUT_ALL:
        assert not hasattr(module, "__all__"), f"{name} has __all__: drop it from WITHOUT_ALL"
        return
    assert hasattr(module, "__all__"), f"{name} has no __all__"
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing, f"{name}.__all__ names {missing}, which it lacks"


def parsers(parser):
    """The parser and every subcommand's parser, by name."""
    yield parser.prog, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from parsers(sub)


def test_every_option_has_help_and_shows_its_default():
    from skwrinkle.cli import HelpFormatter, _parser

    seen = 0
    for prog, parser in parsers(_parser()):
        assert parser.formatter_class is HelpFormatter, prog
        formatter = parser._get_formatter()
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._VersionAction)):
                continue
            seen += 1
            where = f"{prog} {'/'.join(action.option_strings) or action.dest}"
            assert action.help and action.help != argparse.SUPPRESS, f"{where}: no help"
            if action.option_strings and action.nargs != 0:
                assert "default" in formatter._get_help_string(action), \
                    f"{where}: its default is not shown"
    assert seen > 30


def test_reproduce_warns_how_long_a_figure_takes(tmp_path, monkeypatch, capsys):
    from skwrinkle import cli, reproduce

    script = tmp_path / "figures" / "fig04_test.py"
    script.parent.mkdir()
    script.write_text("print('drawn')\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(reproduce, "figure_scripts", lambda: {"fig4": [script]})
    cli.run_reproduce(["fig4"], quick=True, out=tmp_path / "out")
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == ("== fig4 takes about 10 min on a 2-core laptop (about 3 h without "
                        "--quick; less with cached solves)")
    assert lines[-1] == "drawn"
    assert cli.time_warning("fig99", False) == "fig99: no run-time estimate"


def test_the_licence_is_in_the_repository_and_configured_for_the_wheel():
    """Checked statically; the next test builds the wheel."""
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("BSD 3-Clause License")
    assert "Copyright (c) 2026 the skwrinkle developers" in text
    config = pyproject()
    assert config["project"]["license"] == "BSD-3-Clause"
    assert config["project"]["license-files"] == ["LICENSE"]
    assert "setuptools>=77" in config["build-system"]["requires"]     # license-files
    assert config["tool"]["setuptools"]["package-data"]["skwrinkle"] == ["py.typed"]
    assert (ROOT / "skwrinkle" / "py.typed").is_file()


@pytest.mark.slow
def test_the_wheel_holds_the_licence_and_py_typed(tmp_path):
    """``pip wheel`` of a copy, with build isolation (the build tools from PyPI)."""
    import zipfile

    source = tmp_path / "source"         # a copy: the build leaves build/ and egg-info
    shutil.copytree(ROOT / "skwrinkle", source / "skwrinkle",
                    ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, source / name)
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps",
                           "-w", str(tmp_path / "wheel")],    # isolated: fetches its setuptools
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    (wheel,) = (tmp_path / "wheel").glob("skwrinkle-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert f"skwrinkle-{skwrinkle.__version__}.dist-info/licenses/LICENSE" in names
    assert "skwrinkle/py.typed" in names and "skwrinkle/__main__.py" in names
