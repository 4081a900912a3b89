"""The ``skwrinkle`` command: the paper's corner-loaded membrane from the shell.

    skwrinkle demo                   global (GM1) then local (LM2) analysis, coarse default
    skwrinkle global [options]       global wrinkling-membrane analysis (GMk)
    skwrinkle local [options]        global analysis, then the local shell of one corner
    skwrinkle conventional [options] the whole membrane as a shell (CMk)
    skwrinkle reproduce [fig1 ... | table1 | all] [--quick] [--out DIR | --in-place]
                                     the paper's figures, into skwrinkle-out/reproduce/
    skwrinkle cache list|clear [--cache DIR] [--all]
                                     the studies' cache: its entries; remove the stale ones

Every command writes its figures, VTU files and summary.json into --out; the files of an
earlier run there move into previous/, and the file INCOMPLETE marks the folder until
the run has ended well. Every input is checked before any solve: bad input ends with one
line `skwrinkle <command>: error: ...` and exit status 2, a solve that does not converge
with exit status 1, SIGINT or SIGTERM with 130 or 143 (no temporary file is left).
"""
from __future__ import annotations

import argparse
import contextlib
import functools
import math
import os
import signal
import sys
import threading
import time
from pathlib import Path

from . import __version__

__all__ = ["RESULT_FILES", "REPRODUCE_OUT", "BYTES_PER_UNKNOWN", "UNKNOWNS_PER_VERTEX", "SEED",
           "FRACTION", "LENGTH", "negative_values_joined", "physical_memory", "size_estimate",
           "check_size", "local_area_fraction", "checked_out", "checkpoint_plan", "run_global",
           "write_shell_figures", "local_metadata", "conventional_metadata", "run_local",
           "run_conventional", "figure_scripts", "REPRODUCE_MINUTES", "duration", "time_warning",
           "script_arguments", "run_reproduce",
           "reproduce_out", "run_cache", "plan", "sigterm_as_interrupt", "main"]

#: the files a run writes into --out (an earlier run's move into previous/)
RESULT_FILES = ("summary.json", "wrinkle_map.png", "global.vtu", "local_boundaries.png",
                "local_w_contour.png", "local_w_AA.png", "local_shell.vtu",
                "conventional_w_contour.png", "conventional_w_AA.png", "conventional_shell.vtu")
#: where ``skwrinkle reproduce`` writes unless told otherwise (never over figures/)
REPRODUCE_OUT = Path("skwrinkle-out") / "reproduce"
#: memory of a direct sparse solve per unknown, roughly (DESIGN.md §5: PARDISO on a
#: shell, 1.6 GB at 450k unknowns; scipy needs about three times as much)
BYTES_PER_UNKNOWN = 4e3
UNKNOWNS_PER_VERTEX = {"global": 2, "local": 5, "conventional": 5}


# ------------------------------------------------------------------ option values

def _checked(convert, allowed: str, test):
    """An argparse type: ``convert`` the text, refuse it unless ``test`` holds, saying
    what is ``allowed`` (argparse adds the option's name)."""
    def parse(text):
        try:
            value = convert(text)
        except ValueError:
            value = None
        if value is None or not test(value):
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: {allowed}")
        return value
    return parse


SEED = _checked(int, "an integer >= 0", lambda v: v >= 0)
FRACTION = _checked(float, "a fraction of the thickness, >= 0",
                    lambda v: math.isfinite(v) and v >= 0)
LENGTH = _checked(float, "a length in mm, > 0", lambda v: math.isfinite(v) and v > 0)


def _is_negative_number(text: str) -> bool:
    if not text.startswith("-"):
        return False
    try:
        float(text)
    except ValueError:
        return False
    return True


def negative_values_joined(argv) -> list:
    """``--option -1e-4`` as ``--option=-1e-4``: argparse takes a value that starts with
    '-' and is not a plain decimal for an option and stops with "expected one argument";
    joined, the value reaches the option's own check."""
    argv, joined, i = list(argv), [], 0
    while i < len(argv):
        token = argv[i]
        if (token.startswith("--") and "=" not in token and i + 1 < len(argv)
                and _is_negative_number(argv[i + 1])):
            joined.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            joined.append(token)
            i += 1
    return joined


def _add_out_option(p, default=Path("skwrinkle-out"), text="output folder"):
    p.add_argument("--out", type=Path, default=default, help=text)


