"""Figs. 6-7: mesh convergence of the local analysis, GM1 x LMi, for t = 10 um
(T1 = 22.5 N, T2 = 30 N) and t = 2 um (T1 = 4.5 N, T2 = 6 N): w along AA' for every
local mesh, the maximum wrinkle height against the mesh density, and the w contours of
the finest mesh run for both thicknesses.

    python figures/fig06_07_mesh_convergence.py [--quick | --full] [--thickness 10 2]
                                                [--meshes 1 2 3] [--cached-only]

--quick: LM1-LM2 (minutes with scipy); default: LM1-LM5; --full: LM1-LM9 (the paper's;
LM9 is about 460k unknowns, use PARDISO). Every case is cached in figures/_cache/
(skwrinkle.studies), so a second run only re-plots; --cached-only plots what is cached
and solves nothing. Writes fig06_mesh_convergence.png, fig07_thickness_contours.png and
fig06_07.json next to this script.

This file also holds the helpers the other study scripts (Figs. 9-14) import: the
common options, the serial executor, and the wrinkle metrics away from the membrane's
free edges (see EDGE_BAND).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import io, plotting, studies  # noqa: E402
from skwrinkle.globallocal import LocalOptions  # noqa: E402
from skwrinkle.meshes import LOCAL_DENSITIES  # noqa: E402
from skwrinkle.postprocess import wrinkle_metrics  # noqa: E402
from skwrinkle.problems.corner import CornerMembrane  # noqa: E402

HERE = Path(__file__).parent
CACHE = HERE / "_cache"
#: band [mm] along the membrane's free edges (x = 500, y = 500 in the corner-3 patch)
#: left out of the "interior" metrics: the local shell curls there by up to ~100 um, a
#: boundary layer the paper's figures do not show (see figures/README.md)
EDGE_BAND = 20.0
PAPER_LOADS = {10: (22.5, 30.0), 2: (4.5, 6.0)}
#: damping factor c [N s/mm, in load-factor time] given when the automatic choice
#: fails, times t / 10 um: the automatic choice for GM1 x LM5 at 10 um (4.185e-6)
FALLBACK_DAMPING = 4.185e-6


# ------------------------------------------------------------------ shared helpers

def library_commit() -> dict:
    """The git commit of the checkout whose skwrinkle this process imported (the cache
    key holds only the version number, so each result records the code it came from)."""
    import subprocess

    import skwrinkle
    root = Path(skwrinkle.__file__).resolve().parents[1]
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--",
                                "skwrinkle"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return {"version": skwrinkle.__version__, "commit": None}
    return {"version": skwrinkle.__version__, "commit": head or None,
            "skwrinkle_modified": bool(dirty.strip())}


LIBRARY = library_commit()      # taken when the library is imported, i.e. the code used


def problem(thickness_um: float, T1: float | None = None, T2: float | None = None):
    """The corner-loaded membrane at 10 um (22.5/30 N) or 2 um (4.5/6 N), other loads
    if given."""
    if thickness_um not in (10, 2):
        raise ValueError(f"thickness {thickness_um} um: choose 10 or 2")
    base = CornerMembrane() if thickness_um == 10 else CornerMembrane.thin()
    changes = {k: v for k, v in (("T1", T1), ("T2", T2)) if v is not None}
    if changes:
        from dataclasses import replace
        base = replace(base, **changes)
    return base


def add_common_options(parser, quick_help: str, full_help: str):
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help=quick_help)
    size.add_argument("--full", action="store_true", help=full_help)
    parser.add_argument("--thickness", type=float, nargs="+", default=[10, 2],
                        choices=[10, 2], help="membrane thicknesses [um] (default: both)")
    parser.add_argument("--out", type=Path, default=HERE, help="folder for the PNG and JSON")
    parser.add_argument("--cache", type=Path, default=CACHE, help="result cache folder")
    parser.add_argument("--workers", type=int, default=1,
                        help="cases solved at once (default 1: one heavy job at a time)")
    parser.add_argument("--cached-only", action="store_true",
                        help="plot the cases already in the cache, solve nothing")
    parser.add_argument("--progress", action="store_true", help="print the load-stepping table")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="[Tum[/LMi]:]NAME=VALUE",
                        help="Stabilisation options replacing the defaults (cached apart), "
                             "e.g. gradient_length=2 energy_extrapolation=linear; prefixed "
                             "with a thickness (2um:gradient_length=2) for that one only, "
                             "or with a thickness and a mesh (10um/LM9:...) for one case")


def save_results(path: Path, document: dict) -> Path:
    """Write a figure's JSON; the ``results`` of thicknesses this run did not compute
    are kept from the file already there (one thickness can be re-run on its own)."""
    path = Path(path)
    if path.exists():
        earlier = json.loads(path.read_text()).get("results", {})
        document = {**document, "results": {**earlier, **document["results"]}}
    return io.save_json(path, document)


def stabilisation_for(args, thickness_um: float, label: str | None = None):
    """The Stabilisation the ``--stabilisation`` options give at one thickness [um] and
    local mesh (items ``NAME=VALUE`` for all, ``2um:NAME=VALUE`` for 2 um only,
    ``10um/LM9:NAME=VALUE`` for one mesh of one thickness), or None for the default."""
    from skwrinkle.solvers import Stabilisation

    mine = []
    for item in getattr(args, "stabilisation", []):
        where, sep, option = item.partition(":")
        thickness, _, mesh = where.partition("/")
        if not sep:
            mine.append(item)
        elif thickness not in ("10um", "2um") or (mesh and not mesh.startswith("LM")):
            raise ValueError(f"--stabilisation {item!r}: the prefix must be 10um:, 2um: or "
                             "one with a local mesh, e.g. 10um/LM9:")
        elif float(thickness[:-2]) == thickness_um and mesh in ("", label):
            mine.append(option)
    return Stabilisation.from_strings(mine) if mine else None


def case_file(case, cache=CACHE, stabilisation=None) -> Path:
    """The cache file of ``case``: that of :mod:`skwrinkle.studies`, or with a
    stabilisation given, a file of its own (the default case stays apart)."""
    path = studies._cache_file(case, Path(cache))
    if stabilisation is None:
        return path
    return path.with_name(f"{path.stem}-stabilisation-{stabilisation.key()}{path.suffix}")


def solve_case(case, cache=CACHE, solve=None, progress=None, checkpoint=None,
               stabilisation=None, resume=None):
    """:func:`skwrinkle.studies.run_case` (same solve, same cache file and format), with
    a progress table, a solver object and a checkpoint if wanted, and two fallbacks for
    failures of the default stabilised solve (both recorded in the summary, under
    ``local.static_equilibrium``, ``local.stabilised`` and ``local.damping_fallback``;
    a ``stabilisation`` given replaces the default, is recorded under
    ``local.stabilisation_given`` and cached in a file of its own):

    - the first, undamped increment fails (Newton does not converge even for a tiny
      increment, seen at T2 = 3 N) or the damping factor c cannot be chosen from it
      (its strain energy decreased, seen at t = 2 um): the solve is redone with c given,
      :data:`FALLBACK_DAMPING` scaled by t / 10 um (the value the automatic rule picks
      for LM5 at 10 um; the adaptive rule then changes it as usual), the other settings
      of the ``stabilisation`` given kept;
    - the load reached factor 1 but the damping cannot be released to a static
      equilibrium (plain Newton diverges from the stabilised state: a soft,
      still-creeping mode, see figures/README.md): the last stabilised state at the
      full load is kept, as ABAQUS *STATIC, STABILIZE reports it, with the damping c
      kept, the undamped residual and the stabilisation energy ratio.

    ``resume``: a checkpoint of this case's load stepping to go on from (same settings);
    the summary then records it and the seconds its earlier session(s) spent."""
    import time

    from skwrinkle.globallocal import GlobalLocalResult, local_model, solve_local
    from skwrinkle.io import atomic_write
    from skwrinkle.problems.corner import solve_global
    from skwrinkle.solvers import NonConvergenceError, Stabilisation, read_checkpoint

    path = case_file(case, cache, stabilisation)
    if path.exists():
        return studies._load(case, path)
    # read now: the resumed run writes its own checkpoints over the same file
    seconds_before = None if resume is None else read_checkpoint(resume)[0]["seconds"]
    t0 = time.perf_counter()
    global_result = solve_global(case.problem, max_iter=30)
    t1 = time.perf_counter()
    model = local_model(global_result, case.options)
    t2 = time.perf_counter()
    line = model.boundary.region.aa_line()
    shell = model.parts.shell
    fallback = None
    solver = case.solver if solve is None else solve
    try:
        try:
            result = solve_local(model, solve=solver, progress=progress, checkpoint=checkpoint,
                                 stabilisation=stabilisation, resume=resume)
        except (ValueError, NonConvergenceError) as err:
            first = (("cannot choose the damping factor" in str(err)) if isinstance(err, ValueError)
                     else err.load_factor == 0)
            if not first:
                raise
            c = FALLBACK_DAMPING * case.problem.thickness / 0.01
            fallback = {"damping_factor": c, "reason": str(err),
                        "seconds_lost": time.perf_counter() - t2}
            print(f"{case.label}: {err}; solving again with c = {c:.3e} given", flush=True)
            again = dataclasses.replace(stabilisation or Stabilisation(), damping_factor=c)
            result = solve_local(model, solve=solver, progress=progress, checkpoint=checkpoint,
                                 stabilisation=again)
        summary = GlobalLocalResult(global_result, model, result).summary()
        summary["local"]["static_equilibrium"] = True
        x, w_line = result.x, result.w_line
    except NonConvergenceError as err:
        if err.load_factor < 1 - 1e-9:
            raise
        x = err.x
        w_line = shell.deflection_at(x[:shell.ndofs], line.points)
        summary = _stabilised_summary(global_result, model, err, x, w_line, time.perf_counter() - t2)
        print(f"{case.label}: damping not released ({err}); kept the stabilised state, "
              f"c = {summary['local']['stabilised']['damping']:.3e}, undamped residual "
              f"{summary['local']['stabilised']['undamped_residual_N']:.2e} N", flush=True)
    summary["local"]["damping_fallback"] = fallback
    if resume is not None:
        summary["local"]["resumed_from"] = {"checkpoint": str(resume),
                                            "seconds_before": seconds_before}
    summary["local"]["stabilisation_given"] = (None if stabilisation is None
                                               else stabilisation.changed())
    summary["library"] = LIBRARY
    t3 = time.perf_counter()
    summary["timings_s"] = {"global": t1 - t0, "local_build": t2 - t1, "local_solve": t3 - t2}
    w = shell.total_deflection(x[:shell.ndofs])[0]
    mesh = shell.mesh
    with atomic_write(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, summary=json.dumps(summary, default=float), s=line.s,
                            w_line=w_line, points=mesh.p, triangles=mesh.t, w=w)
    return studies.CaseResult(case, summary, line.s, w_line, mesh.p, mesh.t, w)


def _stabilised_summary(global_result, model, err, x, w_line, seconds) -> dict:
    """The summary of GlobalLocalResult for a state kept with its damping."""
    from dataclasses import asdict

    g = global_result.summary()
    shell = model.parts.shell
    w = shell.total_deflection(x[:shell.ndofs])[0]
    m = wrinkle_metrics(model.boundary.region.aa_line().s, w_line, 0.1)
    accepted = [row for row in err.table if row.accepted]
    last = accepted[-1]
    ratio = [row.stabilisation_energy / row.strain_energy for row in accepted
             if np.isfinite(row.stabilisation_energy) and row.strain_energy > 0]
    system = model.system
    region = model.boundary.region
    local = {"counts": model.parts.counts(),
             "max_wrinkle_height_um": float(np.abs(w).max() * 1e3),
             "max_wrinkle_height_AA_um": m.max_height * 1e3,
             "wrinkle_count_AA": m.count, "wavelength_AA_mm": m.wavelength,
             "w_range_um": [float(w.min() * 1e3), float(w.max() * 1e3)],
             "newton": {"increments": len(err.table),
                        "iterations": int(sum(row.iterations for row in err.table)),
                        "final_residual": float(last.residual)},
             "stabilisation_energy_ratio_max": float(max(ratio)) if ratio else None,
             "stable": None, "wall_time_s": seconds, "static_equilibrium": False,
             "stabilised": {"damping": float(last.damping),
                            "energy_ratio": float(last.stabilisation_energy / last.strain_energy),
                            "undamped_residual_N": system.residual_norm(x),
                            "load_norm_N": float(np.linalg.norm(system.external)),
                            "reason": str(err)}}
    return {"parameters": g["parameters"], "local_options": asdict(model.options),
            "global": {k: g[k] for k in ("counts", "reactions_N", "newton", "wall_time_s")},
            "wrinkled_area_mm2": g["wrinkled_area_mm2"],
            "local_region": {"corner": region.corner, "size_mm": region.size,
                             "global_elements": int(len(region.elements)),
                             "gamma_segments": [list(q) for q in model.boundary.segments]},
            "local": local, "max_wrinkle_height_um": local["max_wrinkle_height_um"],
            "wrinkle_count_AA": local["wrinkle_count_AA"]}


def run(cases, args) -> list:
    """Results of ``cases`` through the skwrinkle.studies cache (None for a case
    skipped by --cached-only or failed), solved one at a time (``--workers`` > 1: that
    many processes)."""
    from skwrinkle.solvers import print_progress

    thicknesses = {case.problem.thickness for case in cases}
    if len(thicknesses) > 1:
        raise ValueError("run() takes the cases of one thickness at a time")
    thickness_um = round(1e3 * thicknesses.pop(), 6) if cases else None
    stabilisation = [stabilisation_for(args, thickness_um, case.label) for case in cases]
    results = []
    todo = []
    for i, case in enumerate(cases):
        path = case_file(case, args.cache, stabilisation[i])
        if path.exists():
            results.append(studies._load(case, path))
            print(f"{case.label}: cached")
        else:
            results.append(None)
            if args.cached_only:
                print(f"{case.label}: not in the cache, skipped (--cached-only)")
            else:
                todo.append(i)
    progress = print_progress if getattr(args, "progress", False) else None

    def report(i, get):
        try:
            results[i] = get()
            m = results[i].summary["local"]
            print(f"{cases[i].label}: solved, {m['counts']['dofs']} dofs, "
                  f"{m['newton']['iterations']} Newton iterations, {m['wall_time_s']:.0f} s"
                  + ("" if m.get("static_equilibrium", True) else " (stabilised state kept)"),
                  flush=True)
        except Exception as err:               # one failed case does not stop the study
            print(f"{cases[i].label}: FAILED: {type(err).__name__}: {err}", flush=True)

    if args.workers > 1 and len(todo) > 1:
        with cf.ProcessPoolExecutor(max_workers=args.workers) as pool:
            futures = {pool.submit(solve_case, cases[i], args.cache,
                                   stabilisation=stabilisation[i]): i for i in todo}
            for future in cf.as_completed(futures):
                report(futures[future], future.result)
    else:
        for i in todo:
            print(f"{cases[i].label}: solving ...", flush=True)
            report(i, lambda: solve_case(cases[i], args.cache, progress=progress,
                                         stabilisation=stabilisation[i]))
    return results


def aa_points(r) -> np.ndarray:
    """The AA' sample points (2, n) of a corner-3 result, from its region size."""
    region = r.summary["local_region"]
    side = r.case.problem.side
    if region["corner"] != 3:
        raise ValueError("the study scripts draw corner 3 only")
    a, b = np.array([side - region["size_mm"], side]), np.array([side, side - region["size_mm"]])
    t = r.s / r.s[-1]
    return a[:, None] + np.outer(b - a, t)


