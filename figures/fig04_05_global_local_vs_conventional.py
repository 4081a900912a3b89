"""Figs. 4 and 5 (paper §IV.A): global/local against conventional at equal mesh density.

    python figures/fig04_05_global_local_vs_conventional.py [--densities 2 3] [--full]
                                                            [--quick] [--out DIR] [--cache DIR]
                                                            [--region-size MM]

The paper's problem (t = 10 µm, T1 = 22.5 N, T2 = 30 N; GM1 global, LBC1, random
imperfection 0.01 % t on the internal nodes) is solved for each density d as the local
model LMd of corner 3 and as the conventional model CMd (the whole membrane as a shell,
same element size). For each pair it draws the w contours of both over the corner-3
region (Fig. 4, ``fig04_d<d>.png``), w(s) along AA' overlaid (Fig. 5,
``fig05_d<d>.png``) and w along the two free edges inside the region
(``fig05_edges_d<d>.png``), and writes ``fig04_05.json``: the maximum wrinkle heights
and their difference (the paper: 3.34 %), the unknowns and wall times of each model.

Solved cases are cached as .npz in ``<out>/cache_fig04_05`` (or ``--cache``), keyed by
their parameters, so re-plotting does not re-solve; ``benchmarks/globallocal.py`` fills
the same cache.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import resource
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.boundaries import region_from_wrinkles  # noqa: E402
from skwrinkle.globallocal import (LocalOptions, conventional_model, local_model,  # noqa: E402
                                   solve_conventional, solve_local)
from skwrinkle.postprocess import wrinkle_metrics  # noqa: E402
from skwrinkle.problems.corner import CornerMembrane, solve_global  # noqa: E402
from skwrinkle.solvers import Stabilisation, linear_solver, print_progress  # noqa: E402

HERE = Path(__file__).parent
CACHE_NAME = "cache_fig04_05"
CACHE_FORMAT = 1
PAPER_DIFFERENCE_PERCENT = 3.34
KINDS = ("local", "conventional")
#: the band along the free edges [mm] where the edge waves (the deflection of the edge
#: and its first lobe of the other sign) lie: four GM1 rows; the wrinkles fanning out
#: from the pin lie further in
EDGE_BAND = 4 * 500.0 / 72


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


def cache_path(cache_dir: Path, settings: dict) -> Path:
    """<cache>/<kind>_d<density>_<hash of the settings>.npz"""
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]
    return Path(cache_dir) / f"{settings['kind']}_d{settings['density']}_{digest}.npz"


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
    problem = CornerMembrane(**settings["problem"])
    stabilisation = (Stabilisation(**settings["stabilisation"]) if "stabilisation" in settings
                     else None)
    resume = checkpoint if checkpoint is not None and Path(checkpoint).exists() else None
    solve = linear_solver(solver)
    stepping = dict(solve=solve, progress=progress, stabilisation=stabilisation,
                    checkpoint=checkpoint, resume=resume)
    memory_start = peak_memory_mb()
    t0 = time.perf_counter()
    global_result = solve_global(problem, max_iter=30, solve=solve)
    t1 = time.perf_counter()
    options = LocalOptions(density=settings["density"], lbc=settings["lbc"],
                           imperfection=settings["imperfection"], seed=settings["seed"],
                           corner=settings["corner"], size=settings.get("region_size_mm"))
    region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
    line = region.aa_line()
    numbers = {"settings": settings, "linear_solver": solve.name,
               "region": {"corner": region.corner, "size_mm": region.size},
               "global": {**global_result.model.counts(), "seconds": t1 - t0,
                          "newton_iterations": global_result.path.newton_iterations}}
    if settings["kind"] == "local":
        model = local_model(global_result, options)
        numbers["gamma_segments"] = [list(s) for s in model.boundary.segments]
        t2 = time.perf_counter()
        result = solve_local(model, **stepping)
        system = model.system
    else:
        t1 = time.perf_counter()               # the conventional model needs no global run
        model = conventional_model(problem, settings["density"], settings["imperfection"],
                                   settings["seed"])
        t2 = time.perf_counter()
        result = solve_conventional(model, line, **stepping)
        system = model.system
    t3 = time.perf_counter()
    if resume is not None:                     # the load stepping's clock spans the sessions
        setup, global_seconds = t2 - t1, t1 - t0
        t2 = t3 - result.path.seconds
        t1, t0 = t2 - setup, t2 - setup - global_seconds
        numbers["resumed_from"] = str(resume)
    metrics = result.metrics()
    numbers.update({
        "counts": result.parts.counts(), "unknowns": int(result.parts.ndofs),
        "free_unknowns": int(system.free.size),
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


def _plain(value):
    """numpy scalars and arrays as JSON values."""
    return value.item() if isinstance(value, np.generic) else np.asarray(value).tolist()


def save_case(path: Path, numbers: dict, arrays: dict) -> Path:
    """A solved case as one .npz: its numbers (JSON) and arrays, written atomically."""
    text = json.dumps(numbers, default=_plain)
    with io.atomic_write(path) as tmp, open(tmp, "wb") as fh:
        np.savez_compressed(fh, numbers=np.array(text), **arrays)
    return path


def load_case(path: Path) -> tuple[dict, dict]:
    """(numbers, arrays) of a cached case."""
    with np.load(path, allow_pickle=False) as data:
        return json.loads(str(data["numbers"])), {k: data[k] for k in data.files if k != "numbers"}


def cached_case(settings: dict, cache_dir: Path, solver: str = "auto", progress=None,
                refresh: bool = False, checkpoint: bool = False) -> tuple[dict, dict]:
    """The case from the cache, solved (and cached) if it is not there; with
    ``checkpoint``, the solve writes (and resumes from) <case>.checkpoint.npz beside it."""
    path = cache_path(cache_dir, settings)
    if path.exists() and not refresh:
        return load_case(path)
    numbers, arrays = solve_case(settings, solver, progress,
                                 checkpoint_path(path) if checkpoint else None)
    save_case(path, numbers, arrays)
    return numbers, arrays


# ------------------------------------------------------------------ analysis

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
    """Max |w| [µm] over the region, on its free edges, within EDGE_BAND of them, and in
    the interior further away."""
    p, w, side = arrays["p"], np.abs(arrays["w"]), problem.side
    inside = in_region(p, box)
    distance = np.minimum(side - p[0], side - p[1])
    on_edge = inside & (distance < 1e-6)
    band = inside & (distance < EDGE_BAND)
    interior = inside & ~band
    top = lambda mask: float(w[mask].max() * 1e3) if mask.any() else float("nan")  # noqa: E731
    return {"region": top(inside), "free_edges": top(on_edge), "edge_band": top(band),
            "interior": top(interior)}


def gamma_transfer(local: dict, conventional: dict, problem: CornerMembrane) -> dict | None:
    """How far the u, v prescribed on Gamma (from the global membrane) are from the
    conventional shell's u, v there [µm]: everywhere on Gamma and within EDGE_BAND of
    the free edges (None for cases cached without u, v)."""
    if not ("uv" in local and "uv" in conventional and "gamma" in local):
        return None
    from scipy.spatial import cKDTree
    gamma = local["gamma"]
    points = local["p"][:, gamma]
    distance, index = cKDTree(conventional["p"].T).query(points.T)
    prescribed, shell = local["uv"][:, gamma], conventional["uv"][:, index]
    gap = np.linalg.norm(prescribed - shell, axis=0) * 1e3
    near_edge = np.minimum(problem.side - points[0], problem.side - points[1]) < EDGE_BAND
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
    inner = (s > EDGE_BAND * np.sqrt(2)) & (s < s[-1] - EDGE_BAND * np.sqrt(2))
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
                                   "edge_band_mm": EDGE_BAND},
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


# ------------------------------------------------------------------ figures

def fig04(density, local, conventional, problem) -> plt.Figure:
    """w contours of LMd and CMd over the corner-3 region, one colour scale."""
    (ln, la), (cn, ca) = local, conventional
    box = region_box(ln, problem)
    top = max(np.abs(la["w"]).max(), np.abs(ca["w"][in_region(ca["p"], box)]).max()) * 1e3
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.4), constrained_layout=True)
    for ax, (numbers, arrays), name in zip(axes, (local, conventional), ("LM", "CM")):
        tri = ax.tripcolor(arrays["p"][0], arrays["p"][1], arrays["t"][:3].T, arrays["w"] * 1e3,
                           shading="gouraud", cmap="RdBu_r", vmin=-top, vmax=top)
        ax.plot(*arrays["line"].T, "k--", lw=0.8)
        ax.set_xlim(box[0], problem.side)
        ax.set_ylim(box[1], problem.side)
        ax.set_aspect("equal")
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
        ax.set_title(f"{name}{density}: {numbers['counts']['shell_elements']} shells, "
                     f"{numbers['unknowns']} unknowns")
    fig.colorbar(tri, ax=axes, label="w [µm]", shrink=0.85)
    fig.suptitle(f"Fig. 4: w at corner 3, global/local (GM1 + LM{density}) vs conventional "
                 f"(CM{density}); t = 10 µm, T1 = 22.5 N, T2 = 30 N, LBC1")
    return fig


def fig05(density, local, conventional, comparison) -> plt.Figure:
    """w(s) along AA' of both models; below, the part away from the free-edge bands."""
    (ln, la), (cn, ca) = local, conventional
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), constrained_layout=True)
    s = la["s"]
    inner = (s > EDGE_BAND * np.sqrt(2)) & (s < s[-1] - EDGE_BAND * np.sqrt(2))
    for ax, keep in zip(axes, (np.ones_like(inner), inner)):
        plotting.profile(s[keep], la["w_line"][keep], ax, label=f"global/local GM1 + LM{density}")
        plotting.profile(ca["s"][keep], ca["w_line"][keep], ax, label=f"conventional CM{density}",
                         ls="--")
        if comparison["conventional_sign_along_AA"] < 0:
            plotting.profile(ca["s"][keep], -ca["w_line"][keep], ax,
                             label=f"CM{density} mirrored (-w)", ls=":")
    d, i = comparison["max_height_AA_um"], comparison["max_height_AA_inner_um"]
    axes[0].set_title(f"Fig. 5: w along AA' (d = {density}): max |w| {d['local']:.1f} vs "
                      f"{d['conventional']:.1f} µm ({d['difference_percent']:+.1f} %)")
    axes[1].set_title(f"more than {EDGE_BAND:.0f} mm from the free edges: max |w| {i['local']:.1f} "
                      f"vs {i['conventional']:.1f} µm ({i['difference_percent']:+.1f} %)")
    return fig


