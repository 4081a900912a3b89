"""One row of the table of refused inputs (README, Reliability), and the table itself.

``python tests/refusals.py`` runs every row of the ``REFUSALS`` tables in
``tests/test_refusals_*.py`` and prints the README's table of what is refused and how,
by category, with the first line of each message as the user sees it.
"""
from collections import namedtuple

#: category (e.g. "CLI options"), what is given (one line), a zero-argument callable
#: that must raise, the exception type, and a regular expression its message matches
Refusal = namedtuple("Refusal", "category what call error match")


def collected_refusals() -> list:
    """Every REFUSALS row of the test modules beside this file, in file order."""
    import importlib
    import sys
    from pathlib import Path

    here = Path(__file__).resolve().parent
    sys.path.insert(0, str(here))
    rows = []
    for path in sorted(here.glob("test_refusals_*.py")):
        rows += list(importlib.import_module(path.stem).REFUSALS)
    return rows


def message_of(row: Refusal) -> str:
    """The first line of the message ``row.call()`` raises."""
    try:
        row.call()
    except row.error as error:
        return str(error).splitlines()[0] if str(error) else type(error).__name__
    raise AssertionError(f"{row.what}: nothing was raised")


def markdown_table(rows) -> str:
    """The README table: one section per category, a row per refused input (the rows'
    temporary folders and files written as ``…``, so that the table is the same at every
    run)."""
    import re
    import tempfile
    temporary = re.escape(tempfile.gettempdir()) + r"/(?:tmp|skwrinkle-[a-z]+-)[A-Za-z0-9_]+"
    lines, category = [], None
    for row in sorted(rows, key=lambda r: r.category):
        if row.category != category:
            category = row.category
            lines += ["", f"**{category}**", "", "| input | refused with |", "|---|---|"]
        text = re.sub(temporary, "…", message_of(row)).replace("|", "\\|")
        lines.append(f"| {row.what} | `{row.error.__name__}`: {text} |")
    return "\n".join(lines[1:])


if __name__ == "__main__":
    print(markdown_table(collected_refusals()))
