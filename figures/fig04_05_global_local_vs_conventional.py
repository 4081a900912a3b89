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
their parameters (:mod:`skwrinkle.studies.pairs`), so re-plotting does not re-solve;
``benchmarks/globallocal.py`` fills the same cache.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.solvers import print_progress  # noqa: E402
from skwrinkle.studies.pairs import (EDGE_WAVE_BAND, KINDS, cache_path, cached_case,  # noqa: E402
                                     case_settings, compare, conventional_along, edge_profile,
                                     in_region, inner_part, paper_problem, region_box)

from pairs import CACHE_NAME, cache_of, stabilisation_of  # noqa: E402

HERE = Path(__file__).parent
PAPER_DIFFERENCE_PERCENT = 3.34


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
    inner = inner_part(s)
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
    axes[1].set_title(f"more than {EDGE_WAVE_BAND:.0f} mm from the free edges: max |w| {i['local']:.1f} "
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
    options, suffix = stabilisation_of(args)
    if args.region_size is not None:
        suffix += f"-region-{args.region_size:.0f}mm"
    densities = [1, 2] if args.quick else sorted(set(args.densities + ([5] if args.full else [])))
    problem = paper_problem()
    cache_dir = cache_of(args)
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
