"""The runs of the ``skwrinkle`` command for any membrane: the global analysis of a
description (:func:`run_description_global`), the global stage of either kind of problem
(:func:`global_stage`), and a local model on each of several wrinkled regions
(:func:`run_local_regions`, ``skwrinkle local --region all``, ``[local] region = "all"``).
:mod:`skwrinkle.cli` holds the paper's square's runs and the command itself.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import asdict
from pathlib import Path

__all__ = ["REGION", "run_description_global", "global_stage", "several_regions",
           "region_title", "run_local_regions"]


def REGION(text: str):
    """``--region``: ``all`` or wrinkled-region indices ``0`` / ``0,2`` (an argparse type)."""
    if text.strip() == "all":
        return "all"
    try:
        indices = tuple(int(part) for part in text.split(","))
    except ValueError:
        indices = ()
    if not indices or any(i < 0 for i in indices):
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: all, or region indices "
                                         ">= 0 separated by commas (0 or 0,2)")
    return indices[0] if len(indices) == 1 else indices


def run_description_global(problem, out: Path, progress=None, solver="auto", stepping=None,
                           figures: bool = True, vtu: bool = True):
    """Global analysis of a description (:func:`~skwrinkle.problems.description_model.solve_description`);
    writes wrinkle_map.png and global.vtu (as asked). Returns (result, files)."""
    import matplotlib.pyplot as plt

    from . import io, plotting
    from .problems.description_model import solve_description

    print(f"global analysis: {problem.name}, {problem.mesh.nelements} elements "
          f"({problem.element}), t = {problem.thickness} mm", flush=True)
    result = solve_description(problem, progress=progress, solver=solver, **(stepping or {}))
    written = []
    if figures:
        fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
        plotting.wrinkle_map(result.membrane, ax)
        ax.set_title(f"{problem.name}: t = {problem.thickness * 1e3:g} µm", pad=28)
        written.append(plotting.save_figure(fig, out / "wrinkle_map.png"))
    if vtu:
        written.append(str(io.write_membrane_vtu(out / "global.vtu", result.membrane)))
    s = result.summary()
    print(f"wrinkled area {s['wrinkled_area_mm2']:.4g} mm^2; max |reaction| "
          f"{s['max_abs_reaction_N']:.1e} N; {s['newton']['iterations']} Newton iterations",
          flush=True)
    return result, written


def global_stage(problem, out, progress, solver="auto", stepping=None):
    """run_global for the paper's square, run_description_global for a description."""
    from .problems.description import MembraneProblem
    if isinstance(problem, MembraneProblem):
        return run_description_global(problem, out, progress, solver, stepping)
    from .cli import run_global
    return run_global(problem, out, progress)


def several_regions(options) -> bool:
    """Whether ``options.region`` names more than one region ("all" or a tuple)."""
    return options.region == "all" or isinstance(options.region, tuple)


def region_title(region, density) -> str:
    if region.corner is not None:
        return f"local region at corner {region.corner}: {region.size:.0f} mm patch"
    return f"local region: {len(region.elements)} global elements, density {density}"


def run_local_regions(problem, options, out: Path, progress=None, solver="auto",
                      stepping=None, checkpoints=None, resume: bool = False) -> dict:
    """The global analysis, then a local model on each wrinkled region ``options.region``
    names ("all" or indices): per region its figures and VTU (``region<i>_...``) and
    ``region<i>_summary.json``; the combined summary in summary.json. With a
    ``checkpoints`` folder each region's shell solve writes ``region<i>.npz`` there, and
    ``resume`` goes on from them (:func:`~skwrinkle.globallocal.every_region.solve_region`)."""
    import matplotlib.pyplot as plt

    from . import io, plotting
    from .cli import _finish, write_shell_figures
    from .globallocal import GlobalLocalResult
    from .globallocal.every_region import (RegionsResult, check_region_checkpoints,
                                           region_models, solve_region)
    from .globallocal.region import chosen_regions

    if checkpoints is not None:
        checkpoints = check_region_checkpoints(checkpoints, resume)
    t0 = time.perf_counter()
    global_result, written = global_stage(problem, out, progress, solver, stepping)
    chosen = chosen_regions(global_result, options.margin, options.regions)
    indices = tuple(i for i, _ in chosen)
    print(f"local models of the wrinkled regions {list(indices)}", flush=True)
    if checkpoints is not None:
        checkpoints.mkdir(parents=True, exist_ok=True)
    pairs = []
    t1 = time.perf_counter()
    for i, model in region_models(global_result, options, chosen):
        region = model.boundary.region
        fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
        plotting.local_boundaries(global_result.membrane, model.boundary, ax, region.aa_line())
        ax.set_title(f"region {i}: " + region_title(region, options.density), pad=28)
        written.append(plotting.save_figure(fig, out / f"region{i}_local_boundaries.png"))
        counts = model.parts.counts()
        print(f"region {i}: {len(region.elements)} global elements, {counts['shell_elements']} "
              f"shells, {counts['dofs']} dofs", flush=True)
        result = solve_region(model, i, checkpoints=checkpoints, resume=resume,
                              progress=progress, solver=solver)
        t2 = time.perf_counter()
        written += write_shell_figures(result, out, f"region{i}_local_",
                                       f"region {i}, local density {options.density}")
        pair = GlobalLocalResult(global_result, model, result)
        summary = dict(pair.summary(), region=i, complete=True)
        summary["wall_time_s"] = {"local_setup_and_solve": t2 - t1}
        written.append(str(io.save_json(out / f"region{i}_summary.json", summary)))
        m = summary["local"]
        print(f"region {i}: max wrinkle height {m['max_wrinkle_height_um']:.2f} µm, "
              f"{m['wrinkle_count_AA']} wrinkles along AA', stable: {m['stable']}", flush=True)
        pairs.append(pair)
        t1 = time.perf_counter()
    combined = RegionsResult(global_result, indices, tuple(pairs)).summary()
    combined["local_options"] = asdict(options)
    _finish(out, combined, written, t0)
    return combined
