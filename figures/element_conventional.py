"""The conventional model CMd of the paper's problem with either shell family, for the
element cross-check (``element_cross_check.py --conventional``).

The case is the one :func:`skwrinkle.studies.pairs.solve_case` solves for Figs. 4-5
(GM1 run first only for the corner-3 region and its AA' line, the whole membrane then
solved as a shell at density d, LBC-free, random imperfection 1e-4 t, seed 0), with the
shell family as one more setting; the pairs cache has no shell key, so these cases are
kept in their own cache (``<cache>/element_CM<d>_<shell>_<hash>-code-<code>.npz``) with a
load-stepping checkpoint beside them, which a re-run resumes from.
"""
from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np

from skwrinkle.postprocess import wrinkle_metrics
from skwrinkle.studies.cache import Cache, with_code
from skwrinkle.studies.pairs import (EDGE_WAVE_BAND, checkpoint_path, in_region, local_options,
                                     peak_memory_mb, region_heights)

from common import EDGE_BAND, problem

__all__ = ["conventional_settings", "solve_conventional_case", "conventional_metrics",
           "cached_conventional", "heights",
           "heights_line"]


def conventional_settings(thickness_um: int, density: int, shell: str,
                          stabilisation=None) -> dict:
    """Everything a CMd case depends on (its cache key is their hash); ``stabilisation``
    a Stabilisation replacing the default (kept only when given)."""
    settings = {"kind": "conventional", "density": int(density), "shell": shell,
                "problem": problem(thickness_um).as_dict(), "imperfection": 1e-4, "seed": 0,
                "lbc": "LBC1", "corner": 3}
    if stabilisation is not None:
        settings["stabilisation"] = stabilisation.changed()
    return settings


def case_name(settings: dict) -> str:
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]
    return with_code(f"element_CM{settings['density']}_{settings['shell']}_{digest}")


def solve_conventional_case(settings: dict, solver: str = "auto", progress=None,
                            checkpoint: Path | None = None) -> tuple[dict, dict]:
    """Solve one CMd case: (numbers, arrays) as :func:`skwrinkle.studies.pairs.solve_case`
    stores them, with the shell family in the settings."""
    from skwrinkle.boundaries import region_from_wrinkles
    from skwrinkle.globallocal import conventional_model, solve_conventional
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers import Stabilisation, linear_solver

    membrane = CornerMembrane(**settings["problem"])
    linear = linear_solver(solver)
    resume = checkpoint if checkpoint is not None and Path(checkpoint).exists() else None
    options = local_options(settings["density"], settings["imperfection"], settings["seed"],
                            settings["lbc"], settings["corner"])
    memory_start = peak_memory_mb()
    t0 = time.perf_counter()
    global_result = solve_global(membrane, max_iter=30, solver=linear)
    region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
    t1 = time.perf_counter()
    model = conventional_model(membrane, settings["density"], settings["imperfection"],
                               settings["seed"], shell=settings["shell"])
    counts = model.parts.counts()
    print(f"CM{settings['density']} {settings['shell']}: {counts['shell_elements']} shells, "
          f"{counts['dofs']} unknowns" + (f", resuming from {resume}" if resume else ""),
          flush=True)
    t2 = time.perf_counter()
    stabilisation = (Stabilisation(**settings["stabilisation"]) if "stabilisation" in settings
                     else None)
    result = solve_conventional(model, region.aa_line(), solver=linear, progress=progress,
                                stabilisation=stabilisation, checkpoint=checkpoint, resume=resume)
    t3 = time.perf_counter()
    numbers = {"settings": settings, "linear_solver": linear.name,
               "region": {"corner": region.corner, "size_mm": region.size},
               "global_seconds": t1 - t0, "counts": result.parts.counts(),
               "unknowns": int(result.parts.ndofs), "free_unknowns": int(model.system.free.size),
               "seconds": {"setup": t2 - t1, "solve": t3 - t2,
                           "load_stepping": float(result.path.seconds)},
               "increments": len(result.path.table),
               "newton_iterations": result.path.newton_iterations,
               "final_residual": result.path.residual, "stable": result.path.stable,
               "peak_memory_mb": peak_memory_mb(), "memory_at_start_mb": memory_start}
    if resume is not None:
        numbers["resumed_from"] = str(resume)
    mesh = result.shell.mesh
    arrays = {"p": mesh.p, "t": mesh.t, "w": result.w, "s": result.line.s,
              "w_line": result.w_line,
              "line": np.array([result.line.start, result.line.end], dtype=float)}
    return numbers, arrays


