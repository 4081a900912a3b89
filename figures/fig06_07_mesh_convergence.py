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
"""
from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from skwrinkle import plotting, studies  # noqa: E402
from skwrinkle.globallocal import LocalOptions  # noqa: E402
from skwrinkle.meshes import LOCAL_DENSITIES  # noqa: E402

from common import (EDGE_BAND, PAPER_LOADS, add_common_options, contour, fmt,  # noqa: E402
                    metrics, problem, profiles, run, save_results)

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
