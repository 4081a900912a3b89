"""Fig. 3: example meshes, a) the global mesh GM1 and b) the local mesh LM3 of the corner-3
region (paper: 5,092 membrane elements in GM1, 5,502 shells in LM3).

    python figures/fig03_meshes.py [--quick]

Writes fig03_meshes.png next to this script.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.collections import PolyCollection

from skwrinkle import meshes, plotting

HERE = Path(__file__).parent


def draw(mesh, ax, title):
    ax.add_collection(PolyCollection(plotting.element_polygons(mesh), facecolors="none",
                                     edgecolors="k", linewidths=0.15))
    ax.autoscale_view()
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="(same size: meshes are quick)")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    gm1 = meshes.global_mesh(1, "quad")
    lm3 = meshes.paper_local_mesh(3, "quad")
    fig, axs = plt.subplots(1, 2, figsize=(12, 6), constrained_layout=True)
    draw(gm1, axs[0], f"a) GM1: {gm1.nelements} membrane elements (paper 5,092)")
    draw(lm3, axs[1], f"b) LM3: {lm3.nelements} quadrilaterals (paper 5,502 shells);"
                      f" the DKT shell splits each in two")
    plotting.save_figure(fig, args.out / "fig03_meshes.png", dpi=200)
    print(f"GM1 {gm1.nelements} elements, LM3 {lm3.nelements} elements")


if __name__ == "__main__":
    main()