def cached_conventional(settings: dict, cache_folder: Path, solver: str = "auto",
                        progress=None, cached_only: bool = False):
    """(numbers, arrays) of a CMd case from ``cache_folder``, solved and stored if it is
    not there (None with ``cached_only``)."""
    cache, name = Cache(cache_folder, document="numbers"), case_name(settings)
    found = cache.read(name)
    if found is not None or cached_only:
        return found
    Path(cache_folder).mkdir(parents=True, exist_ok=True)
    numbers, arrays = solve_conventional_case(settings, solver, progress,
                                              checkpoint_path(cache.path(name)))
    cache.save(name, numbers, arrays)
    return numbers, arrays


def heights(p, w, line, s, w_line, side: float, size: float) -> dict:
    """The heights [um, mm] of a shell's w over the corner-3 region of side ``size``: as
    the local cases of the cross-check are measured (interior: farther than EDGE_BAND
    from the free edges; AA' beyond it), and as Figs. 4-5 report them (interior:
    farther than EDGE_WAVE_BAND)."""
    box = (side - size, side - size)
    w = np.asarray(w) * 1e3
    inside_region = in_region(p, box)
    distance = np.minimum(side - p[0], side - p[1])
    far = np.flatnonzero(inside_region & (distance > EDGE_BAND))
    k = far[np.argmax(np.abs(w[far]))]
    a, b = np.asarray(line)
    s = np.asarray(s)
    along = a[:, None] + np.outer(b - a, s / s[-1])
    on_line = np.minimum(side - along[0], side - along[1]) > EDGE_BAND
    m = wrinkle_metrics(s[on_line], np.asarray(w_line)[on_line] * 1e3, 0.1)
    fig04_05 = region_heights({"p": p, "w": w * 1e-3}, box, type("Side", (), {"side": side}))
    return {"region_size_mm": size,
            "interior_max_height_um": float(np.abs(w[far]).max()),
            "interior_max_at_mm": [float(p[0, k]), float(p[1, k])],
            "edge_band_max_height_um": float(np.abs(w[inside_region & (distance <= EDGE_BAND)]).max()),
            "region_max_height_um": float(np.abs(w[inside_region]).max()),
            "AA_interior_max_height_um": m.max_height, "AA_interior_count": m.count,
            "AA_interior_wavelength_mm": m.wavelength,
            "fig04_05_heights_um": fig04_05, "fig04_05_edge_wave_band_mm": EDGE_WAVE_BAND}


def heights_line(m: dict) -> str:
    """One line of the numbers of :func:`heights` and the run's cost."""
    return (f"interior {m['interior_max_height_um']:.2f} µm (Figs. 4-5 interior "
            f"{m['fig04_05_heights_um']['interior']:.2f}, region {m['region_max_height_um']:.2f}), "
            f"AA' {m['AA_interior_max_height_um']:.2f} µm, {m['AA_interior_count']} lobes, "
            f"λ {m['AA_interior_wavelength_mm']:.2f} mm, edge band "
            f"{m['edge_band_max_height_um']:.1f} µm, {m['unknowns']} unknowns, "
            f"{m['wall_time_s']:.0f} s, stable {m['stable']}")


def conventional_metrics(numbers: dict, arrays: dict) -> dict:
    """The heights of a CMd case (:func:`heights`), its counts and its cost."""
    settings = numbers["settings"]
    return {"label": f"CM{settings['density']} {settings['shell'].upper()}",
            "density": settings["density"], "shell": settings["shell"],
            "thickness_um": settings["problem"]["thickness"] * 1e3,
            "unknowns": numbers["unknowns"],
            "shell_elements": numbers["counts"]["shell_elements"],
            **heights(arrays["p"], arrays["w"], arrays["line"], arrays["s"], arrays["w_line"],
                      settings["problem"]["side"], numbers["region"]["size_mm"]),
            "newton_iterations": numbers["newton_iterations"], "stable": numbers["stable"],
            "increments": numbers["increments"], "linear_solver": numbers["linear_solver"],
            "wall_time_s": numbers["seconds"]["solve"],
            "load_stepping_s": numbers["seconds"]["load_stepping"],
            "peak_memory_mb": numbers["peak_memory_mb"],
            "stabilisation_given": settings.get("stabilisation")}