def _add_problem_options(p):
    p.add_argument("--thickness", type=float, default=None,
                   help="membrane thickness [mm] (default: 0.01, 0.002 with --thin)")
    p.add_argument("--thin", action="store_true",
                   help="the paper's 2 um variant: t = 0.002 mm, T1 = 4.5 N, T2 = 6 N")
    p.add_argument("--T1", type=float, default=None,
                   help="load at corners 2 and 4 [N] (default: 22.5, 4.5 with --thin)")
    p.add_argument("--T2", type=float, default=None,
                   help="load at corners 1 and 3 [N] (default: 30, 6 with --thin)")
    p.add_argument("--penalty", type=float, default=1e-3, help="wrinkling penalty parameter P")
    p.add_argument("--element", choices=("quad", "tri"), default="quad",
                   help="global membrane elements")
    p.add_argument("--force", action="store_true",
                   help="run even when the size estimate exceeds this machine's memory")
    _add_out_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress table")


def _add_shell_options(p):
    p.add_argument("--imperfection", type=FRACTION, default=1e-4,
                   help="random imperfection amplitude as a fraction of t, in (0, 1]; "
                        "1e-4 = 0.01 %%")
    p.add_argument("--distribution", choices=("uniform", "gaussian"), default="uniform",
                   help="distribution of the random imperfection's nodal values")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the imperfection (>= 0)")
    p.add_argument("--solver", default="auto", help="linear solver: auto, pardiso, scipy")
    p.add_argument("--checkpoint", type=Path, default=None,
                   help="checkpoint file (.npz) the shell solve writes (default: none)")
    p.add_argument("--resume", action="store_true",
                   help="go on from --checkpoint (written with the same options)")


def _problem(args, density=1):
    from .problems.corner import CornerMembrane
    given = {k: getattr(args, k) for k in ("thickness", "T1", "T2") if getattr(args, k) is not None}
    make = CornerMembrane.thin if args.thin else CornerMembrane
    return make(density=density, element=args.element, penalty=args.penalty, **given)


def _progress(args):
    from .solvers import print_progress
    return None if args.quiet else print_progress


# ------------------------------------------------------------------ checks before any solve

def physical_memory() -> float | None:
    """This machine's memory [bytes], None if unknown."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, OSError, ValueError):
        return None


def size_estimate(problem, kind: str, density: int, area_fraction: float = 1.0) -> dict:
    """Elements, unknowns and the memory of a direct solve of the ``kind`` model
    ('global', 'local', 'conventional') at ``density``: the counts of the problem's
    density-1 mesh (quads, two triangles each for shells) scaled by density**2 and
    the fraction of the membrane's area it covers."""
    from . import meshes
    base = meshes.global_mesh(1, "quad", side=problem.side, cut_edge=problem.cut_edge,
                              cells_per_side=problem.cells_per_side)
    scale = density**2 * area_fraction
    triangles = kind != "global" or problem.element == "tri"
    unknowns = UNKNOWNS_PER_VERTEX[kind] * base.nvertices * scale
    return {"elements": base.nelements * scale * (2 if triangles else 1),
            "element": "triangles" if triangles else "quads", "unknowns": unknowns,
            "bytes": BYTES_PER_UNKNOWN * unknowns,
            "bytes_per_density2": BYTES_PER_UNKNOWN * unknowns / density**2}


def check_size(problem, kind: str, density: int, area_fraction: float = 1.0,
               force: bool = False) -> dict:
    """Refuse a model whose direct solve would need more memory than this machine has
    (unless ``force``), with the estimate of :func:`size_estimate` and the largest
    density that fits."""
    estimate = size_estimate(problem, kind, density, area_fraction)
    memory = physical_memory() or 64 * 2**30
    if estimate["bytes"] > memory and not force:
        largest = max(1, int(math.sqrt(memory / estimate["bytes_per_density2"])))
        bound = "at most " if kind == "local" else ""
        raise ValueError(
            f"--density {density}: the {kind} model would have {bound}about "
            f"{estimate['elements']:.2g} {estimate['element']} and {estimate['unknowns']:.2g} "
            f"unknowns, and its direct solve roughly {estimate['bytes'] / 2**30:.3g} GiB of "
            f"memory, more than this machine's {memory / 2**30:.3g} GiB: choose --density "
            f"{largest} or less (or --force to try anyway)")
    return estimate


