"""The ``skwrinkle`` command: the paper's corner-loaded membrane from the shell.

    skwrinkle demo                   global (GM1) then local (LM2) analysis, coarse default
    skwrinkle global [options]       global wrinkling-membrane analysis (GMk)
    skwrinkle local [options]        global analysis, then the local shell of one corner
    skwrinkle conventional [options] the whole membrane as a shell (CMk)
    skwrinkle reproduce [fig1 ... | table1 | all] [--quick]   the paper's figures

Every command writes its figures, a VTU file and summary.json into --out.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from . import __version__


def _add_problem_options(p):
    p.add_argument("--thickness", type=float, default=None, help="membrane thickness [mm] (0.01)")
    p.add_argument("--thin", action="store_true",
                   help="the paper's 2 um variant: t = 0.002 mm, T1 = 4.5 N, T2 = 6 N")
    p.add_argument("--T1", type=float, default=None, help="load at corners 2 and 4 [N] (22.5)")
    p.add_argument("--T2", type=float, default=None, help="load at corners 1 and 3 [N] (30)")
    p.add_argument("--penalty", type=float, default=1e-3, help="wrinkling penalty parameter P")
    p.add_argument("--element", choices=("quad", "tri"), default="quad",
                   help="global membrane elements")
    p.add_argument("--out", type=Path, default=Path("skwrinkle-out"), help="output folder")
    p.add_argument("--quiet", action="store_true", help="no progress table")


def _add_shell_options(p):
    p.add_argument("--imperfection", type=float, default=1e-4,
                   help="random imperfection amplitude as a fraction of t (1e-4 = 0.01 %%)")
    p.add_argument("--distribution", choices=("uniform", "gaussian"), default="uniform")
    p.add_argument("--seed", type=int, default=0, help="seed of the imperfection")
    p.add_argument("--solver", default="auto", help="linear solver: auto, pardiso, scipy")
    p.add_argument("--checkpoint", type=Path, default=None, help="checkpoint file (.npz)")
    p.add_argument("--resume", action="store_true", help="resume from --checkpoint")


def _problem(args, density=1):
    from .problems.corner import CornerMembrane
    given = {k: getattr(args, k) for k in ("thickness", "T1", "T2") if getattr(args, k) is not None}
    make = CornerMembrane.thin if args.thin else CornerMembrane
    return make(density=density, element=args.element, penalty=args.penalty, **given)


def _progress(args):
    from .solvers import print_progress
    return None if args.quiet else print_progress


def _finish(out: Path, summary: dict, written: list, t0: float):
    from . import io
    summary.setdefault("wall_time_s", {})
    summary["wall_time_s"]["total"] = time.perf_counter() - t0
    summary["provenance"] = io.provenance()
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
    """w contour over the model and w along AA'."""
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
    mesh = result.shell.mesh
    written.append(str(io.write_vtu(out / f"{prefix}shell.vtu", mesh,
                                    {"w": result.w, "u": result.shell.dofs.in_plane_values(result.x).T})))
    return written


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
          f"{options.lbc}, imperfection {options.imperfection:g} t (seed {options.seed})", flush=True)
    t2 = time.perf_counter()
    result = solve_local(model, progress=progress, solver=solver,
                         checkpoint=checkpoint, resume=checkpoint if resume else None)
    t3 = time.perf_counter()
    written += write_shell_figures(result, out, "local_", f"local model LM density {options.density}")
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
    """CMk: the whole membrane as a shell; w along the AA' line of a corner patch."""
    from . import meshes
    from .boundaries import corner_patch
    from .globallocal import conventional_model, solve_conventional

    t0 = time.perf_counter()
    model = conventional_model(problem, density, imperfection, seed, distribution)
    region = corner_patch(meshes.global_mesh(1, "quad"), corner,
                          meshes.DEFAULT_PATCH_SIZE if size is None else size)
    counts = model.parts.counts()
    print(f"conventional analysis: CM{density}, {counts['shell_elements']} shells, "
          f"{counts['dofs']} dofs", flush=True)
    result = solve_conventional(model, region.aa_line(), progress=progress, solver=solver,
                                checkpoint=checkpoint, resume=checkpoint if resume else None)
    written = write_shell_figures(result, out, "conventional_", f"conventional model CM{density}")
    summary = {"parameters": problem.as_dict(), "density": density, **result.summary()}
    _finish(out, summary, written, t0)
    return summary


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


