"""Sphinx configuration of the skwrinkle documentation.

Build (from the repository root)::

    python -m pip install '.[docs]' && sphinx-build -W -b html docs docs/_build/html

The tutorials (``tutorials/[0-9]*.py``) and the student folder of the assignments
(``skwrinkle assignments export``) are converted to notebooks under ``docs/_generated/``
at every build, so that new ones appear by themselves; myst-nb executes the tutorials at
``SKWRINKLE_TUTORIAL_SIZE`` (default "classroom") and caches the executions per size in
``docs/_build/.jupyter_cache-<size>``. ``SKWRINKLE_DOCS_EXECUTE=off`` renders them without
executing (the test's build); the verification page runs in either case.
"""
from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
GENERATED = DOCS / "_generated"

# the checkout is documented, and its kernels import this checkout, not an installed copy
sys.path.insert(0, str(ROOT))
os.environ["PYTHONPATH"] = os.pathsep.join(
    p for p in (str(ROOT), str(DOCS), os.environ.get("PYTHONPATH", "")) if p)
SIZE = os.environ.setdefault("SKWRINKLE_TUTORIAL_SIZE", "classroom")
# the files the tutorials save go to the build folder, not into the sources
os.environ.setdefault("SKWRINKLE_TUTORIAL_OUT", str(DOCS / "_build" / "tutorial-output"))
EXECUTE = os.environ.get("SKWRINKLE_DOCS_EXECUTE", "cache")
os.environ.pop("MPLBACKEND", None)            # the kernels draw inline, as in Jupyter

import skwrinkle  # noqa: E402

project = "skwrinkle"
author = "the skwrinkle authors"
copyright = "the skwrinkle authors, BSD-3-Clause"
release = version = skwrinkle.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx-mathjax-offline",          # MathJax from the package, so pages work offline
    "sphinxarg.ext",
]
exclude_patterns = ["_build", "jupyter_execute", "**.ipynb_checkpoints"]
html_theme = "furo"
html_title = f"skwrinkle {release}"
html_static_path = ["_static"]
html_css_files = ["wide.css"]

# ------------------------------------------------------------------ references
# every cross-reference must resolve (sphinx-build -W turns a miss into an error); there is
# no intersphinx (no network at build time), so references to the types of numpy, scipy,
# scikit-fem, matplotlib and the standard library cannot resolve and are ignored by name
nitpicky = True
THIRD_PARTY = ("numpy", "np", "scipy", "skfem", "matplotlib", "meshio", "concurrent",
               "pathlib", "os", "typing", "collections", "dataclasses", "argparse",
               "enum", "types", "dask", "pypardiso", "threading", "json", "io")
nitpick_ignore_regex = [
    (r"py:.*", rf"({'|'.join(THIRD_PARTY)})(\..*)?"),
    # builtins and the numpydoc type words napoleon turns into references
    (r"py:.*", r"(Path|Callable|Iterable|Iterator|Sequence|Mapping|Any|Optional|Self|"
               r"ndarray|NDArray|spmatrix|csr_matrix|sparse matrix|Executor|Future|"
               r"array|array-like|array_like|optional|callable|iterable|default.*|"
               r"int|float|bool|str|dict|list|tuple|object|None|bytes|type|function|"
               r"Mesh(Tri|Quad|Line|Tet|Hex)?[0-9]*|Basis|CellBasis|FacetBasis|"
               r"Element(Tri|Quad|Line|Vector|Global|Composite)\w*|DiscreteField|Figure|Axes|Generator|"
               r"LinearOperator|Namespace|ArgumentParser|TextIO|shape .*|\(.*)"),
    # a "class" in lower case, with spaces or with operators is a word of a numpydoc type
    # (or of a `#: text: more text` attribute comment napoleon reads as "type: text")
    (r"py:class", r"([a-z_][a-z_0-9]*|.*[^A-Za-z0-9_.].*|[0-9].*)"),
    # private objects (and the private base classes show-inheritance names) are not documented
    (r"py:.*", r"(.*\.)?_[A-Za-z].*"),
]
# references to objects autodoc does not document (scikit-fem form objects, a constant
# imported from elsewhere), in docstrings of modules other helpers own; the fix (make
# them ``literal``, or document the objects) goes to their owners
nitpick_ignore = [("py:data", "membrane_residual"), ("py:data", "membrane_tangent"),
                  ("py:data", "CHECKPOINT_FORMAT")]

