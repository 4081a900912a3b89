"""Steps 2-4 on every wrinkled region: a local model for each connected wrinkled set of the
global map (:func:`~skwrinkle.globallocal.region.wrinkled_regions`), solved one after the
other, and a combined summary (``skwrinkle local --region all``, ``[local] region = "all"``).
A folder of checkpoints, one file per region, lets a run of several regions go on where it
stopped.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path

from .local import GlobalLocalResult, LocalOptions, check_global_result, local_model, solve_local
from .region import chosen_regions

__all__ = ["RegionsResult", "global_local_regions", "region_models",
           "region_checkpoint", "check_region_checkpoints", "solve_region"]


@dataclass(frozen=True)
class RegionsResult:
    """The local models of several wrinkled regions of one global result, in the order
    of ``indices`` (the regions' numbers in :func:`wrinkled_regions`)."""

    global_result: object
    indices: tuple
    results: tuple                  # GlobalLocalResult per region

    def summary(self) -> dict:
        """The combined numbers: the global analysis once, then a row per region (its
        size, section and wrinkles), and the largest height over the regions."""
        g = self.global_result.summary()
        rows = []
        for index, pair in zip(self.indices, self.results):
            s = pair.summary()
            rows.append({"region": index, **s["local_region"],
                         "max_wrinkle_height_um": s["max_wrinkle_height_um"],
                         "max_wrinkle_height_interior_um": s["max_wrinkle_height_interior_um"],
                         "wrinkle_count_AA": s["wrinkle_count_AA"],
                         "wavelength_AA_mm": s["local"]["wavelength_AA_mm"],
                         "stable": s["local"]["stable"], "counts": s["local"]["counts"]})
        return {"parameters": g["parameters"],
                "global": {k: g[k] for k in ("counts", "reactions_N", "newton", "wall_time_s")},
                "wrinkled_area_mm2": g["wrinkled_area_mm2"], "regions": rows,
                "max_wrinkle_height_um": max(r["max_wrinkle_height_um"] for r in rows)}


def region_checkpoint(folder, index: int) -> Path:
    """The checkpoint file of region ``index`` in ``folder``: ``region<index>.npz``."""
    return Path(folder) / f"region{index}.npz"


def check_region_checkpoints(folder, resume: bool) -> Path:
    """``folder`` as the checkpoints of a run of several regions, checked before any
    solve: a folder that exists or can be made, and written; without ``resume`` it must
    hold no region checkpoint yet (a new run would overwrite it)."""
    from .. import io
    if not isinstance(folder, (str, os.PathLike)):
        raise TypeError(f"checkpoints must be the path of a folder, got {type(folder).__name__}")
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ValueError(f"checkpoints = {str(folder)!r} is a file: the checkpoints of several "
                         "regions go in a folder, one file per region")
    try:
        io.check_output_folder(folder)
    except ValueError as err:
        raise ValueError(f"checkpoints = {str(folder)!r}: {err}") from None
    old = sorted(p.name for p in folder.glob("region*.npz")) if folder.is_dir() else []
    if old and not resume:
        raise ValueError(f"checkpoints = {str(folder)!r} already holds {', '.join(old)}: "
                         "resume to go on from them, or give another folder")
    return folder


def region_models(global_result, options: LocalOptions, chosen=None):
    """(index, local model) of each region ``options.region`` names (or of ``chosen``,
    :func:`~skwrinkle.globallocal.region.chosen_regions`), built one at a time as they
    are asked for (a large model is not held while another is solved)."""
    if chosen is None:
        chosen = chosen_regions(global_result, options.margin, options.regions)
    for index, region in chosen:
        yield index, local_model(global_result, replace(options, region=index), region=region)


def solve_region(model, index: int, *, checkpoints=None, resume: bool = False, solver=None,
                 progress=None, **stepping):
    """:func:`solve_local` of region ``index``'s model; with a ``checkpoints`` folder
    its checkpoint is :func:`region_checkpoint` there, and with ``resume`` a region
    whose checkpoint exists goes on from it (a finished one is read back)."""
    if checkpoints is not None:
        path = region_checkpoint(checkpoints, index)
        stepping.update(checkpoint=path, resume=path if resume and path.exists() else None)
    return solve_local(model, solver=solver, progress=progress, **stepping)


def global_local_regions(global_result, options: LocalOptions = LocalOptions(), *,
                         solver=None, progress=None, checkpoints=None, resume: bool = False,
                         **stepping) -> RegionsResult:
    """The local model of every wrinkled region ``options.region`` names (None or "all":
    every one) of ``global_result``, each solved by :func:`solve_local`.

    Parameters
    ----------
    global_result : GlobalResult
        A global analysis of any membrane.
    options : LocalOptions
        The local analysis of each region (``margin`` grows the regions).
    solver : LinearSolver, str or None
        The linear solver (see :func:`solve_local`).
    progress : callable, optional
        Called with every increment of every region's load stepping.
    checkpoints : path, optional
        A folder for the regions' checkpoints, ``region<i>.npz`` each
        (:func:`region_checkpoint`); checked before any solve
        (:func:`check_region_checkpoints`).
    resume : bool
        Go on from the checkpoints in ``checkpoints``: finished regions are read back,
        the one that was stopped goes on, the others are solved.
    **stepping
        The other options of :func:`solve_local` but ``checkpoint`` (one file cannot
        hold several regions: give ``checkpoints``).

    Returns
    -------
    RegionsResult
    """
    check_global_result(global_result, "global_local_regions")
    if not isinstance(options, LocalOptions):
        raise TypeError(f"options must be a LocalOptions, got {type(options).__name__}")
    if options.coupling != "one-way":
        raise ValueError(f"coupling = {options.coupling!r} is not available for several "
                         "regions: the two-way models take one region; use coupling = "
                         "'one-way' or one region")
    if stepping.get("checkpoint") is not None:
        raise ValueError("checkpoint is not available for several regions (one checkpoint "
                         "file holds one model): give checkpoints=FOLDER, one file per region")
    if resume and checkpoints is None:
        raise ValueError("resume needs checkpoints=FOLDER: the checkpoints to go on from")
    if checkpoints is not None:
        checkpoints = check_region_checkpoints(checkpoints, resume)
        checkpoints.mkdir(parents=True, exist_ok=True)
    indices, results = [], []
    for index, model in region_models(global_result, options):
        result = solve_region(model, index, checkpoints=checkpoints, resume=resume,
                              solver=solver, progress=progress, **stepping)
        indices.append(index)
        results.append(GlobalLocalResult(global_result, model, result))
    return RegionsResult(global_result, tuple(indices), tuple(results))
