"""The documentation site builds with every cross-reference resolved (sphinx-build -W,
nitpicky), with notebook execution off (the full build executes the tutorials; README,
"Documentation"): a page per tutorial and assignment, the figures, the verification table
computed at build time, the CLI and API references."""
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import skwrinkle

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"
TUTORIALS = sorted((ROOT / "tutorials").glob("[0-9]*.py"))
ASSIGNMENTS = sorted((ROOT / "tutorials" / "assignments").glob("a[0-9]_*.py"))


def sphinx(source: Path, out: Path, **env) -> subprocess.CompletedProcess:
    environment = {**os.environ, **env}
    environment["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT), environment.get("PYTHONPATH", "")) if p)
    return subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-E", "-q",
                           "-b", "html", "-d", str(out / ".doctrees"), str(source), str(out)],
                          capture_output=True, text=True, env=environment, timeout=900)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    run = sphinx(DOCS, out, SKWRINKLE_DOCS_EXECUTE="off")
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-6000:]
    # Sphinx's warnings (the kernel's own "[IPKernelApp] WARNING | ..." is not one)
    assert not re.search(r"(WARNING|ERROR):", run.stderr), run.stderr[-6000:]
    return out


def page(site: Path, name: str) -> str:
    return (site / f"{name}.html").read_text(encoding="utf-8")


def test_every_tutorial_has_a_page_with_its_equations(site):
    assert TUTORIALS
    for script in TUTORIALS:
        html = page(site, f"_generated/tutorials/{script.stem}")
        title = re.search(r"^# # (.+)$", script.read_text(encoding="utf-8"), re.M).group(1)
        assert title.split("—")[0].strip() in html, script.name
        assert 'class="math' in html, f"{script.name}: no equation on its page"
        assert f"tutorials/{script.name}" in html             # where its source is
        assert not re.search(r"\$<span class=\"math|\$\$", html), f"{script.name}: a $ unparsed"
    # MathJax comes with the site, so that the equations show offline
    assert (site / "_static" / "mathjax" / "tex-chtml.js").is_file()
    assert "_static/mathjax/tex-chtml.js" in page(site, f"_generated/tutorials/{TUTORIALS[0].stem}")


def test_assignments_are_the_student_folder(site):
    index = page(site, "_generated/assignments/index")
    assert "What the checkers check" in index
    for task in ASSIGNMENTS:
        html = page(site, f"_generated/assignments/{task.stem}")
        assert "NotImplementedError" in html and "python check.py" in html, task.name
    for path in site.joinpath("_generated", "assignments").glob("*.html"):
        html = path.read_text(encoding="utf-8")
        for fragment in ("def answer(", "s1_wrinkling_law", "Model solutions",
                         "tutorials/solutions", "For the instructor"):
            assert fragment not in html, f"{fragment!r} on {path.name}"


def test_figures_page_includes_the_comparison_table_and_every_figure(site):
    html = page(site, "_generated/figures")
    readme = (ROOT / "figures" / "README.md").read_text(encoding="utf-8")
    first_row = next(line for line in readme.splitlines() if line.startswith("| Fig. 1a"))
    assert "At a glance" in html and "<table" in html
    assert first_row.split("|")[2].strip().strip("`") in html
    for png in sorted((ROOT / "figures").glob("*.png")):
        assert png.name in html
        assert (site / "_images" / png.name).is_file(), png.name


def test_verification_page_is_computed_at_build_time(site):
    sys.path.insert(0, str(DOCS))
    try:
        import verification_checks
    finally:
        sys.path.remove(str(DOCS))
    html = page(site, "verification")
    rows = re.findall(r"<tr[^>]*>(.*?)</tr>", html, re.S)
    tests_named = re.findall(r"test_\w+\.py::test_\w+", html)
    assert len(rows) >= 11 and len(set(tests_named)) >= 8, html[-3000:]
    assert "while this page was built" in html
    for check in verification_checks.CHECKS:
        for row in check():
            test_file, test_name = row.test.split("::")
            assert f"def {test_name}(" in (ROOT / "tests" / test_file).read_text(), row.test
            assert row.error < 0.2 * max(1.0, abs(row.reference)), row


def test_cli_and_api_references_are_generated(site):
    cli = page(site, "cli")
    for command in ("demo", "global", "local", "conventional", "reproduce", "cache",
                    "assignments"):
        assert f">{command}" in cli or f"skwrinkle {command}" in cli, command
    assert "--density" in cli and "--imperfection" in cli
    modules = [m.name for m in pkgutil.walk_packages(skwrinkle.__path__, "skwrinkle.")
               if not m.name.rsplit(".", 1)[-1].startswith("_")]
    index = page(site, "_generated/api/index")
    for name in modules:
        assert f"{name}.html" in index, name
    assert 'id="skwrinkle.materials.wrinkle_state"' in page(site, "_generated/api/skwrinkle.materials")


def test_a_missing_reference_fails_the_build(tmp_path):
    """The reference settings of docs/conf.py (nitpicky, its ignores and resolver) let a
    reference to a skwrinkle object that does not exist fail a -W build."""
    source = tmp_path / "src"
    source.mkdir()
    (source / "conf.py").write_text(
        "import runpy\n"
        f"settings = runpy.run_path({str(DOCS / 'conf.py')!r})\n"
        "extensions = ['myst_parser', 'sphinx.ext.autodoc']\n"
        "nitpicky = settings['nitpicky']\n"
        "nitpick_ignore_regex = settings['nitpick_ignore_regex']\n"
        "def setup(app):\n"
        "    app.connect('missing-reference', settings['resolve_where_defined'])\n")
    (source / "index.md").write_text(
        "# A page\n\n```{eval-rst}\n.. autofunction:: skwrinkle.materials.wrinkle_state\n```\n\n"
        "{py:func}`skwrinkle.materials.wrinkle_state` and {py:func}`wrinkle_state` resolve, "
        "{py:func}`skwrinkle.materials.no_such_law`, {py:class}`skwrinkle.shell.NoSuchModel` "
        "and {py:class}`NoSuchResult` do not.\n")
    run = sphinx(source, tmp_path / "out")
    assert run.returncode != 0
    for missing in ("py:func reference target not found: skwrinkle.materials.no_such_law",
                    "py:class reference target not found: skwrinkle.shell.NoSuchModel",
                    "py:class reference target not found: NoSuchResult"):
        assert missing in run.stderr, run.stderr
    assert "wrinkle_state [ref" not in run.stderr
