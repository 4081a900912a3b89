"""The pages the documentation generates at every build, under ``docs/_generated/``:
the tutorials and the student folder of the assignments as notebooks, the figures page
(``figures/README.md`` included, every committed PNG after it) and one API page per
module. Each is found by glob or by walking the package, so new ones appear by themselves;
a page whose text has not changed is not rewritten (Sphinx and myst-nb keep their caches)."""
from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import skwrinkle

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
    _write(target, jupytext.writes(notebook, fmt="ipynb"))


def _comment(text: str) -> str:
    return "\n".join(f"# {line}".rstrip() for line in text.strip().splitlines())


def generate(root: Path, generated: Path, size: str, execute: str):
    """Write the generated pages of the checkout ``root`` into ``generated``; ``size`` and
    ``execute`` are the build's tutorial size and execution mode (the pages say them)."""
    tutorials = sorted((root / "tutorials").glob("[0-9]*.py"))
    (generated / "tutorials").mkdir(parents=True, exist_ok=True)
    keep = set()
    for script in tutorials:
        target = generated / "tutorials" / f"{script.stem}.ipynb"
        where = "executed here at the classroom size" if size == "classroom" else \
            f"executed here at the {size!r} size"
        if execute == "off":
            where = "shown here without its outputs (a build with notebook execution off)"
        _notebook(script, target, _comment(f"""
*The source of this page is* `tutorials/{script.name}` *(a jupytext percent script), {where}.
Open it as a notebook with* `jupytext --to ipynb tutorials/{script.name}` *and run it in
Jupyter, or run it as a script; `SIZE` in its first code cell chooses "small",
"classroom" or "paper". Download this page as a notebook:* {{download}}`{target.name}`."""))
        keep.add(target)
    # the assignments as a student receives them: the exported folder, never the solutions
    assignments = root / "tutorials" / "assignments"
    if (assignments / "check.py").is_file():
        from skwrinkle.assignments import export_assignments
        out = generated / "assignments"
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
                    _write(out / "index.md", text)
                    keep.add(out / "index.md")
    _api_pages(generated / "api")
    figures = sorted((root / "figures").glob("*.png"))
    if (root / "figures" / "README.md").is_file():
        lines = ["```{include} ../../figures/README.md\n```\n",
                 "## Every committed figure\n",
                 "The PNGs in `figures/`, as the scripts there drew them (`skwrinkle "
                 "reproduce` redraws them).\n"]
        for png in figures:
            lines.append(f"```{{figure}} ../../figures/{png.name}\n:width: 100%\n\n"
                         f"`figures/{png.name}`\n```\n")
        _write(generated / "figures.md", "\n".join(lines))
        keep.add(generated / "figures.md")
    for folder in ("tutorials", "assignments"):          # a removed tutorial leaves no page
        for stale in (generated / folder).rglob("*"):
            if stale.is_file() and stale not in keep:
                stale.unlink()


def _write(target: Path, text: str):
    """Write ``text`` unless ``target`` holds it already (an unchanged page keeps Sphinx's
    cache)."""
    target.parent.mkdir(parents=True, exist_ok=True)
    if not target.exists() or target.read_text(encoding="utf-8") != text:
        target.write_text(text, encoding="utf-8")


def _api_pages(folder: Path):
    """One page per module of the package (found by walking it, so a new module appears),
    each the module's docstring and every object it defines."""
    import pkgutil
    names = ["skwrinkle"] + sorted(m.name for m in pkgutil.walk_packages(
        skwrinkle.__path__, "skwrinkle.") if not m.name.rsplit(".", 1)[-1].startswith("_"))
    for name in names:
        _write(folder / f"{name}.rst", f"{name}\n{'=' * len(name)}\n\n.. automodule:: {name}\n")
    _write(folder / "index.rst", "API reference\n=============\n\n"
           "Generated from the docstrings, one page per module. The main entry points are "
           "importable from ``skwrinkle`` itself (``skwrinkle.ENTRY_POINTS``).\n\n"
           ".. toctree::\n   :maxdepth: 1\n\n" + "".join(f"   {n}\n" for n in names))
    for stale in folder.glob("*.rst"):
        if stale.stem not in names and stale.name != "index.rst":
            stale.unlink()