def edge_distance(points, side: float) -> np.ndarray:
    """Distance [mm] of points (2, n) from the free edges x = side and y = side."""
    return np.minimum(side - points[0], side - points[1])


def interior(r, band: float = EDGE_BAND):
    """(vertex mask, AA' mask) of the points farther than ``band`` from the free edges."""
    side = r.case.problem.side
    return edge_distance(r.points, side) > band, edge_distance(aa_points(r), side) > band


def metrics(r, band: float = EDGE_BAND) -> dict:
    """Wrinkle numbers of a result [um, mm]: over the whole local region (as
    skwrinkle reports them), away from the free edges, and along AA' away from them."""
    inside, on_line = interior(r, band)
    w = np.asarray(r.w) * 1e3
    s, wl = r.s[on_line], np.asarray(r.w_line)[on_line] * 1e3
    m = wrinkle_metrics(s, wl, 0.1)
    far = np.flatnonzero(inside)
    k = far[np.argmax(np.abs(w[far]))]
    return {"label": r.case.label, "density": r.case.options.density,
            "lbc": r.case.options.lbc, "thickness_um": r.case.problem.thickness * 1e3,
            "T1_N": r.case.problem.T1, "T2_N": r.case.problem.T2,
            "unknowns": r.summary["local"]["counts"]["dofs"],
            "shell_elements": r.summary["local"]["counts"]["shell_elements"],
            "region_w_max_um": float(w.max()), "region_w_min_um": float(w.min()),
            "interior_w_max_um": float(w[inside].max()), "interior_w_min_um": float(w[inside].min()),
            "interior_max_height_um": float(np.abs(w[inside]).max()),
            "interior_max_at_mm": [float(r.points[0, k]), float(r.points[1, k])],
            "edge_band_max_height_um": float(np.abs(w[~inside]).max()),
            "AA_interior_max_height_um": m.max_height, "AA_interior_count": m.count,
            "AA_interior_wavelength_mm": m.wavelength,
            "AA_interior_s_range_mm": [float(s[0]), float(s[-1])],
            "newton_iterations": r.summary["local"]["newton"]["iterations"],
            "stable": r.summary["local"]["stable"],
            "static_equilibrium": r.summary["local"].get("static_equilibrium"),
            "kept_damping": (r.summary["local"].get("stabilised") or {}).get("damping"),
            "damping_given": (r.summary["local"].get("damping_fallback") or {}).get("damping_factor"),
            "stabilisation_given": r.summary["local"].get("stabilisation_given"),
            "library_commit": (r.summary.get("library") or {}).get("commit"),
            "wall_time_s": r.summary["local"]["wall_time_s"]}