def local_area_fraction(problem, options) -> float:
    """The most of the membrane's area a local region can cover: the patch of side
    ``size``, or a quadrant and the margin."""
    side = problem.side
    reach = options.size if options.size is not None else (
        0.5 * side + (0.1 * side if options.margin is None else options.margin))
    return min(1.0, (reach / side) ** 2)


def checked_out(path) -> Path:
    """The --out folder, refused if it is a file or cannot be written."""
    from . import io
    try:
        return io.check_output_folder(path)
    except ValueError as err:
        raise ValueError(f"--out {err}") from None


def checkpoint_plan(checkpoint, resume: bool, metadata: dict):
    """The checkpoint to write and the one to resume from (None if not), checked before
    any solve: --resume needs --checkpoint, whose file must be a checkpoint written with
    the same ``metadata``; without --resume the file must not exist (it would be lost)."""
    from . import io
    from .solvers.checkpoint import check_resumable, read_checkpoint
    if checkpoint is None:
        if resume:
            raise ValueError("--resume needs --checkpoint FILE: the checkpoint to go on from")
        return None, None
    if resume:
        meta, _ = read_checkpoint(checkpoint)
        check_resumable(checkpoint, meta, metadata=metadata)
    elif checkpoint.is_dir():
        raise ValueError(f"--checkpoint {checkpoint} is a folder, not a file")
    elif checkpoint.exists():
        raise ValueError(f"--checkpoint {checkpoint} exists: add --resume to go on from it, or "
                         "give another file")
    try:
        io.check_output_folder(checkpoint.parent)
    except ValueError as err:
        raise ValueError(f"--checkpoint {checkpoint}: {err}") from None
    return checkpoint, checkpoint if resume else None


# ------------------------------------------------------------------ the analyses

def _finish(out: Path, summary: dict, written: list, t0: float):
    """summary.json, written last: complete, with the wall times, the versions and the
    library's git commit."""
    from . import io
    summary = dict(summary, complete=True)
    summary["wall_time_s"] = {**summary.get("wall_time_s", {}), "total": time.perf_counter() - t0}
    summary["provenance"] = io.provenance()
    summary["library"] = io.library_commit()
    written.append(str(io.save_json(out / "summary.json", summary)))
    for path in written:
        print(f"wrote {path}")


def run_global(problem, out: Path, progress=None):
    """Global analysis; writes wrinkle_map.png and global.vtu. Returns (result, files)."""
    import matplotlib.pyplot as plt

    from . import io, plotting
    from .problems.corner import solve_global

    print(f"global analysis: GM{problem.density} ({problem.element}), t = {problem.thickness} mm, "
          f"T1 = {problem.T1} N, T2 = {problem.T2} N", flush=True)
    result = solve_global(problem, progress=progress, max_iter=30)
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    plotting.wrinkle_map(result.membrane, ax)
    ax.set_title(f"GM{problem.density}: t = {problem.thickness * 1e3:g} µm, "
                 f"T1 = {problem.T1:g} N, T2 = {problem.T2:g} N", pad=28)
    written = [plotting.save_figure(fig, out / "wrinkle_map.png"),
               str(io.write_membrane_vtu(out / "global.vtu", result.membrane))]
    s = result.summary()
    areas = ", ".join(f"{k} {v:.0f}" for k, v in s["wrinkled_area_mm2"].items())
    print(f"wrinkled area [mm^2]: {areas}; max |reaction| {s['max_abs_reaction_N']:.1e} N; "
          f"{s['newton']['iterations']} Newton iterations in {s['wall_time_s']['solve']:.1f} s",
          flush=True)
    return result, written


def write_shell_figures(result, out: Path, prefix: str, title: str) -> list:
    """w contour over the model, w along AA', and the shell's VTU (displacement u, v, w
    for Warp By Vector, w0, membrane forces and moments: :func:`skwrinkle.io.write_shell_vtu`)."""
    import matplotlib.pyplot as plt

    from . import io, plotting
    fig, ax = plt.subplots(figsize=(7, 6), constrained_layout=True)
    plotting.deflection_contour(result.shell.mesh, result.w, ax)
    ax.plot(*zip(result.line.start, result.line.end), "k--", lw=0.8)
    ax.set_title(title)
    written = [plotting.save_figure(fig, out / f"{prefix}w_contour.png")]
    ax = plotting.profile(result.line.s, result.w_line)
    ax.set_title(f"{title}: w along AA'")
    written.append(plotting.save_figure(ax.figure, out / f"{prefix}w_AA.png"))
    written.append(str(io.write_shell_vtu(out / f"{prefix}shell.vtu", result.shell, result.x)))
    return written


