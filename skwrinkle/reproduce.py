"""``skwrinkle reproduce``: the figure scripts of a repository checkout, how long each
takes, and running them into an output folder of their own (never over the committed
results in figures/ unless asked)."""
from __future__ import annotations

import sys
from pathlib import Path

from .preflight import checked_out

__all__ = ["REPRODUCE_OUT", "figure_scripts", "REPRODUCE_MINUTES", "duration", "time_warning",
           "script_arguments", "run_reproduce", "reproduce_out"]

#: where ``skwrinkle reproduce`` writes unless told otherwise (never over figures/)
REPRODUCE_OUT = Path("skwrinkle-out") / "reproduce"


def figure_scripts(folder: Path | None = None) -> dict:
    """The figure scripts of a repository checkout, by target: 'fig4' -> [path, ...].

    A script ``figures/fig04_05_name.py`` serves fig4 and fig5, ``table01_02_x.py``
    table1 and table2. The folder is ``figures/`` of the checkout that holds this
    package, or of the current directory."""
    import re
    candidates = [folder] if folder else [Path(__file__).resolve().parents[1] / "figures",
                                          Path.cwd() / "figures"]
    for candidate in candidates:
        if candidate is not None and candidate.is_dir() and any(candidate.glob("fig*.py")):
            break
    else:
        raise ValueError("no figures/ folder with figure scripts found: run skwrinkle reproduce "
                         "from a checkout of the skwrinkle repository")
    targets: dict = {}
    for script in sorted(candidate.glob("*.py")):
        match = re.match(r"(fig|table)((?:\d\d[a-z]?_?)+)", script.stem)
        if not match:
            continue
        for number in re.findall(r"(\d\d)", match.group(2)):
            targets.setdefault(f"{match.group(1)}{int(number)}", []).append(script)
    return targets


#: rough minutes each target's scripts take on a 2-core laptop, (with --quick, without),
#: with no cached solves (read off the wall times in figures/README.md; a cached solve
#: is re-plotted in seconds). Figures drawn by the same script share its time.
REPRODUCE_MINUTES = {
    "table1": (1, 1), "table2": (1, 1), "fig1": (2, 20), "fig3": (1, 1),
    "fig4": (10, 180), "fig5": (10, 180), "fig6": (20, 600), "fig7": (20, 600),
    "fig8": (5, 30), "fig9": (10, 120), "fig10": (10, 120), "fig11": (10, 120),
    "fig12": (10, 120), "fig13": (10, 120), "fig14": (10, 120),
}


def duration(minutes: float) -> str:
    """'about 20 min', 'about 3 h'."""
    return f"about {minutes:g} min" if minutes < 90 else f"about {minutes / 60:.0f} h"


def time_warning(name: str, quick: bool) -> str:
    """How long a figure takes, printed before it starts."""
    if name not in REPRODUCE_MINUTES:
        return f"{name}: no run-time estimate"
    fast, full = REPRODUCE_MINUTES[name]
    other = f"{duration(full)} without --quick" if quick else f"{duration(fast)} with --quick"
    return (f"{name} takes {duration(fast if quick else full)} on a 2-core laptop "
            f"({other}; less with cached solves)")


def script_arguments(quick: bool, out: Path | None) -> list:
    """The command line of each figure script: --quick, and --out unless the script
    writes beside itself (``out`` None: in place, over the committed results)."""
    return (["--quick"] if quick else []) + ([] if out is None else ["--out", str(out)])


def run_reproduce(names, quick: bool, out: Path | None = None) -> None:
    """Run the figure scripts for ``names`` ('all' for every one), each in turn, writing
    into ``out`` (None: beside the scripts, in figures/)."""
    import runpy
    targets = figure_scripts()
    if "all" in names:
        names = sorted(targets, key=lambda n: (n[:3], int("".join(filter(str.isdigit, n)))))
    unknown = [n for n in names if n not in targets]
    if unknown:
        raise ValueError(f"unknown figure {unknown}: choose from {sorted(targets)} or 'all'")
    arguments = script_arguments(quick, out)
    done = set()
    for name in names:
        scripts = [script for script in targets[name] if script not in done]
        if scripts:
            print(f"== {time_warning(name, quick)}", flush=True)
        for script in scripts:
            done.add(script)
            print(f"== {name}: {script.name} {' '.join(arguments)}".rstrip(), flush=True)
            saved = sys.argv, list(sys.path)
            sys.argv = [str(script)] + arguments
            sys.path.insert(0, str(script.parent))     # as `python script`: its helpers import
            try:
                runpy.run_path(str(script), run_name="__main__")
            finally:
                sys.argv, sys.path[:] = saved


def reproduce_out(args) -> Path | None:
    """Where ``skwrinkle reproduce`` writes: --out, figures/ itself with --in-place
    (None), else a folder of its own."""
    if args.in_place and args.out is not None:
        raise ValueError("--out and --in-place exclude each other: give one")
    if args.in_place:
        return None
    return checked_out(REPRODUCE_OUT if args.out is None else args.out)
