"""Steps 2-4 on every wrinkled region: a local model for each connected wrinkled set of the
global map (:func:`~skwrinkle.globallocal.region.wrinkled_regions`), solved one after the
other, and a combined summary (``skwrinkle local --region all``, ``[local] region = "all"``).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

from .local import GlobalLocalResult, LocalOptions, check_global_result, local_model, solve_local
from .region import wrinkled_regions

__all__ = ["RegionsResult", "global_local_regions", "region_indices"]


def region_indices(options: LocalOptions, count: int) -> tuple:
    """The indices of the regions ``options.region`` asks for out of ``count``: all of
    them for None or "all", else the given ones (each checked to exist)."""
    wanted = options.regions
    if wanted is None:
        return tuple(range(count))
    missing = [i for i in wanted if i >= count]
    if missing:
        raise ValueError(f"region = {missing[0]} is not allowed: the global map has {count} "
                         f"wrinkled region(s), numbered 0 to {count - 1}")
    return tuple(wanted)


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


def global_local_regions(global_result, options: LocalOptions = LocalOptions(), *,
                         solver=None, progress=None, **stepping) -> RegionsResult:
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
    **stepping
        The other options of :func:`solve_local` but ``checkpoint``/``resume`` (one file
        cannot hold several regions).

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
    for key in ("checkpoint", "resume"):
        if stepping.get(key) is not None:
            raise ValueError(f"{key} is not available for several regions (one checkpoint "
                             "file holds one model): solve one region to checkpoint it")
    regions = wrinkled_regions(global_result, options.margin)
    if not regions:
        raise ValueError("no wrinkled element in the global result: there is no wrinkled "
                         "region to put a local model on")
    indices = region_indices(options, len(regions))
    results = []
    for index in indices:
        model = local_model(global_result, replace(options, region=index), region=regions[index])
        results.append(GlobalLocalResult(global_result, model,
                                         solve_local(model, solver=solver, progress=progress,
                                                     **stepping)))
    return RegionsResult(global_result, indices, tuple(results))