def local_metadata(problem, options) -> dict:
    """What a checkpoint of ``skwrinkle local`` records of its model (a resumed run must
    repeat it)."""
    from dataclasses import asdict
    return {"command": "local", "problem": problem.as_dict(), "local": asdict(options)}


def conventional_metadata(problem, density, imperfection, seed, distribution) -> dict:
    """What a checkpoint of ``skwrinkle conventional`` records of its model."""
    return {"command": "conventional", "problem": problem.as_dict(),
            "conventional": {"density": density, "imperfection": imperfection, "seed": seed,
                             "distribution": distribution}}


def run_local(problem, options, out: Path, progress=None, solver="auto", checkpoint=None,
              resume=False) -> dict:
    """The pipeline: global analysis, local region, local shell; all files written."""
    import matplotlib.pyplot as plt

    from . import plotting
    from .globallocal import GlobalLocalResult, local_model, solve_local

    t0 = time.perf_counter()
    global_result, written = run_global(problem, out, progress)
    t1 = time.perf_counter()
    model = local_model(global_result, options)
    region = model.boundary.region
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    plotting.local_boundaries(global_result.membrane, model.boundary, ax, region.aa_line())
    ax.set_title(f"local region at corner {region.corner}: {region.size:.0f} mm patch", pad=28)
    written.append(plotting.save_figure(fig, out / "local_boundaries.png"))
    counts = model.parts.counts()
    print(f"local analysis: corner {region.corner}, {region.size:.0f} mm patch at density "
          f"{options.density}, {counts['shell_elements']} shells, {counts['dofs']} dofs, "
          f"{options.lbc}, imperfection {options.imperfection:g} t (seed {options.seed})",
          flush=True)
    t2 = time.perf_counter()
    result = solve_local(model, progress=progress, solver=solver, checkpoint=checkpoint,
                         resume=checkpoint if resume else None,
                         metadata=local_metadata(problem, options))
    t3 = time.perf_counter()
    written += write_shell_figures(result, out, "local_",
                                   f"local model LM density {options.density}")
    summary = GlobalLocalResult(global_result, model, result).summary()
    summary["wall_time_s"] = {"global": t1 - t0, "local_setup": t2 - t1, "local_solve": t3 - t2,
                              "output": time.perf_counter() - t3}
    m = summary["local"]
    print(f"max wrinkle height {m['max_wrinkle_height_um']:.2f} µm; "
          f"{m['max_wrinkle_height_interior_um']:.2f} µm more than {m['edge_band_mm']:g} mm from "
          f"the membrane's edges; AA': {m['max_wrinkle_height_AA_um']:.2f} µm, "
          f"{m['wrinkle_count_AA']} wrinkles along AA', "
          f"stable: {m['stable']}", flush=True)
    _finish(out, summary, written, t0)
    return summary


def run_conventional(problem, density, out: Path, progress=None, solver="auto", imperfection=1e-4,
                     seed=0, distribution="uniform", corner=3, size=None, checkpoint=None,
                     resume=False) -> dict:
    """CMk: the whole membrane as a shell; w along the AA' line of a corner patch (of
    side ``size``, default the paper's 175 mm scaled to the membrane's side)."""
    from . import meshes
    from .boundaries import corner_patch
    from .globallocal import conventional_model, solve_conventional

    t0 = time.perf_counter()
    model = conventional_model(problem, density, imperfection, seed, distribution)
    base = meshes.global_mesh(1, "quad", side=problem.side, cut_edge=problem.cut_edge,
                              cells_per_side=problem.cells_per_side)
    region = corner_patch(base, corner, meshes.DEFAULT_PATCH_SIZE * problem.side / meshes.SIDE
                          if size is None else size)
    counts = model.parts.counts()
    print(f"conventional analysis: CM{density}, {counts['shell_elements']} shells, "
          f"{counts['dofs']} dofs", flush=True)
    t1 = time.perf_counter()
    result = solve_conventional(model, region.aa_line(), progress=progress, solver=solver,
                                checkpoint=checkpoint, resume=checkpoint if resume else None,
                                metadata=conventional_metadata(problem, density, imperfection,
                                                               seed, distribution))
    t2 = time.perf_counter()
    written = write_shell_figures(result, out, "conventional_", f"conventional model CM{density}")
    summary = {"parameters": problem.as_dict(), "density": density, **result.summary()}
    summary["wall_time_s"] = {"setup": t1 - t0, "solve": t2 - t1,
                              "output": time.perf_counter() - t2}
    _finish(out, summary, written, t0)
    return summary


