"""``skwrinkle assignments export``: a student folder of the course assignments, without
the model solutions and without the README's notes for the instructor.

The assignments are read from the repository checkout (``tutorials/assignments/``), as
``skwrinkle reproduce`` reads ``figures/``."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

__all__ = ["INSTRUCTOR_ONLY", "assignments_folder", "student_readme", "export_assignments"]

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


def student_readme(text: str) -> str:
    """The README without its instructor-only blocks."""
    start, end = map(re.escape, INSTRUCTOR_ONLY)
    text = re.sub(rf"\n?{start}.*?{end}\n?", "\n", text, flags=re.S)
    return re.sub(r"\n{3,}", "\n\n", text).rstrip() + "\n"


def export_assignments(folder, source=None) -> list[Path]:
    """Write the student folder ``folder``: the assignments a1..a6, ``check.py`` and the
    README without its notes for the instructor; never the model solutions. Refuses a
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
        written.append(Path(shutil.copyfile(path, folder / path.name)))
    readme = folder / "README.md"
    readme.write_text(student_readme((source / "README.md").read_text(encoding="utf-8")),
                      encoding="utf-8")
    return [*written, readme]