# ------------------------------------------------------------------ API (autodoc)
# a package documents what it defines, its re-exports are documented where they are defined
# (one target per object, so that a short reference is not ambiguous)
autodoc_default_options = {"members": True, "show-inheritance": True, "ignore-module-all": True,
                           "undoc-members": True}
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_inherit_docstrings = False        # not the standard library's text for Executor.submit
autodoc_mock_imports = ["pypardiso"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_preprocess_types = True          # {'P1', 'P2'} and "optional" are not class names
# the docstrings write absolute values as |w|, which reStructuredText reads as substitutions
ABSOLUTE_VALUES = ("w", "w0", "w_0", "e", "e1", "e2", "a", "A", "s", "lambda", "mu", "t_x",
                   "t_y", "reaction")
rst_prolog = "\n".join(f".. |{name}| replace:: \\|{name}\\|" for name in ABSOLUTE_VALUES)

# ------------------------------------------------------------------ notebooks (myst-nb)
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = EXECUTE
nb_execution_cache_path = str(DOCS / "_build" / f".jupyter_cache-{SIZE}")
nb_execution_timeout = 1800
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_render_markdown_format = "myst"        # Markdown outputs (the verification table) as MyST
KERNEL = {"name": "python3", "display_name": "Python 3", "language": "python"}


def _notebook(script: Path, target: Path, header: str, execute: bool = True):
    """``script`` (a jupytext percent script) as the notebook ``target``, a markdown cell
    ``header`` after its title."""
    import jupytext
    notebook = jupytext.read(script)
    notebook.metadata["kernelspec"] = KERNEL
    notebook.metadata.pop("jupytext", None)
    if not execute:
        notebook.metadata["mystnb"] = {"execution_mode": "off"}
    title = 1 if notebook.cells and notebook.cells[0].cell_type == "markdown" else 0
    notebook.cells.insert(title, jupytext.reads(f"# %% [markdown]\n{header}",
                                                fmt="py:percent").cells[0])
    text = jupytext.writes(notebook, fmt="ipynb")
    if not target.exists() or target.read_text(encoding="utf-8") != text:
        target.write_text(text, encoding="utf-8")      # unchanged files keep Sphinx's cache


def _comment(text: str) -> str:
    return "\n".join(f"# {line}".rstrip() for line in text.strip().splitlines())


def generate(app=None):
    """Write the generated pages: tutorials, the student folder, the figure gallery."""
    tutorials = sorted((ROOT / "tutorials").glob("[0-9]*.py"))
    (GENERATED / "tutorials").mkdir(parents=True, exist_ok=True)
    keep = set()
    for script in tutorials:
        target = GENERATED / "tutorials" / f"{script.stem}.ipynb"
        where = "executed here at the classroom size" if SIZE == "classroom" else \
            f"executed here at the {SIZE!r} size"
        if EXECUTE == "off":
            where = "shown here without its outputs (a build with notebook execution off)"
        _notebook(script, target, _comment(f"""
*The source of this page is* `tutorials/{script.name}` *(a jupytext percent script), {where}.
Open it as a notebook with* `jupytext --to ipynb tutorials/{script.name}` *and run it in
Jupyter, or run it as a script; `SIZE` in its first code cell chooses "small",
"classroom" or "paper". Download this page as a notebook:* {{download}}`{target.name}`."""))
        keep.add(target)
    # the assignments as a student receives them: the exported folder, never the solutions
    assignments = ROOT / "tutorials" / "assignments"
    if (assignments / "check.py").is_file():
        from skwrinkle.assignments import export_assignments
        out = GENERATED / "assignments"
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as tmp:
            written = export_assignments(Path(tmp) / "students", source=assignments)
            for path in written:
                if path.name.startswith("a") and path.suffix == ".py":
                    target = out / f"{path.stem}.ipynb"
                    _notebook(path, target, _comment(f"""
*Assignment file* {{download}}`{path.name}` *of the student folder
(`skwrinkle assignments export DIR`). Open it as a notebook in that folder
(`jupytext --to ipynb {path.name}`), next to* {{download}}`check.py`*, which judges the
answer.*"""), execute=False)
                    shutil.copyfile(path, out / path.name)
                    keep.update({target, out / path.name})
                elif path.name == "check.py":
                    shutil.copyfile(path, out / path.name)
                    keep.add(out / path.name)
                elif path.name == "README.md":
                    text = path.read_text(encoding="utf-8")
                    text += ("\n## The assignments\n\n```{toctree}\n:maxdepth: 1\n:glob:\n\n"
                             "a*\n```\n")
                    target = out / "index.md"
                    if not target.exists() or target.read_text(encoding="utf-8") != text:
                        target.write_text(text, encoding="utf-8")
                    keep.add(target)
    _api_pages()
    figures = sorted((ROOT / "figures").glob("*.png"))
    if (ROOT / "figures" / "README.md").is_file():
        lines = ["```{include} ../../figures/README.md\n```\n",
                 "## Every committed figure\n",
                 "The PNGs in `figures/`, as the scripts there drew them (`skwrinkle "
                 "reproduce` redraws them).\n"]
        for png in figures:
            lines.append(f"```{{figure}} ../../figures/{png.name}\n:width: 100%\n\n"
                         f"`figures/{png.name}`\n```\n")
        target = GENERATED / "figures.md"
        text = "\n".join(lines)
        if not target.exists() or target.read_text(encoding="utf-8") != text:
            target.write_text(text, encoding="utf-8")
        keep.add(target)
    for folder in ("tutorials", "assignments"):          # a removed tutorial leaves no page
        for stale in (GENERATED / folder).rglob("*"):
            if stale.is_file() and stale not in keep:
                stale.unlink()


def _python_object(path: str):
    """The object a dotted path names, importing its modules, or None."""
    import importlib
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:cut]))
        except Exception:
            continue
        try:
            for name in parts[cut:]:
                obj = getattr(obj, name)
        except AttributeError:
            return None
        return obj
    return None