def fig05_edges(density, local, conventional, problem) -> plt.Figure:
    """w along the two free edges inside the region, from Gamma to the cut edge."""
    (ln, la), (cn, ca) = local, conventional
    box = region_box(ln, problem)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), constrained_layout=True)
    for ax, edge, label in zip(axes, ("top", "right"), ("x on y = 500 mm", "y on x = 500 mm")):
        for (numbers, arrays), name, ls in zip((local, conventional), ("LM", "CM"), ("-", "--")):
            pos, w = edge_profile(arrays, box, problem, edge)
            ax.plot(pos, w * 1e3, ls, label=f"{name}{density}")
        ax.axvline(box[0], color="0.5", lw=0.8)
        ax.set_xlabel(label)
        ax.set_ylabel("w [µm]")
        ax.set_title(f"{edge} free edge (Γ at {box[0]:.0f} mm)")
        ax.grid(alpha=0.3)
        ax.legend()
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--densities", type=int, nargs="+", default=[2, 3],
                        help="mesh densities d of the LMd/CMd pairs (default 2 3)")
    parser.add_argument("--full", action="store_true", help="add d = 5 (the paper's LM5/CM5)")
    parser.add_argument("--quick", action="store_true", help="d = 1, 2 only (smoke run)")
    parser.add_argument("--out", type=Path, default=HERE, help="output folder (default: here)")
    parser.add_argument("--solver", default="auto", help="linear solver: auto, pardiso, scipy")
    parser.add_argument("--cache", type=Path, default=None,
                        help=f"cache folder of solved cases (default: <out>/{CACHE_NAME})")
    parser.add_argument("--refresh", action="store_true", help="re-solve cached cases")
    parser.add_argument("--quiet", action="store_true", help="no progress table")
    parser.add_argument("--checkpoint", action="store_true",
                        help="write <case>.checkpoint.npz beside each cached case as it solves, "
                             "and resume from it (a long CM5 run can go on in a later session)")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="NAME=VALUE",
                        help="Stabilisation options replacing the defaults for every case, e.g. "
                             "accept_indefinite_below=inf; cached apart, and the outputs get "
                             "the suffix -stabilisation-<hash>")
    parser.add_argument("--region-size", type=float, default=None, metavar="MM",
                        help="the local model on a corner patch of this side [mm] (laid on "
                             "GM1 lines) instead of the region from the wrinkle map; the "
                             "conventional cases are the same; outputs get -region-<MM>mm")
    args = parser.parse_args(argv)
    options = Stabilisation.from_strings(args.stabilisation) if args.stabilisation else None
    suffix = "" if options is None else f"-stabilisation-{options.key()}"
    if args.region_size is not None:
        suffix += f"-region-{args.region_size:.0f}mm"
    densities = [1, 2] if args.quick else sorted(set(args.densities + ([5] if args.full else [])))
    problem = paper_problem()
    cache_dir = args.out / CACHE_NAME if args.cache is None else args.cache
    progress = None if args.quiet else print_progress
    written, pairs = [], []
    for d in densities:
        cases = []
        for kind in KINDS:
            settings = case_settings(kind, d, problem, stabilisation=options,
                                     region_size=args.region_size if kind == "local" else None)
            cached = cache_path(cache_dir, settings).exists() and not args.refresh
            print(f"{'LM' if kind == 'local' else 'CM'}{d}: "
                  f"{'from ' + str(cache_path(cache_dir, settings)) if cached else 'solving'}",
                  flush=True)
            cases.append(cached_case(settings, cache_dir, args.solver, progress, args.refresh,
                                     args.checkpoint))
        local, conventional = cases
        conventional = (conventional[0], conventional_along(local[1], conventional[1]))
        comparison = compare(local, conventional, problem)
        pairs.append({"density": d, "local": local[0], "conventional": conventional[0],
                      "comparison": comparison})
        c = comparison
        print(f"d = {d}: max |w| region LM {c['max_height_region_um']['local']:.2f} / CM "
              f"{c['max_height_region_um']['conventional']:.2f} µm "
              f"({c['max_height_region_um']['difference_percent']:+.2f} %), interior "
              f"{c['max_height_interior_um']['local']:.2f} / "
              f"{c['max_height_interior_um']['conventional']:.2f} µm; unknowns "
              f"{c['unknowns']['local']} / {c['unknowns']['conventional']}; wall time "
              f"{c['wall_time_s']['global_plus_local']:.0f} / "
              f"{c['wall_time_s']['conventional']:.0f} s",
              flush=True)
        written.append(plotting.save_figure(fig04(d, local, conventional, problem),
                                            args.out / f"fig04_d{d}{suffix}.png"))
        written.append(plotting.save_figure(fig05(d, local, conventional, comparison),
                                            args.out / f"fig05_d{d}{suffix}.png"))
        written.append(plotting.save_figure(fig05_edges(d, local, conventional, problem),
                                            args.out / f"fig05_edges_d{d}{suffix}.png"))
    written.append(str(io.save_json(args.out / f"fig04_05{suffix}.json", {
        "figure": "Woo & Jenkins 2006 Figs. 4-5: global/local vs conventional at equal density",
        "paper_difference_percent": PAPER_DIFFERENCE_PERCENT, "problem": problem.as_dict(),
        "region_size_mm": args.region_size,
        "lbc": "LBC1", "imperfection_fraction_of_t": 1e-4, "seed": 0, "pairs": pairs,
        "provenance": io.provenance()})))
    for path in written:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