# ------------------------------------------------------------------ the paper's figures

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


# ------------------------------------------------------------------ the command

class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description as written, and each option's default after its help (unless the
    help says it already, as the options whose default None stands for something else
    do, or the option is a flag: off unless given)."""

    def _get_help_string(self, action):
        if action.default is None or action.nargs == 0 or "default" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="skwrinkle", description=__doc__,
                                     formatter_class=HelpFormatter)
    parser.add_argument("--version", action="version", version=f"skwrinkle {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command",
                                help="demo, global, local, conventional, reproduce or cache")
    sub.add_parser = functools.partial(sub.add_parser, formatter_class=HelpFormatter)
    demo = sub.add_parser("demo", help="the corner-loaded membrane, global then local, coarse")
    _add_out_option(demo)
    demo.add_argument("--quiet", action="store_true", help="no progress table")
    glob = sub.add_parser("global", help="global wrinkling-membrane analysis")
    _add_problem_options(glob)
    glob.add_argument("--density", type=int, default=1, help="global mesh density k (7/k mm)")
    local = sub.add_parser("local", help="global then local analysis of one corner")
    _add_problem_options(local)
    _add_shell_options(local)
    local.add_argument("--density", type=int, default=2,
                       help="local mesh density (subdivisions of GM1; paper LM1..9: "
                            "1,2,3,4,5,6,8,10,12)")
    local.add_argument("--lbc", choices=("LBC1", "LBC2", "LBC3"), default="LBC1",
                       help="where w = 0 on Gamma: on Gamma_T (LBC1), on Gamma_1 (LBC2), on "
                            "all of Gamma (LBC3)")
    local.add_argument("--transfer", choices=("spline", "fe"), default="spline",
                       help="u, v on Gamma from the global displacements: a cubic spline of "
                            "the nodal values, or the global finite element field")
    local.add_argument("--corner", type=int, default=3, help="the corner analysed (1..4)")
    local.add_argument("--margin", type=float, default=None,
                       help="region margin [mm] (default: a tenth of the side, 50 mm)")
    local.add_argument("--size", type=LENGTH, default=None,
                       help="region patch side [mm], overrides --margin; a patch larger than "
                            "the default puts Gamma farther from the wrinkles (figures/README.md, "
                            "Figs. 4-5) (default: from --margin)")
    conv = sub.add_parser("conventional", help="the whole membrane as a shell (CMk)")
    _add_problem_options(conv)
    _add_shell_options(conv)
    conv.add_argument("--density", type=int, default=1, help="mesh density k (CMk)")
    rep = sub.add_parser("reproduce", help="run the scripts that draw the paper's figures")
    rep.add_argument("names", nargs="+", help="fig1 .. fig14, table1, table2, or all")
    rep.add_argument("--quick", action="store_true", help="small meshes, for a first look")
    rep.add_argument("--out", type=Path, default=None,
                     help=f"folder for the figures and their JSON (default: {REPRODUCE_OUT})")
    rep.add_argument("--in-place", action="store_true",
                     help="write into figures/, over the committed results")
    cache = sub.add_parser("cache", help="list the studies' cached results, or remove them")
    cache.add_argument("action", choices=("list", "clear"),
                       help="list: the entries, current or stale; clear: remove the stale ones")
    cache.add_argument("--cache", type=Path, default=None,
                       help="the cache folder (default: $SKWRINKLE_CACHE or ~/.cache/skwrinkle)")
    cache.add_argument("--all", action="store_true",
                       help="clear: remove the current entries too, not only the stale ones")
    return parser


def run_cache(action: str, folder: Path | None = None, everything: bool = False) -> None:
    """Print the entries of a studies' cache (current for this code or stale), or remove
    the stale ones (every one with ``everything``)."""
    from .studies import DEFAULT_CACHE, cache_entries, clear_cache
    folder = DEFAULT_CACHE if folder is None else folder
    if action == "clear":
        print(f"removed {clear_cache(folder, stale_only=not everything)} files from {folder}")
        return
    entries = cache_entries(folder)
    for e in entries:
        state = "current" if e.current else f"stale ({e.error})" if e.error else "stale"
        print(f"{e.name}  {e.kind}  {e.size / 1e6:.2f} MB  {state}  {e.description}")
    print(f"{len(entries)} entries in {folder}, {sum(e.current for e in entries)} current")


def _global_command(problem, out, progress):
    t0 = time.perf_counter()
    result, written = run_global(problem, out, progress)
    _finish(out, result.summary(), written, t0)


def plan(args):
    """Every input of the command checked, and every object it needs built (the
    problem, the options, the linear solver, the checkpoint, the output folder, the
    size), before any solve: returns the output folder (None for reproduce) and a
    function of no arguments that runs the command."""
    if args.command == "reproduce":
        out = reproduce_out(args)
        return None, lambda: run_reproduce(args.names, args.quick, out)
    if args.command == "cache":
        return None, lambda: run_cache(args.action, args.cache, args.all)
    from .globallocal import LocalOptions
    from .problems.corner import CornerMembrane
    from .solvers import LinearSolver
    out = checked_out(args.out)
    if args.command == "demo":
        problem, options = CornerMembrane(), LocalOptions(density=2)
        return out, lambda: run_local(problem, options, out, _progress(args))
    if args.command == "global":
        problem = _problem(args, args.density)
        check_size(problem, "global", args.density, force=args.force)
        return out, lambda: _global_command(problem, out, _progress(args))
    try:
        solver = LinearSolver(args.solver)
    except ValueError as err:
        raise ValueError(f"--solver {args.solver}: {err}") from None
    if args.command == "local":
        problem = _problem(args)
        options = LocalOptions(density=args.density, lbc=args.lbc, transfer=args.transfer,
                               imperfection=args.imperfection, distribution=args.distribution,
                               seed=args.seed, corner=args.corner, margin=args.margin,
                               size=args.size)
        check_size(problem, "local", args.density, local_area_fraction(problem, options),
                   args.force)
        checkpoint, resume = checkpoint_plan(args.checkpoint, args.resume,
                                             local_metadata(problem, options))
        return out, lambda: run_local(problem, options, out, _progress(args), solver,
                                      checkpoint, resume is not None)
    problem = _problem(args, args.density)
    check_size(problem, "conventional", args.density, force=args.force)
    metadata = conventional_metadata(problem, args.density, args.imperfection, args.seed,
                                     args.distribution)
    checkpoint, resume = checkpoint_plan(args.checkpoint, args.resume, metadata)
    return out, lambda: run_conventional(problem, args.density, out, _progress(args), solver,
                                         args.imperfection, args.seed, args.distribution,
                                         checkpoint=checkpoint, resume=resume is not None)


@contextlib.contextmanager
def sigterm_as_interrupt():
    """SIGTERM raises KeyboardInterrupt, as SIGINT does, so that the same clean-up runs
    (atomic writes remove their temporary files, INCOMPLETE says the run was
    interrupted). Yields the list of the signals received."""
    received: list = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def interrupt(signum, frame):
        received.append(signum)
        raise KeyboardInterrupt(signal.Signals(signum).name)
    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield received
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run(args):
    """Check and build everything, then run the command in its output folder."""
    from . import io
    out, command = plan(args)
    if out is None:
        command()
        return
    with io.one_run(out, RESULT_FILES, f"skwrinkle {args.command}"):
        command()


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(negative_values_joined(sys.argv[1:] if argv is None else argv))
    where = f"skwrinkle {args.command}"
    with sigterm_as_interrupt() as received:
        from .solvers import NonConvergenceError
        try:
            _run(args)
        except (ValueError, TypeError) as err:
            parser.exit(2, f"{where}: error: {err}\n")
        except NonConvergenceError as err:
            parser.exit(1, f"{where}: error: the solve did not converge: {err}\n")
        except KeyboardInterrupt:
            signum = received[0] if received else signal.SIGINT
            checkpoint = getattr(args, "checkpoint", None)
            resume = (f"; go on with --checkpoint {checkpoint} --resume" if checkpoint and
                      checkpoint.exists() else "")
            parser.exit(128 + signum, f"{where}: interrupted by {signal.Signals(signum).name}; "
                                      f"no temporary file is left{resume}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
