"""Fig. 8: the three local boundary conditions on the corner-3 region: where on the
interior boundary Gamma w = 0 (LBC1: on Gamma_T; LBC2: only on the short middle
portion Gamma_1; LBC3: on all of Gamma). u, v come from the global solution on all of
Gamma and the rotations are free in all three.

    python figures/fig08_local_boundary_conditions.py [--quick]

Writes fig08_local_boundary_conditions.png and fig08.json next to this script.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.boundaries import LBCS, local_boundary, region_from_wrinkles, w_supports  # noqa: E402
from skwrinkle.problems.corner import CornerMembrane, solve_global  # noqa: E402

HERE = Path(__file__).parent
WHAT = {"LBC1": "w = 0 on Γ_T, free on Γ_W", "LBC2": "w = 0 only on Γ_1 (middle 10 % of Γ)",
        "LBC3": "w = 0 on all of Γ"}


def segments(mesh, facets):
    return mesh.p[:, mesh.facets[:, facets]].transpose(2, 1, 0)


def draw(ax, membrane, boundary, lbc, line):
    mesh = boundary.mesh
    plotting.wrinkle_map(membrane, ax, legend=False)
    supported = np.zeros(mesh.nvertices, bool)
    supported[w_supports(boundary, lbc)] = True
    chain = boundary.chain
    fixed = supported[chain[:-1]] & supported[chain[1:]]
    pts = mesh.p[:, chain]
    seg = np.stack([pts[:, :-1].T, pts[:, 1:].T], axis=1)
    ax.add_collection(LineCollection(seg[fixed], colors="k", linewidths=4))
    ax.add_collection(LineCollection(seg[~fixed], colors="#d7191c", linewidths=2,
                                     linestyles=(0, (3, 2))))
    for name, style in (("cut3", dict(color="#1a9641", lw=5)),):
        for s in segments(mesh, mesh.boundaries[name]):
            ax.plot(*s.T, **style)
    free = [n for n in ("top", "right") if n in mesh.boundaries]
    for n in free:
        ax.add_collection(LineCollection(segments(mesh, mesh.boundaries[n]), colors="0.4",
                                         linewidths=1.5))
    ax.plot(*np.array([line.start, line.end]).T, "k--", lw=0.8)
    ax.annotate("A", line.start, textcoords="offset points", xytext=(-4, 6))
    ax.annotate("A'", line.end, textcoords="offset points", xytext=(6, -4))
    if lbc == "LBC2":
        g1 = mesh.p[:, boundary.nodes("gamma1")]
        ax.annotate("Γ_1", g1.mean(axis=1), textcoords="offset points", xytext=(-28, -18))
    lo, hi = mesh.p.min(axis=1), mesh.p.max(axis=1)
    pad = 0.08 * (hi - lo).max()
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_title(f"{lbc}: {WHAT[lbc]}", fontsize=9)
    n = int(supported[chain].sum())
    return {"lbc": lbc, "w_zero_nodes_on_gamma": n, "gamma_nodes": int(len(chain)),
            "w_zero_length_mm": float(np.linalg.norm(np.diff(pts, axis=1), axis=0)[fixed].sum())}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="(same size: GM1 is quick)")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    result = solve_global(CornerMembrane(), max_iter=30)
    region = region_from_wrinkles(result, corner=3)
    boundary = local_boundary(region, result.membrane.element_class, density=1)
    line = region.aa_line()
    fig, axs = plt.subplots(1, 3, figsize=(15, 5.4), constrained_layout=True)
    rows = [draw(ax, result.membrane, boundary, lbc, line) for ax, lbc in zip(axs, LBCS)]
    handles = [Line2D([], [], color="k", lw=4, label="w = 0 on Γ"),
               Line2D([], [], color="#d7191c", lw=2, ls=(0, (3, 2)), label="w free on Γ"),
               Line2D([], [], color="#1a9641", lw=5, label="pin (cut edge 3), cable, tip load"),
               Line2D([], [], color="0.4", lw=1.5, label="free membrane edges"),
               Line2D([], [], color="k", lw=0.8, ls="--", label="AA'")]
    fig.legend(handles=handles, loc="outside lower center", ncol=5, frameon=False)
    fig.suptitle("Local boundary conditions on the corner-3 region (t = 10 µm, T1 = 22.5 N, "
                 "T2 = 30 N; GM1 wrinkle map underneath: grey taut, orange partly wrinkled, "
                 "red wrinkled); u, v from the global solution and free rotations on all of Γ",
                 fontsize=9)
    plotting.save_figure(fig, args.out / "fig08_local_boundary_conditions.png", dpi=110)
    data = {"patch_side_mm": region.size, "gamma_length_mm": boundary.length,
            "segments": [list(s) for s in boundary.segments], "lbc": rows}
    io.save_json(args.out / "fig08.json", data)
    for r in rows:
        print(f"{r['lbc']}: w = 0 on {r['w_zero_nodes_on_gamma']} of {r['gamma_nodes']} Γ nodes "
              f"({r['w_zero_length_mm']:.1f} of {boundary.length:.1f} mm)")


if __name__ == "__main__":
    main()
