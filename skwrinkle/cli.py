"""The ``skwrinkle`` command: the paper's corner-loaded membrane from the shell.

::

    skwrinkle demo                   global (GM1) then local (LM2) analysis, coarse default
    skwrinkle global [options]       global wrinkling-membrane analysis (GMk)
    skwrinkle local [options]        global analysis, then the local shell of one corner
    skwrinkle conventional [options] the whole membrane as a shell (CMk)
    skwrinkle run CASE.toml [--out DIR] [--stage global|local|conventional]
                                     the analysis a case file describes (examples/*.toml)
    skwrinkle sweep CASE.toml --vary KEY=V1,V2 [--vary ...] [--jobs N | --dask ADDRESS]
                                     every combination of the variations, cached; a table
    skwrinkle reproduce [fig1 ... | table1 | all] [--quick] [--out DIR | --in-place]
                                     the paper's figures, into skwrinkle-out/reproduce/
    skwrinkle cache list|clear [--cache DIR] [--all]
                                     the studies' cache: its entries; remove the stale ones
    skwrinkle assignments export DIR the course assignments for students, without solutions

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
import signal
import sys
import threading
import time
from dataclasses import asdict
from pathlib import Path

from . import __version__
from .preflight import (BYTES_PER_UNKNOWN, UNKNOWNS_PER_VERTEX, base_mesh, check_size,
                        checked_out, checkpoint_plan, local_area_fraction, physical_memory,
                        size_estimate)
from .runs import (REGION, global_stage, region_title, run_description_global,
                   run_local_regions, several_regions)
from .reproduce import (REPRODUCE_MINUTES, REPRODUCE_OUT, duration, figure_scripts,
                        reproduce_out, run_reproduce, script_arguments, time_warning)

__all__ = ["RESULT_FILES", "REPRODUCE_OUT", "BYTES_PER_UNKNOWN", "UNKNOWNS_PER_VERTEX", "SEED",
           "FRACTION", "LENGTH", "negative_values_joined", "physical_memory", "size_estimate",
           "check_size", "local_area_fraction", "checked_out", "checkpoint_plan", "run_global",
           "write_shell_figures", "local_metadata", "conventional_metadata", "run_local",
           "run_local_regions", "run_description_global", "several_regions", "REGION",
           "run_conventional", "figure_scripts", "REPRODUCE_MINUTES", "duration", "time_warning",
           "script_arguments", "run_reproduce",
           "reproduce_out", "run_cache", "run_assignments", "plan", "sigterm_as_interrupt", "main"]

#: the files a run writes into --out (an earlier run's move into previous/)
RESULT_FILES = ("summary.json", "wrinkle_map.png", "global.vtu", "local_boundaries.png",
                "local_w_contour.png", "local_w_AA.png", "local_shell.vtu",
                "conventional_w_contour.png", "conventional_w_AA.png", "conventional_shell.vtu")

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
    _add_shell_family_option(p)
    p.add_argument("--solver", default="auto", help="linear solver: auto, pardiso, scipy")
    p.add_argument("--checkpoint", type=Path, default=None,
                   help="checkpoint file (.npz) the shell solve writes (default: none); with "
                        "several --region, a folder of one file per region")
    p.add_argument("--resume", action="store_true",
                   help="go on from --checkpoint (written with the same options)")


def _add_shell_family_option(p):
    p.add_argument("--shell", choices=("dkt", "mitc4"), default="dkt",
                   help="shell element: DKT triangles, or MITC4 quadrilaterals (the paper's "
                        "element counts)")


def _problem(args, density=1):
    from .problems.corner import CornerMembrane
    given = {k: getattr(args, k) for k in ("thickness", "T1", "T2") if getattr(args, k) is not None}
    make = CornerMembrane.thin if args.thin else CornerMembrane
    return make(density=density, element=args.element, penalty=args.penalty, **given)


def _progress(args):
    from .solvers import print_progress
    return None if args.quiet else print_progress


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
    return {"command": "local", "problem": problem.as_dict(), "local": asdict(options)}


def conventional_metadata(problem, density, imperfection, seed, distribution,
                          shell="dkt") -> dict:
    """What a checkpoint of ``skwrinkle conventional`` records of its model."""
    return {"command": "conventional", "problem": problem.as_dict(),
            "conventional": {"density": density, "imperfection": imperfection, "seed": seed,
                             "distribution": distribution,
                             **({} if shell == "dkt" else {"shell": shell})}}


def run_local(problem, options, out: Path, progress=None, solver="auto", checkpoint=None,
              resume=False, stepping=None) -> dict:
    """The pipeline: global analysis, local region, local shell; all files written.
    ``problem`` is the paper's square or a description (its global load stepping
    ``stepping``)."""
    import matplotlib.pyplot as plt

    from . import plotting
    from .globallocal import GlobalLocalResult, local_model, solve_local

    t0 = time.perf_counter()
    global_result, written = global_stage(problem, out, progress, solver, stepping)
    t1 = time.perf_counter()
    model = local_model(global_result, options)
    region = model.boundary.region
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    plotting.local_boundaries(global_result.membrane, model.boundary, ax, region.aa_line())
    ax.set_title(region_title(region, options.density), pad=28)
    written.append(plotting.save_figure(fig, out / "local_boundaries.png"))
    counts = model.parts.counts()
    where = (f"corner {region.corner}, {region.size:.0f} mm patch" if region.corner is not None
             else f"region of {len(region.elements)} global elements")
    print(f"local analysis: {where} at density "
          f"{options.density}, {counts['shell_elements']} shells, {counts['dofs']} dofs, "
          f"{options.lbc}, imperfection {options.imperfection:g} t (seed {options.seed})",
          flush=True)
    t2 = time.perf_counter()
    two_way = None
    if options.coupling == "one-way":
        result = solve_local(model, progress=progress, solver=solver, checkpoint=checkpoint,
                             resume=checkpoint if resume else None,
                             metadata=local_metadata(problem, options))
    else:
        from .globallocal.coupling import two_way as solve_two_way
        pair = solve_two_way(global_result, options, model=model, progress=progress,
                             solver=solver, checkpoint=checkpoint,
                             resume=checkpoint if resume else None,
                             metadata=local_metadata(problem, options))
        result, two_way = pair.result, pair.two_way
    t3 = time.perf_counter()
    written += write_shell_figures(result, out, "local_",
                                   f"local model LM density {options.density}")
    summary = GlobalLocalResult(global_result, model, result, two_way).summary()
    summary["wall_time_s"] = {"global": t1 - t0, "local_setup": t2 - t1, "local_solve": t3 - t2,
                              "output": time.perf_counter() - t3}
    m = summary["local"]
    print(f"max wrinkle height {m['max_wrinkle_height_um']:.2f} µm; "
          f"{m['max_wrinkle_height_interior_um']:.2f} µm more than {m['edge_band_mm']:g} mm from "
          f"the membrane's edges; AA': {m['max_wrinkle_height_AA_um']:.2f} µm, "
          f"{m['wrinkle_count_AA']} wrinkles along AA', "
          f"stable: {m['stable']}", flush=True)
    if two_way is not None:
        c = summary["coupling"]
        print(f"{c['kind']} two-way coupling: Gamma moved {c['gamma_shift_um']:.3g} µm from "
              f"the one-way transfer" + (f", {c['iterations']} iterations, mismatch "
                                         f"{c['mismatch']:.2e}" if "iterations" in c else ""),
              flush=True)
    _finish(out, summary, written, t0)
    return summary


def run_conventional(problem, density, out: Path, progress=None, solver="auto", imperfection=1e-4,
                     seed=0, distribution="uniform", corner=3, size=None, checkpoint=None,
                     resume=False, shell="dkt", line=None) -> dict:
    """CMk: the whole membrane as a shell; w along ``line`` (a description's: its
    section), by default along the AA' line of a corner patch of the paper's square (of
    side ``size``, default the paper's 175 mm scaled to the membrane's side)."""
    from . import meshes
    from .boundaries import corner_patch
    from .globallocal import conventional_model, solve_conventional

    t0 = time.perf_counter()
    model = conventional_model(problem, density, imperfection, seed, distribution, shell)
    if line is None:
        size = meshes.DEFAULT_PATCH_SIZE * problem.side / meshes.SIDE if size is None else size
        line = corner_patch(base_mesh(problem), corner, size).aa_line()
    counts = model.parts.counts()
    print(f"conventional analysis: CM{density}, {counts['shell_elements']} shells, "
          f"{counts['dofs']} dofs", flush=True)
    t1 = time.perf_counter()
    result = solve_conventional(model, line, progress=progress, solver=solver,
                                checkpoint=checkpoint, resume=checkpoint if resume else None,
                                metadata=conventional_metadata(problem, density, imperfection,
                                                               seed, distribution, shell))
    t2 = time.perf_counter()
    written = write_shell_figures(result, out, "conventional_", f"conventional model CM{density}")
    summary = {"parameters": problem.as_dict(), "density": density, **result.summary()}
    summary["wall_time_s"] = {"setup": t1 - t0, "solve": t2 - t1,
                              "output": time.perf_counter() - t2}
    _finish(out, summary, written, t0)
    return summary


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
                                help="demo, global, local, conventional, run, sweep, reproduce, "
                                     "cache or assignments")
    sub.add_parser = functools.partial(sub.add_parser, formatter_class=HelpFormatter)
    demo = sub.add_parser("demo", help="the corner-loaded membrane, global then local, coarse")
    _add_out_option(demo)
    demo.add_argument("--quiet", action="store_true", help="no progress table")
    _add_shell_family_option(demo)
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
    local.add_argument("--coupling", choices=("one-way", "mixed", "iterative"), default="one-way",
                       help="one-way: the paper's transfer of u, v to Gamma; mixed: the shell "
                            "inside and the membrane outside as one model; iterative: the "
                            "two-way iteration that converges to it (DESIGN.md 4.5b)")
    local.add_argument("--corner", type=int, default=3, help="the corner analysed (1..4)")
    local.add_argument("--region", type=REGION, default=None,
                       help="wrinkled region(s) of the global map instead of the corner patch: "
                            "all, or indices 0,2 (largest wrinkled area first); each is solved "
                            "and summarised (regionN_summary.json) with a combined summary.json "
                            "(default: the corner patch of --corner)")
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
    run = sub.add_parser("run", help="the analysis a case file describes")
    run.add_argument("case", type=Path, metavar="CASE.toml", help="the case file")
    _add_out_option(run, None, "output folder (default: the case's [output] folder)")
    run.add_argument("--quiet", action="store_true", help="no progress table")
    run.add_argument("--stage", choices=("global", "local", "conventional"), default=None,
                     help="run this stage instead of the case's [analysis] stage (default: "
                          "the case's)")
    run.add_argument("--force", action="store_true",
                     help="run even when the size estimate exceeds this machine's memory")
    sweep = sub.add_parser("sweep", help="a case file's analysis for every combination of "
                                         "the variations, over the studies' executors and cache")
    sweep.add_argument("case", type=Path, metavar="CASE.toml", help="the case file")
    sweep.add_argument("--vary", action="append", default=None, metavar="KEY=V1,V2",
                       help="a problem parameter (thickness=0.01,0.005) or TABLE.KEY "
                            "(local.density=1,2); repeat for more keys (no default: one at "
                            "least)")
    sweep.add_argument("--jobs", type=_checked(int, "an integer >= 1", lambda v: v >= 1),
                       default=None, help="cases solved at once, in local processes (default 1: "
                                          "one at a time in this process)")
    sweep.add_argument("--dask", default=None, metavar="ADDRESS",
                       help="solve on the Dask scheduler at ADDRESS, tcp://host:8786 "
                            "(default: none, the cases are solved here, see --jobs)")
    _add_out_option(sweep, Path("skwrinkle-sweep"), "output folder: cases/, sweep.json, sweep.md")
    sweep.add_argument("--cache", type=Path, default=None,
                       help="the cache folder (default: $SKWRINKLE_CACHE or ~/.cache/skwrinkle)")
    sweep.add_argument("--quiet", action="store_true",
                       help="no line per case (each case's progress table is in its log.txt)")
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
    tasks = sub.add_parser("assignments", help="write the course assignments for students")
    tasks.add_argument("action", choices=("export",),
                       help="export: the assignments, check.py and the README into DIR, "
                            "without the model solutions")
    tasks.add_argument("folder", type=Path, metavar="DIR", help="a new or empty folder")
    return parser


def run_assignments(folder: Path) -> None:
    """Write the student folder of the course assignments and say what it holds."""
    from .assignments import export_assignments
    written = export_assignments(folder)
    print(f"wrote {len(written)} files into {folder}: {', '.join(p.name for p in written)}")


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
    if args.command == "assignments":
        return None, lambda: run_assignments(args.folder)
    if args.command == "run":
        from .casefile import plan_run
        return plan_run(args.case, args.out, _progress(args), args.force, args.stage)
    if args.command == "sweep":
        from .studies.sweep import plan_sweep
        return None, plan_sweep(args.case, args.vary, args.out, args.jobs, args.dask,
                                args.cache, _progress(args))
    from .problems.corner import CornerMembrane
    out = checked_out(args.out)
    if args.command == "global":
        problem = _problem(args, args.density)
        check_size(problem, "global", args.density, force=args.force)
        return out, lambda: _global_command(problem, out, _progress(args))
    from .globallocal import LocalOptions
    from .solvers import LinearSolver
    if args.command == "demo":
        problem, options = CornerMembrane(), LocalOptions(density=2, shell=args.shell)
        return out, lambda: run_local(problem, options, out, _progress(args))
    try:
        solver = LinearSolver(args.solver)
    except ValueError as err:
        raise ValueError(f"--solver {args.solver}: {err}") from None
    if args.command == "local":
        problem = _problem(args)
        options = LocalOptions(density=args.density, lbc=args.lbc, transfer=args.transfer,
                               imperfection=args.imperfection, distribution=args.distribution,
                               seed=args.seed, corner=args.corner, margin=args.margin,
                               size=args.size, shell=args.shell, coupling=args.coupling,
                               region=args.region)
        if args.shell == "mitc4" and args.element != "quad":
            raise ValueError("--shell mitc4 needs --element quad: its local mesh is the "
                             "quadrilateral global mesh subdivided")
        check_size(problem, "local", args.density, local_area_fraction(problem, options),
                   args.force)
        if several_regions(options):
            if args.resume and args.checkpoint is None:
                raise ValueError("--resume needs --checkpoint FOLDER: the regions' checkpoints "
                                 "to go on from")
            from .globallocal.every_region import check_region_checkpoints
            folder = (None if args.checkpoint is None
                      else check_region_checkpoints(args.checkpoint, args.resume))
            return out, lambda: run_local_regions(problem, options, out, _progress(args), solver,
                                                  checkpoints=folder, resume=args.resume)
        checkpoint, resume = checkpoint_plan(args.checkpoint, args.resume,
                                             local_metadata(problem, options))
        return out, lambda: run_local(problem, options, out, _progress(args), solver,
                                      checkpoint, resume is not None)
    from .imperfections import check_imperfection
    check_imperfection(args.imperfection)           # as conventional_model will, but before --out
    problem = _problem(args, args.density)
    check_size(problem, "conventional", args.density, force=args.force)
    metadata = conventional_metadata(problem, args.density, args.imperfection, args.seed,
                                     args.distribution, args.shell)
    checkpoint, resume = checkpoint_plan(args.checkpoint, args.resume, metadata)
    return out, lambda: run_conventional(problem, args.density, out, _progress(args), solver,
                                         args.imperfection, args.seed, args.distribution,
                                         checkpoint=checkpoint, resume=resume is not None,
                                         shell=args.shell)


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
    earlier = tuple(p.name for p in Path(out).glob("region*_*")) if Path(out).is_dir() else ()
    with io.one_run(out, RESULT_FILES + earlier, f"skwrinkle {args.command}"):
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