def _canonical(path: str) -> str | None:
    """Where the object ``path`` names is documented: its defining module and qualified
    name (an attribute: that of its owner, plus its name)."""
    import inspect
    parts = path.split(".")
    for cut in range(len(parts), 0, -1):
        obj = _python_object(".".join(parts[:cut]))
        if obj is None:
            continue
        if inspect.ismodule(obj):
            where = obj.__name__
        elif getattr(obj, "__qualname__", None) and getattr(obj, "__module__", None):
            where = f"{obj.__module__}.{obj.__qualname__}"
        else:
            continue
        return ".".join([where, *parts[cut:]])
    return None


#: docstrings of modules other helpers own that reStructuredText misreads, mended at build
#: time (object, text, mended text) until the fix lands in the module; a fix whose text is
#: no longer there is reported, so that it is removed
DOCSTRING_FIXES = [
    # the usage lines are a literal block: they need "::" before them
    ("skwrinkle.cli", "from the shell.\n\n    skwrinkle demo",
     "from the shell.\n\n::\n\n    skwrinkle demo"),
    # the wrinkled row's condition is wider than its column
    ("skwrinkle.materials",
     "wrinkled   :math:`\\sigma_2 \\le 0,\\ \\varepsilon_1 > 0`   compliance",
     "wrinkled   :math:`\\sigma_2\\le 0<\\varepsilon_1`    compliance"),
]


def mend_docstring(app, what, name, obj, options, lines):
    for target, text, mended in DOCSTRING_FIXES:
        if name == target:
            joined = "\n".join(lines)
            if text not in joined:
                from sphinx.util import logging
                logging.getLogger(__name__).warning(
                    f"docs/conf.py: DOCSTRING_FIXES entry for {name} no longer applies: "
                    "remove it")
                continue
            lines[:] = joined.replace(text, mended).split("\n")


def _documented(env, name: str) -> str | None:
    """The one documented Python object whose last name is ``name``, if only one is."""
    objects = env.get_domain("py").objects
    found = [full for full in objects if full.rsplit(".", 1)[-1] == name]
    return found[0] if len(found) == 1 else None


def resolve_where_defined(app, env, node, contnode):
    """A Python reference by a public alias (``skwrinkle.solvers.System``) or by a name the
    docstring's module imports (``System``) resolves to where the object is defined and
    documented; any other missing reference stays missing (and fails a -W build)."""
    if node.get("refdomain") != "py" or not node.get("reftarget"):
        return None
    target = node["reftarget"].lstrip("~.")
    here = [node.get("py:module"), ".".join(filter(None, [node.get("py:module"),
                                                          node.get("py:class")]))]
    domain = env.get_domain("py")
    for candidate in [f"{scope}.{target}" for scope in here if scope] + [target]:
        canonical = _canonical(candidate)
        if canonical and canonical != node["reftarget"]:
            found = domain.resolve_xref(env, node["refdoc"], app.builder, "obj", canonical,
                                        node, contnode)
            if found is not None:
                return found
    if "." not in target and (unique := _documented(env, target)):
        # a short name in an annotation the module imports only for type checking
        return domain.resolve_xref(env, node["refdoc"], app.builder, "obj", unique, node,
                                   contnode)
    return None


def _write(target: Path, text: str):
    """Write ``text`` unless ``target`` holds it already (an unchanged page keeps Sphinx's
    cache)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    if not target.exists() or target.read_text(encoding="utf-8") != text:
        target.write_text(text, encoding="utf-8")


def _api_pages():
    """One page per module of the package (found by walking it, so a new module appears),
    each the module's docstring and every object it defines."""
    import pkgutil
    names = ["skwrinkle"] + sorted(m.name for m in pkgutil.walk_packages(
        skwrinkle.__path__, "skwrinkle.") if not m.name.rsplit(".", 1)[-1].startswith("_"))
    folder = GENERATED / "api"
    for name in names:
        _write(folder / f"{name}.rst", f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n")
    _write(folder / "index.rst", "API reference\n=============\n\n"
           "Generated from the docstrings, one page per module. The main entry points are "
           "importable from ``skwrinkle`` itself (``skwrinkle.ENTRY_POINTS``).\n\n"
           ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {n}\n" for n in names))
    for stale in folder.glob("*.rst"):
        if stale.stem not in names and stale.name != "index.rst":
            stale.unlink()


def setup(app):
    app.connect("builder-inited", generate)
    app.connect("missing-reference", resolve_where_defined)
    app.connect("autodoc-process-docstring", mend_docstring)
