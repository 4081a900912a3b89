"""Fig. 1b: the local region at corner 3 picked from the global wrinkle map, its interior
boundary split into taut (Gamma_T) and wrinkled (Gamma_W) segments, and the line AA'.

    python figures/fig01b_local_boundaries.py [--quick]

Writes fig01b_local_boundaries.png and fig01b.json next to this script.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt

from skwrinkle import io, plotting
from skwrinkle.boundaries import local_boundary, region_from_wrinkles
from skwrinkle.problems.corner import CornerMembrane, solve_global

HERE = Path(__file__).parent


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="(same size: GM1 is quick)")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    result = solve_global(CornerMembrane(), max_iter=30)
    region = region_from_wrinkles(result, corner=3)
    boundary = local_boundary(region, result.membrane.element_class, density=1)
    fig, ax = plt.subplots(figsize=(7, 7), constrained_layout=True)
    plotting.local_boundaries(result.membrane, boundary, ax, region.aa_line())
    ax.set_title(f"local region: {region.size:.1f} mm patch at corner 3 "
                 f"({len(region.elements)} GM1 elements)", pad=28)
    plotting.save_figure(fig, args.out / "fig01b_local_boundaries.png")
    io.save_json(args.out / "fig01b.json", {
        "patch_side_mm": region.size, "global_elements": len(region.elements),
        "gamma_length_mm": boundary.length,
        "segments": [{"name": n, "kind": k, "s_start_mm": a, "s_end_mm": b}
                     for n, k, a, b in boundary.segments]})
    for n, k, a, b in boundary.segments:
        print(f"{n:12s} {k:9s} s = {a:6.1f} .. {b:6.1f} mm")


if __name__ == "__main__":
    main()
