"""Global/local against conventional at equal mesh density (paper §IV.A): the local
model LMd of corner 3 on GM1 and the conventional model CMd (the whole membrane as a
shell, same element size), each solved once and cached, then compared.

A case is described by its settings (:func:`case_settings`), whose hash and the code
hash (:func:`~skwrinkle.studies.cache.code_hash`) name its file
``<kind>_d<density>_<hash>-code-<code hash>.npz`` in a
:class:`~skwrinkle.studies.cache.Cache`: its
numbers (JSON: counts, wall times, memory, wrinkle metrics) and arrays (mesh, w, w
along AA', u and v at the nodes, and for the local model the nodes of Γ).
"""
from __future__ import annotations

import hashlib
import json
import resource
import time
from pathlib import Path

import numpy as np

from ..postprocess import wrinkle_metrics
from ..problems.corner import CornerMembrane
from ..solvers import Stabilisation
from .cache import Cache, cache_folder, code_hash, with_code

CACHE_FORMAT = 1
KINDS = ("local", "conventional")
#: the band along the free edges [mm] where the edge waves (the deflection of the edge
#: and its first lobe of the other sign) lie: four GM1 rows; the wrinkles fanning out
#: from the pin lie further in
EDGE_WAVE_BAND = 4 * 500.0 / 72


def paper_problem() -> CornerMembrane:
    """§IV.A: t = 10 µm, T1 = 22.5 N, T2 = 30 N, GM1 with quadrilateral membranes."""
    return CornerMembrane()


def case_settings(kind: str, density: int, problem: CornerMembrane, imperfection: float = 1e-4,
                  seed: int = 0, lbc: str = "LBC1",
                  stabilisation: Stabilisation | None = None,
                  region_size: float | None = None) -> dict:
    """Everything a solved case depends on (the cache key is its hash).
    ``stabilisation``: a Stabilisation replacing the default; ``region_size``: the local
    model's corner patch side [mm] instead of the region from the wrinkle map (local
    cases only). Each is kept in the settings only when given, so the default cases keep
    their keys."""
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r} is not known: choose one of {KINDS}")
    if not isinstance(problem, CornerMembrane):
        raise TypeError(f"problem = {problem!r} is not allowed: a CornerMembrane")
    if not (stabilisation is None or isinstance(stabilisation, Stabilisation)):
        raise TypeError(f"stabilisation = {stabilisation!r} is not allowed: a Stabilisation "
                        "or None (the default)")
    if region_size is not None and not (np.isfinite(region_size) and region_size > 0):
        raise ValueError(f"region_size = {region_size!r} is not allowed: a length in mm, > 0")
    local_options(density=density, imperfection=imperfection, seed=seed, lbc=lbc)
    settings = {"format": CACHE_FORMAT, "kind": kind, "density": int(density),
                "problem": problem.as_dict(), "imperfection": imperfection, "seed": seed,
                "lbc": lbc, "corner": 3}
    if stabilisation is not None:
        settings["stabilisation"] = stabilisation.changed()
    if region_size is not None:
        if kind != "local":
            raise ValueError("region_size is a setting of the local model only")
        settings["region_size_mm"] = float(region_size)
    return settings


def local_options(density, imperfection, seed, lbc, corner=3, region_size_mm=None):
    """The LocalOptions of a case's settings (refusing those it refuses); the
    conventional model takes its density, imperfection and seed from them too."""
    from ..globallocal import LocalOptions

    return LocalOptions(density=density, lbc=lbc, imperfection=imperfection, seed=seed,
                        corner=corner, size=region_size_mm)


def pair_cache(folder) -> Cache:
    """The cache of solved pair cases in ``folder`` (each document under ``numbers``)."""
    return Cache(folder, document="numbers")


def case_name(settings: dict) -> str:
    """<kind>_d<density>_<hash of the settings>-code-<code hash>"""
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]
    return with_code(f"{settings['kind']}_d{settings['density']}_{digest}")


def cache_path(folder, settings: dict) -> Path:
    """The file of a case in the cache ``folder``."""
    return pair_cache(folder).path(case_name(settings))


def checkpoint_path(case_path: Path) -> Path:
    """The load-stepping checkpoint of a case: <case>.checkpoint.npz."""
    return case_path.with_name(case_path.stem + ".checkpoint.npz")


