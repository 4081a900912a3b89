"""Fig. 1a: the global wrinkle map of the corner-loaded membrane, and how the wrinkled
area of each corner converges with the global mesh density k (GM1..GM5).

    python figures/fig01a_wrinkle_map.py [--quick] [--densities 1 2 3 4 5]

Writes next to this script: fig01a_wrinkle_map.png (paper load, GM1, as in the paper),
fig01a_reduced_load.png (T2 = 3 N), fig01a_area_convergence.png and fig01a.json.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import io, plotting
from skwrinkle.problems.corner import CornerMembrane, solve_global

HERE = Path(__file__).parent


def wrinkle_map_figure(result, title):
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    plotting.wrinkle_map(result.membrane, ax)
    ax.set_title(title, pad=28)
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="GM1 and GM2 only")
    parser.add_argument("--densities", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    densities = [1, 2] if args.quick else args.densities

    rows = []
    for k in densities:
        t0 = time.perf_counter()
        result = solve_global(CornerMembrane(density=k), max_iter=30)
        areas = result.wrinkled_area_by_corner()
        rows.append({"density": k, "elements": result.membrane.mesh.nelements,
                     "wrinkled_area_mm2": areas, "newton_iterations": result.path.newton_iterations,
                     "seconds": time.perf_counter() - t0})
        print(f"GM{k}: {rows[-1]['elements']} elements, wrinkled area "
              + ", ".join(f"{c} {a:.0f}" for c, a in areas.items())
              + f" mm^2 ({rows[-1]['seconds']:.1f} s)", flush=True)
        if k == 1:
            plotting.save_figure(wrinkle_map_figure(
                result, "GM1: t = 10 µm, T1 = 22.5 N, T2 = 30 N"), args.out / "fig01a_wrinkle_map.png")

    reduced = solve_global(CornerMembrane(T2=3.0), max_iter=30)
    plotting.save_figure(wrinkle_map_figure(reduced, "GM1: t = 10 µm, T1 = 22.5 N, T2 = 3 N"),
                         args.out / "fig01a_reduced_load.png")

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    k = np.array([r["density"] for r in rows])
    for c in ("corner1", "corner2", "corner3", "corner4"):
        ax.plot(k, [r["wrinkled_area_mm2"][c] for r in rows], "o-", label=c)
    ax.set_xlabel("global mesh density k (element size 7/k mm)")
    ax.set_ylabel("wrinkled area [mm²]")
    ax.set_xticks(k)
    ax.legend()
    plotting.save_figure(fig, args.out / "fig01a_area_convergence.png")
    io.save_json(args.out / "fig01a.json", {
        "paper_load": rows,
        "reduced_load": {"T2": 3.0, "wrinkled_area_mm2": reduced.wrinkled_area_by_corner()},
        "provenance": io.provenance()})
    print(f"wrote {args.out / 'fig01a_wrinkle_map.png'} and friends")


if __name__ == "__main__":
    main()
