"""``skwrinkle assignments export``: a student folder of the course assignments, without
the model solutions and without the README's notes for the instructor.

The assignments are read from the repository checkout (``tutorials/assignments/``), as
``skwrinkle reproduce`` reads ``figures/``."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

__all__ = ["INSTRUCTOR_ONLY", "IN_THE_FOLDER", "assignments_folder", "in_the_folder",
           "student_readme", "export_assignments"]

#: the README's notes for the instructor lie between these two lines; the export leaves
#: them out
INSTRUCTOR_ONLY = ("<!-- instructor -->", "<!-- /instructor -->")


def assignments_folder(source: Path | None = None) -> Path:
    """``tutorials/assignments/`` of the checkout that holds this package, or of the
    current directory (``source`` if given)."""
    candidates = [source] if source else [
        Path(__file__).resolve().parents[1] / "tutorials" / "assignments",
        Path.cwd() / "tutorials" / "assignments"]
    for candidate in candidates:
        if candidate.is_dir() and (candidate / "check.py").is_file():
            return candidate
    raise ValueError("no tutorials/assignments/ folder with check.py found: run skwrinkle "
                     "assignments export from a checkout of the skwrinkle repository")


#: how the repository's files name the checker and its folder, and how the student folder
#: (where the checker sits next to the tasks) names them
IN_THE_FOLDER = (("python tutorials/assignments/check.py", "python check.py"),
                 ("with `tutorials/assignments` on `sys.path`", "with this folder on `sys.path`"),
                 ("with tutorials/assignments on sys.path", "with this folder on sys.path"))


def in_the_folder(text: str) -> str:
    """``text`` with the commands that work in the student folder."""
    for repository, folder in IN_THE_FOLDER:
        text = text.replace(repository, folder)
    return text


def student_readme(text: str) -> str:
    """The README without its instructor-only blocks, with the student folder's commands."""
    start, end = map(re.escape, INSTRUCTOR_ONLY)
    text = re.sub(rf"\n?{start}.*?{end}\n?", "\n", text, flags=re.S)
    return in_the_folder(re.sub(r"\n{3,}", "\n\n", text).rstrip() + "\n")


def export_assignments(folder, source=None) -> list[Path]:
    """Write the student folder ``folder``: the assignments a1..a6, ``check.py`` and the
    README without its notes for the instructor, each naming the checker as it is run
    there (``python check.py N answer.json``); never the model solutions. Refuses a
    ``folder`` that exists and is not empty. Returns the files written."""
    folder, source = Path(folder), assignments_folder(None if source is None else Path(source))
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise ValueError(f"{folder} exists and is not empty: give a new or empty folder")
    tasks = sorted(source.glob("a[0-9]_*.py"))
    if not tasks:
        raise ValueError(f"{source} holds no assignment a1_*.py ...")
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for path in [*tasks, source / "check.py"]:
        target = folder / path.name
        target.write_text(in_the_folder(path.read_text(encoding="utf-8")), encoding="utf-8")
        shutil.copymode(path, target)
        written.append(target)
    readme = folder / "README.md"
    readme.write_text(student_readme((source / "README.md").read_text(encoding="utf-8")),
                      encoding="utf-8")
    return [*written, readme]