def peak_memory_mb() -> float:
    """Peak resident memory of this process so far [MB] (Linux ru_maxrss is in kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _path_numbers(path) -> dict:
    ratio = path.energy_ratio
    return {"increments": len(path.table), "newton_iterations": path.newton_iterations,
            "final_residual": path.residual, "stable": path.stable,
            "stabilisation_energy_ratio_max": float(np.nanmax(ratio)) if ratio.size else None}


def solve_case(settings: dict, solver: str = "auto", progress=None,
               checkpoint: Path | None = None) -> tuple[dict, dict]:
    """Solve one case: (numbers, arrays) for the cache. ``checkpoint``: a file the load
    stepping writes as it goes; if it exists, the run resumes from it (a long CM5 run
    can go on in a later session) and the solve time counts all sessions.

    Both kinds run the global analysis first (the local model needs it; the conventional
    model takes its AA' line and region from the same local region). The local wall
    time includes the global analysis; the conventional one does not."""
    from ..boundaries import region_from_wrinkles
    from ..globallocal import conventional_model, local_model, solve_conventional, solve_local
    from ..problems.corner import solve_global
    from ..solvers import linear_solver

    problem = CornerMembrane(**settings["problem"])
    stabilisation = (Stabilisation(**settings["stabilisation"]) if "stabilisation" in settings
                     else None)
    resume = checkpoint if checkpoint is not None and Path(checkpoint).exists() else None
    linear = linear_solver(solver)
    stepping = dict(solver=linear, progress=progress, stabilisation=stabilisation,
                    checkpoint=checkpoint, resume=resume)
    options = local_options(settings["density"], settings["imperfection"], settings["seed"],
                            settings["lbc"], settings["corner"], settings.get("region_size_mm"))
    memory_start = peak_memory_mb()
    t0 = time.perf_counter()
    global_result = solve_global(problem, max_iter=30, solver=linear)
    t1 = time.perf_counter()
    region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
    line = region.aa_line()
    numbers = {"settings": settings, "linear_solver": linear.name, "code_hash": code_hash(),
               "region": {"corner": region.corner, "size_mm": region.size},
               "global": {**global_result.model.counts(), "seconds": t1 - t0,
                          "newton_iterations": global_result.path.newton_iterations}}
    if settings["kind"] == "local":
        model = local_model(global_result, options)
        numbers["gamma_segments"] = [list(s) for s in model.boundary.segments]
        t2 = time.perf_counter()
        result = solve_local(model, **stepping)
    else:
        t1 = time.perf_counter()               # the conventional model needs no global run
        model = conventional_model(problem, settings["density"], settings["imperfection"],
                                   settings["seed"])
        t2 = time.perf_counter()
        result = solve_conventional(model, line, **stepping)
    t3 = time.perf_counter()
    if resume is not None:                     # the load stepping's clock spans the sessions
        setup, global_seconds = t2 - t1, t1 - t0
        t2 = t3 - result.path.seconds
        t1, t0 = t2 - setup, t2 - setup - global_seconds
        numbers["resumed_from"] = str(resume)
    metrics = result.metrics()
    numbers.update({
        "counts": result.parts.counts(), "unknowns": int(result.parts.ndofs),
        "free_unknowns": int(model.system.free.size),
        "seconds": {"setup": t2 - t1, "solve": t3 - t2, "total": t3 - t1,
                    "with_global": t3 - t0 if settings["kind"] == "local" else t3 - t1},
        **_path_numbers(result.path),
        "aa_metrics": {"max_height_um": metrics.max_height * 1e3, "count": metrics.count,
                       "wavelength_mm": metrics.wavelength},
        "peak_memory_mb": peak_memory_mb(), "memory_at_start_mb": memory_start})
    mesh = result.shell.mesh
    arrays = {"p": mesh.p, "t": mesh.t, "w": result.w, "s": result.line.s, "w_line": result.w_line,
              "line": np.array([result.line.start, result.line.end], dtype=float),
              "uv": result.shell.dofs.in_plane_values(result.x)}
    if settings["kind"] == "local":
        arrays["gamma"] = model.boundary.chain
    return numbers, arrays


def cached_case(settings: dict, folder, solver: str = "auto", progress=None,
                refresh: bool = False, checkpoint: bool = False) -> tuple[dict, dict]:
    """The case from the cache ``folder``, solved (and cached) if it is not there; with
    ``checkpoint``, the solve writes (and resumes from) <case>.checkpoint.npz beside it."""
    cache, name = pair_cache(cache_folder(folder)), case_name(settings)
    found = None if refresh else cache.read(name)
    if found is not None:
        return found
    cache_folder(folder, writing=True)
    numbers, arrays = solve_case(settings, solver, progress,
                                 checkpoint_path(cache.path(name)) if checkpoint else None)
    cache.save(name, numbers, arrays)
    return numbers, arrays


# ------------------------------------------------------------------ comparison

def region_box(numbers: dict, problem: CornerMembrane) -> tuple[float, float]:
    """Lower-left corner (x0, y0) of the corner-3 patch."""
    size = numbers["region"]["size_mm"]
    return problem.side - size, problem.side - size


def in_region(p, box, tol=1e-6) -> np.ndarray:
    return (p[0] >= box[0] - tol) & (p[1] >= box[1] - tol)


def edge_profile(arrays: dict, box, problem: CornerMembrane, edge: str):
    """(position, w) of the vertices on a free edge inside the region: ``top`` (y = side,
    by x) or ``right`` (x = side, by y)."""
    p, w, side = arrays["p"], arrays["w"], problem.side
    along, across = (0, 1) if edge == "top" else (1, 0)
    on = (np.abs(p[across] - side) < 1e-6) & in_region(p, box)
    order = np.argsort(p[along, on])
    return p[along, on][order], w[on][order]


def region_heights(arrays: dict, box, problem: CornerMembrane) -> dict:
    """Max |w| [µm] over the region, on its free edges, within EDGE_WAVE_BAND of them,
    and in the interior further away."""
    p, w, side = arrays["p"], np.abs(arrays["w"]), problem.side
    inside = in_region(p, box)
    distance = np.minimum(side - p[0], side - p[1])
    on_edge = inside & (distance < 1e-6)
    band = inside & (distance < EDGE_WAVE_BAND)
    interior = inside & ~band
    top = lambda mask: float(w[mask].max() * 1e3) if mask.any() else float("nan")  # noqa: E731
    return {"region": top(inside), "free_edges": top(on_edge), "edge_band": top(band),
            "interior": top(interior)}


def gamma_transfer(local: dict, conventional: dict, problem: CornerMembrane) -> dict | None:
    """How far the u, v prescribed on Gamma (from the global membrane) are from the
    conventional shell's u, v there [µm]: everywhere on Gamma and within EDGE_WAVE_BAND
    of the free edges (None for cases cached without u, v)."""
    if not ("uv" in local and "uv" in conventional and "gamma" in local):
        return None
    from scipy.spatial import cKDTree
    gamma = local["gamma"]
    points = local["p"][:, gamma]
    distance, index = cKDTree(conventional["p"].T).query(points.T)
    prescribed, shell = local["uv"][:, gamma], conventional["uv"][:, index]
    gap = np.linalg.norm(prescribed - shell, axis=0) * 1e3
    near_edge = np.minimum(problem.side - points[0], problem.side - points[1]) < EDGE_WAVE_BAND
    size = np.linalg.norm(shell, axis=0).max() * 1e3
    return {"max_um": float(gap.max()), "rms_um": float(np.sqrt(np.mean(gap**2))),
            "near_free_edges_max_um": float(gap[near_edge].max()) if near_edge.any() else None,
            "conventional_max_displacement_um": float(size),
            "max_over_conventional_max": float(gap.max() / size)}


def percent(a: float, b: float) -> float:
    """(a - b) / b in %."""
    return 100.0 * (a - b) / b


def conventional_along(local: dict, conventional: dict) -> dict:
    """The conventional arrays with w(s) along the local model's AA': its own when the
    lines agree, else interpolated (linearly on its triangles) at the local line's
    points (a local patch of another size has another AA')."""
    if np.allclose(local["line"], conventional["line"]):
        return conventional
    from matplotlib.tri import LinearTriInterpolator, Triangulation
    tri = Triangulation(*conventional["p"], conventional["t"][:3].T)
    start, end = local["line"]
    points = start[:, None] + (end - start)[:, None] * (local["s"] / local["s"][-1])
    w_line = LinearTriInterpolator(tri, conventional["w"])(*points).filled(np.nan)
    return {**conventional, "s": local["s"], "w_line": w_line, "line": local["line"]}


def inner_part(s: np.ndarray) -> np.ndarray:
    """The points of AA' (arc length ``s``) farther than EDGE_WAVE_BAND from the free
    edges (AA' crosses them at 45°)."""
    return (s > EDGE_WAVE_BAND * np.sqrt(2)) & (s < s[-1] - EDGE_WAVE_BAND * np.sqrt(2))


def compare(local: tuple, conventional: tuple, problem: CornerMembrane) -> dict:
    """Heights of both and their differences (local relative to conventional); both
    w(s) along the same AA' (see :func:`conventional_along`)."""
    (ln, la), (cn, ca) = local, conventional
    if not np.allclose(la["line"], ca["line"]):
        raise ValueError("the two cases have different AA' lines: pass the conventional one "
                         "through conventional_along first")
    box = region_box(ln, problem)
    hl, hc = region_heights(la, box, problem), region_heights(ca, box, problem)
    ml = wrinkle_metrics(la["s"], la["w_line"])
    mc = wrinkle_metrics(ca["s"], ca["w_line"])
    scale = max(ml.max_height, mc.max_height)
    # the imperfection picks the sign of each buckle: a mirror image (w -> -w) is the
    # same solution, so w(s) is also compared after aligning the sign
    sign = 1.0 if la["w_line"] @ ca["w_line"] >= 0 else -1.0
    difference = la["w_line"] - ca["w_line"]
    aligned = la["w_line"] - sign * ca["w_line"]
    s = la["s"]
    inner = inner_part(s)
    inner_l = wrinkle_metrics(s[inner], la["w_line"][inner])
    inner_c = wrinkle_metrics(s[inner], ca["w_line"][inner])
    edges = {}
    for edge in ("top", "right"):
        xl, wl = edge_profile(la, box, problem, edge)
        xc, wc = edge_profile(ca, box, problem, edge)
        edges[edge] = {"local_max_um": float(np.abs(wl).max() * 1e3),
                       "conventional_max_um": float(np.abs(wc).max() * 1e3),
                       "local_at_gamma_um": float(wl[0] * 1e3),
                       "conventional_at_gamma_um": float(wc[0] * 1e3)}
    return {
        "max_height_region_um": {"local": hl["region"], "conventional": hc["region"],
                                 "difference_percent": percent(hl["region"], hc["region"])},
        "max_height_interior_um": {"local": hl["interior"], "conventional": hc["interior"],
                                   "difference_percent": percent(hl["interior"], hc["interior"]),
                                   "edge_band_mm": EDGE_WAVE_BAND},
        "max_height_AA_um": {"local": ml.max_height * 1e3, "conventional": mc.max_height * 1e3,
                             "difference_percent": percent(ml.max_height, mc.max_height)},
        "max_height_AA_inner_um": {"local": inner_l.max_height * 1e3,
                                   "conventional": inner_c.max_height * 1e3,
                                   "difference_percent": percent(inner_l.max_height,
                                                                 inner_c.max_height)},
        "wrinkle_count_AA": {"local": ml.count, "conventional": mc.count},
        "w_AA_rms_difference_over_max": float(np.sqrt(np.mean(difference**2)) / scale),
        "w_AA_max_difference_over_max": float(np.abs(difference).max() / scale),
        "conventional_sign_along_AA": sign,
        "w_AA_rms_difference_over_max_sign_aligned": float(np.sqrt(np.mean(aligned**2)) / scale),
        "w_AA_max_difference_over_max_sign_aligned": float(np.abs(aligned).max() / scale),
        "abs_w_AA_rms_difference_over_max": float(
            np.sqrt(np.mean((np.abs(la["w_line"]) - np.abs(ca["w_line"]))**2)) / scale),
        "heights_um": {"local": hl, "conventional": hc},
        "gamma_uv_prescribed_minus_conventional": gamma_transfer(la, ca, problem),
        "free_edges": edges,
        "unknowns": {"local": ln["unknowns"], "conventional": cn["unknowns"],
                     "ratio": cn["unknowns"] / ln["unknowns"]},
        "wall_time_s": {"global": ln["global"]["seconds"],
                        "local": ln["seconds"]["total"],
                        "global_plus_local": ln["seconds"]["with_global"],
                        "conventional": cn["seconds"]["total"],
                        "ratio": cn["seconds"]["total"] / ln["seconds"]["with_global"]},
    }