def run_reproduce(names, quick: bool) -> None:
    """Run the figure scripts for ``names`` ('all' for every one), each in turn."""
    import runpy
    targets = figure_scripts()
    if "all" in names:
        names = sorted(targets, key=lambda n: (n[:3], int("".join(filter(str.isdigit, n)))))
    unknown = [n for n in names if n not in targets]
    if unknown:
        raise ValueError(f"unknown figure {unknown}: choose from {sorted(targets)} or 'all'")
    done = set()
    for name in names:
        for script in targets[name]:
            if script in done:
                continue
            done.add(script)
            print(f"== {name}: {script.name}{' --quick' if quick else ''}", flush=True)
            saved = sys.argv, list(sys.path)
            sys.argv = [str(script)] + (["--quick"] if quick else [])
            sys.path.insert(0, str(script.parent))     # as `python script`: its helpers import
            try:
                runpy.run_path(str(script), run_name="__main__")
            finally:
                sys.argv, sys.path[:] = saved


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="skwrinkle", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"skwrinkle {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="the corner-loaded membrane, global then local, coarse")
    demo.add_argument("--out", type=Path, default=Path("skwrinkle-out"), help="output folder")
    demo.add_argument("--quiet", action="store_true", help="no progress table")
    glob = sub.add_parser("global", help="global wrinkling-membrane analysis")
    _add_problem_options(glob)
    glob.add_argument("--density", type=int, default=1, help="global mesh density k (7/k mm)")
    local = sub.add_parser("local", help="global then local analysis of one corner")
    _add_problem_options(local)
    _add_shell_options(local)
    local.add_argument("--density", type=int, default=2,
                       help="local mesh density (subdivisions of GM1; paper LM1..9: 1,2,3,4,5,6,8,10,12)")
    local.add_argument("--lbc", choices=("LBC1", "LBC2", "LBC3"), default="LBC1")
    local.add_argument("--transfer", choices=("spline", "fe"), default="spline")
    local.add_argument("--corner", type=int, default=3)
    local.add_argument("--margin", type=float, default=None,
                       help="region margin [mm] (default: a tenth of the side, 50 mm)")
    local.add_argument("--size", type=float, default=None,
                       help="region patch side [mm], overrides --margin; a patch larger than "
                            "the default puts Gamma farther from the wrinkles (figures/README.md, "
                            "Figs. 4-5)")
    conv = sub.add_parser("conventional", help="the whole membrane as a shell (CMk)")
    _add_problem_options(conv)
    _add_shell_options(conv)
    conv.add_argument("--density", type=int, default=1, help="mesh density k (CMk)")
    rep = sub.add_parser("reproduce", help="run the scripts that draw the paper's figures")
    rep.add_argument("names", nargs="+", help="fig1 .. fig14, table1, table2, or all")
    rep.add_argument("--quick", action="store_true", help="small meshes, for a first look")
    args = parser.parse_args(argv)
    try:
        if args.command == "reproduce":
            run_reproduce(args.names, args.quick)
        elif args.command == "demo":
            from .globallocal import LocalOptions
            from .problems.corner import CornerMembrane
            run_local(CornerMembrane(), LocalOptions(density=2), args.out,
                      None if args.quiet else _progress(args))
        elif args.command == "global":
            t0 = time.perf_counter()
            result, written = run_global(_problem(args, args.density), args.out, _progress(args))
            _finish(args.out, result.summary(), written, t0)
        elif args.command == "local":
            from .globallocal import LocalOptions
            options = LocalOptions(density=args.density, lbc=args.lbc, transfer=args.transfer,
                                   imperfection=args.imperfection, distribution=args.distribution,
                                   seed=args.seed, corner=args.corner, margin=args.margin,
                                   size=args.size)
            run_local(_problem(args), options, args.out, _progress(args), args.solver,
                      args.checkpoint, args.resume)
        elif args.command == "conventional":
            run_conventional(_problem(args, args.density), args.density, args.out, _progress(args),
                             args.solver, args.imperfection, args.seed, args.distribution,
                             checkpoint=args.checkpoint, resume=args.resume)
    except (ValueError, TypeError) as err:
        parser.exit(2, f"skwrinkle {args.command}: error: {err}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