def contour(ax, r, vmax: float | None = None, title: str = "", band: float = EDGE_BAND):
    """w [um] over the local mesh, the colour scale set by the interior (values beyond
    it, in the free-edge band, saturate) unless ``vmax`` is given."""
    inside, _ = interior(r, band)
    w = np.asarray(r.w) * 1e3
    top = vmax if vmax is not None else float(np.abs(w[inside]).max())
    tri = ax.tripcolor(r.points[0], r.points[1], r.triangles[:3].T, w, shading="gouraud",
                       cmap="RdBu_r", vmin=-top, vmax=top, rasterized=True)
    side = r.case.problem.side
    x0 = side - r.summary["local_region"]["size_mm"]
    ax.plot([x0, side - band, side - band], [side - band, side - band, x0], "k:", lw=0.6)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.figure.colorbar(tri, ax=ax, label="w [µm]", shrink=0.8, extend="both")
    return ax


def profiles(ax, results, band: float = EDGE_BAND, zoom=None):
    """w along AA' of several results, the y range set by the interior part; the
    free-edge bands are shaded."""
    top = 0.0
    for r in results:
        _, on_line = interior(r, band)
        ax.plot(r.s, np.asarray(r.w_line) * 1e3, lw=1, label=r.case.label)
        seg = on_line if zoom is None else on_line & (r.s >= zoom[0]) & (r.s <= zoom[1])
        top = max(top, float(np.abs(np.asarray(r.w_line)[seg]).max() * 1e3))
    r = results[0]
    _, on_line = interior(r, band)
    s_in = r.s[on_line]
    ax.axvspan(r.s[0], s_in[0], color="0.85", lw=0)
    ax.axvspan(s_in[-1], r.s[-1], color="0.85", lw=0)
    ax.set_ylim(-1.25 * top, 1.25 * top)
    if zoom is not None:
        ax.set_xlim(*zoom)
    else:
        ax.set_xlim(r.s[0], r.s[-1])
    ax.set_xlabel("s along AA' [mm]")
    ax.set_ylabel("w [µm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    return ax


def fmt(m: dict) -> str:
    return (f"{m['label']:>24s}  {m['unknowns']:7d} dofs  interior w {m['interior_w_max_um']:+8.3f}"
            f" / {m['interior_w_min_um']:+8.3f} µm  AA' {m['AA_interior_max_height_um']:7.3f} µm, "
            f"{m['AA_interior_count']:2d} lobes, λ {m['AA_interior_wavelength_mm']:6.2f} mm  "
            f"region {m['region_w_min_um']:+8.2f} .. {m['region_w_max_um']:+7.2f} µm"
            + ("" if m["static_equilibrium"] is not False else
               f"  [stabilised, c = {m['kept_damping']:.2e} kept]"))


# ------------------------------------------------------------------ Figs. 6-7

def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_options(parser, "LM1-LM2", "LM1-LM9 (the paper's)")
    parser.add_argument("--meshes", type=int, nargs="+", default=None,
                        help="LM indices 1..9 (overrides --quick/--full)")
    args = parser.parse_args(argv)
    meshes = args.meshes or ([1, 2] if args.quick else list(range(1, 10)) if args.full
                             else [1, 2, 3, 4, 5])
    by_thickness = {}
    for t in args.thickness:
        cases = studies.mesh_convergence(problem(t), meshes, LocalOptions())
        results = [r for r in run(cases, args) if r is not None]
        if results:
            by_thickness[int(t)] = results

    numbers = {}
    for t, results in by_thickness.items():
        numbers[f"{t}um"] = [metrics(r) for r in results]
        print(f"t = {t} µm")
        for m in numbers[f"{t}um"]:
            print("  " + fmt(m))

    # Fig. 6: profiles (top) and max heights against density (bottom)
    cols = sorted(by_thickness, reverse=True)
    if cols:
        fig, axs = plt.subplots(2, len(cols), figsize=(7 * len(cols), 7.5),
                                constrained_layout=True, squeeze=False)
        for j, t in enumerate(cols):
            T1, T2 = PAPER_LOADS[t]
            profiles(axs[0, j], by_thickness[t])
            axs[0, j].set_title(f"{'ab'[j]}) t = {t} µm, T1 = {T1:g} N, T2 = {T2:g} N: "
                                f"w along AA' (GM1 × LMi)\ngrey: the {EDGE_BAND:g} mm bands along "
                                "the free edges, w there off scale", fontsize=9)
            ms = numbers[f"{t}um"]
            d = [m["density"] for m in ms]
            ax = axs[1, j]
            ax.plot(d, [m["interior_max_height_um"] for m in ms], "o-",
                    label=f"max |w|, region less {EDGE_BAND:g} mm edge band")
            ax.plot(d, [m["AA_interior_max_height_um"] for m in ms], "s--",
                    label="max |w| along AA' (same band left out)")
            ax.plot(d, [m["edge_band_max_height_um"] for m in ms], "^:", color="0.5",
                    label="max |w| in the free-edge band")
            ax.set_yscale("log")
            ax.set_xticks(LOCAL_DENSITIES)
            ax.set_xticklabels([f"{k}\nLM{i + 1}" for i, k in enumerate(LOCAL_DENSITIES)],
                               fontsize=7)
            ax.set_xlabel("local mesh density (element size 6.94/density mm)")
            ax.set_ylabel("max wrinkle height [µm]")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7)
        plotting.save_figure(fig, args.out / "fig06_mesh_convergence.png", dpi=110)

        # Fig. 7: contours of the finest mesh run for each thickness
        fig, axs = plt.subplots(1, len(cols), figsize=(6.2 * len(cols), 5.2),
                                constrained_layout=True, squeeze=False)
        for j, t in enumerate(cols):
            r = by_thickness[t][-1]
            m = numbers[f"{t}um"][-1]
            saturated = (max(m["region_w_max_um"], -m["region_w_min_um"])
                         > max(m["interior_w_max_um"], -m["interior_w_min_um"]))
            contour(axs[0, j], r, title=f"{'ab'[j]}) t = {t} µm, GM1 × {r.case.label}: w "
                    f"{m['interior_w_min_um']:.2f} .. {m['interior_w_max_um']:.2f} µm inside "
                    f"the dotted line\n(region {m['region_w_min_um']:.1f} .. "
                    f"{m['region_w_max_um']:.1f} µm"
                    + (": free-edge band saturated)" if saturated else ")"))
        plotting.save_figure(fig, args.out / "fig07_thickness_contours.png", dpi=110)
    save_results(args.out / "fig06_07.json", {"edge_band_mm": EDGE_BAND, "meshes": meshes,
                                               "results": numbers})


if __name__ == "__main__":
    main()
