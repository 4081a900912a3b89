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
import sys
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

sys.path.insert(0, str(DOCS))
import pages  # noqa: E402  (docs/pages.py: the generated pages)
from references import resolve_where_defined  # noqa: E402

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
THIRD_PARTY = ("numpy", "np", "scipy", "sp", "skfem", "matplotlib", "meshio", "concurrent",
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
myst_dmath_double_inline = True          # $$ ... $$ inside a paragraph (a list item) is display math
nb_execution_mode = EXECUTE
nb_execution_cache_path = str(DOCS / "_build" / f".jupyter_cache-{SIZE}")
nb_execution_timeout = 1800
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_render_markdown_format = "myst"        # Markdown outputs (the verification table) as MyST


def setup(app):
    app.connect("builder-inited", lambda app: pages.generate(ROOT, GENERATED, SIZE, EXECUTE))
    app.connect("missing-reference", resolve_where_defined)
