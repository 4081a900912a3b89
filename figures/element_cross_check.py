"""The element cross-check on the paper's problem: GM1 x LMi at t = 10 um (22.5/30 N) or
2 um (4.5/6 N) with the MITC4 shell beside the DKT shell: the interior max height, the
wrinkle count and wavelength along AA' (away from the free edges), the free-edge flaps
(max |w| in the edge band) and the run time, against the local mesh density; and the
quad element counts of the local meshes beside the triangle counts. Also the
conventional model CMd with either shell (``--conventional``, :mod:`element_conventional`)
and the DKT on P2 in-plane elements (``--p2``, :mod:`element_p2`).

    python figures/element_cross_check.py [--meshes 1 2 3 4 5] [--thickness 10|2]
                                          [--cached-only] [--dkt-from-cache] [--name STEM]
    python figures/element_cross_check.py --conventional 3 [--shells mitc4 dkt] [--solver pardiso]
    python figures/element_cross_check.py --p2 [--meshes 3 4]

MITC4 runs go through the skwrinkle.studies cache (figures/_cache), one at a time. The
DKT numbers are read from figures/fig06_07.json (the same cases: GM1, LocalOptions()
at each LMi), unless --dkt-from-cache, which takes (or solves) them through the cache
as well, profiles included. CMd and P2 cases have caches of their own beside it, with a
load-stepping checkpoint a re-run resumes from. Writes <name>.png and <name>.json
(<name>_CM<d>.json, <name>_P2.json) next to this script (or --out); the default name is
that of the committed LM1-LM4 files, so give a new --name for new runs.
"""
from __future__ import annotations

import argparse
import json
from dataclasses import replace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import plotting, studies  # noqa: E402
from skwrinkle.globallocal import LocalOptions  # noqa: E402
from skwrinkle.meshes import LOCAL_DENSITIES, triangulated  # noqa: E402

from common import (EDGE_BAND, HERE, PAPER_LOADS, add_common_options, fmt, interior,  # noqa: E402
                    metrics, problem, run, save_results)

SHELLS = ("dkt", "mitc4")
COMPARED = ("interior_max_height_um", "AA_interior_max_height_um", "AA_interior_count",
            "AA_interior_wavelength_mm", "edge_band_max_height_um", "wall_time_s")


def committed_dkt(thickness: int, meshes) -> dict:
    """The DKT metrics of fig06_07.json by mesh label (the same cases)."""
    path = HERE / "fig06_07.json"
    rows = json.loads(path.read_text())["results"].get(f"{thickness}um", []) if path.exists() else []
    wanted = {f"LM{i}" for i in meshes}
    return {m["label"]: m for m in rows if m["label"] in wanted}


def cases_for(shell: str, thickness: int, meshes) -> list:
    cases = studies.mesh_convergence(problem(thickness), meshes, LocalOptions(shell=shell))
    return [replace(c, label=f"{c.label} {shell.upper()}") for c in cases]


def draw(numbers: dict, profiles: dict, thickness: int, out, name: str) -> str:
    fig, axs = plt.subplots(2, 2, figsize=(12, 8), constrained_layout=True)
    T1, T2 = PAPER_LOADS[thickness]
    for shell, style, colour in zip(SHELLS, ("o-", "s--"), ("C0", "C1")):
        rows = [r for r in numbers if r.get(shell)]
        d = [r["density"] for r in rows]
        axs[0, 0].plot(d, [r[shell]["interior_max_height_um"] for r in rows], style, color=colour,
                       label=f"{shell.upper()}: region less {EDGE_BAND:g} mm edge band")
        axs[0, 0].plot(d, [r[shell]["edge_band_max_height_um"] for r in rows], style, alpha=0.35,
                       color=colour, label=f"{shell.upper()}: free-edge band (flaps)")
        axs[0, 1].plot(d, [r[shell]["AA_interior_wavelength_mm"] for r in rows], style,
                       color=colour, label=f"{shell.upper()} wavelength along AA'")
        axs[1, 0].plot([r[shell]["unknowns"] for r in rows], [r[shell]["wall_time_s"] for r in rows],
                       style, color=colour, label=shell.upper())
    if thickness == 10:
        axs[0, 0].axhline(24.1, color="k", lw=0.8, ls=":", label="paper (S4R5): 24.1 µm")
    axs[0, 0].set_yscale("log")
    axs[0, 0].set_ylabel("max |w| [µm]")
    axs[0, 1].set_ylabel("wavelength along AA' [mm]")
    for ax in axs[0]:
        ax.set_xticks(LOCAL_DENSITIES[:max(r["density"] for r in numbers) + 1])
        ax.set_xlabel("local mesh density (LMi: element size 6.94/density mm)")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    axs[0, 0].set_title(f"t = {thickness} µm, T1 = {T1:g} N, T2 = {T2:g} N: GM1 × LMi, DKT and MITC4",
                        fontsize=9)
    axs[1, 0].set_xscale("log")
    axs[1, 0].set_yscale("log")
    axs[1, 0].set_xlabel("unknowns")
    axs[1, 0].set_ylabel("local solve wall time [s] (shared machine)")
    axs[1, 0].grid(alpha=0.3, which="both")
    axs[1, 0].legend(fontsize=7)
    ax = axs[1, 1]
    for label, (s, w) in profiles.items():
        ax.plot(s, w, lw=1, label=label)
    ax.set_xlabel("s along AA' [mm]")
    ax.set_ylabel("w [µm]")
    ax.set_title(f"w along AA' (free-edge bands of {EDGE_BAND:g} mm left out)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return plotting.save_figure(fig, out / f"{name}.png")


def conventional(args):
    """CMd with each of ``args.shells``, beside the committed DKT CMd of Figs. 4-5."""
    from skwrinkle.solvers import print_progress

    from element_conventional import (cached_conventional, conventional_metrics,
                                      conventional_settings, heights_line)

    for d in args.conventional:
        document = {"edge_band_mm": EDGE_BAND, "density": d, "results": {}}
        for t in (int(t) for t in args.thickness):
            rows = []
            for shell in args.shells:
                stabilisation = studies.stabilisation_for(args.stabilisation, t, f"CM{d}")
                found = cached_conventional(conventional_settings(t, d, shell, stabilisation),
                                            args.cache,
                                            args.solver, print_progress if args.progress else None,
                                            args.cached_only)
                if found is None:
                    continue
                row = conventional_metrics(*found)
                rows.append(row)
                print(f"CM{d} {shell} t = {t} µm: " + heights_line(row), flush=True)
            document["results"][f"{t}um"] = rows
        print("wrote", save_results(args.out / f"{args.name}_CM{d}.json", document))


def in_plane_p2(args):
    """GM1 x LMi with the DKT on P2 in-plane elements, beside the committed P1 DKT rows."""
    from skwrinkle.solvers import print_progress

    from element_conventional import heights_line
    from element_p2 import cached_in_plane, in_plane_metrics, in_plane_settings

    meshes = args.meshes or [3, 4]
    document = {"edge_band_mm": EDGE_BAND, "meshes": meshes, "results": {}}
    for t in (int(t) for t in args.thickness):
        p1 = committed_dkt(t, meshes)
        rows = []
        for i in meshes:
            label = f"LM{i}"
            stabilisation = studies.stabilisation_for(args.stabilisation, t, label)
            found = cached_in_plane(in_plane_settings(t, LOCAL_DENSITIES[i - 1], "P2", stabilisation),
                                    args.cache, args.solver,
                                    print_progress if args.progress else None, args.cached_only)
            if found is None:
                continue
            row = {"mesh": label, "dkt_p2": in_plane_metrics(*found)}
            if label in p1:
                row["dkt_p1"] = {**p1[label], "source": "figures/fig06_07.json"}
            rows.append(row)
            m = row["dkt_p2"]
            print(f"{label} DKT P2 t = {t} µm: " + heights_line(m), flush=True)
        document["results"][f"{t}um"] = rows
    print("wrote", save_results(args.out / f"{args.name}_P2.json", document))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_common_options(parser, "LM1-LM2", "LM1-LM9")
    parser.set_defaults(thickness=[10])
    parser.add_argument("--meshes", type=int, nargs="+", default=None,
                        help="LM indices 1..9 (overrides --quick/--full)")
    parser.add_argument("--conventional", type=int, nargs="+", default=None, metavar="D",
                        help="solve the conventional models CMd instead of GM1 x LMi, "
                             "with the --shells given (written to <name>_CM<d>.json)")
    parser.add_argument("--p2", action="store_true",
                        help="solve GM1 x LMi (--meshes) with the DKT on P2 in-plane elements "
                             "instead (written to <name>_P2.json), beside the committed P1 DKT "
                             "and MITC4 numbers")
    parser.add_argument("--shells", nargs="+", choices=SHELLS, default=["mitc4"],
                        help="the shell families of --conventional")
    parser.add_argument("--solver", default="auto", help="linear solver of --conventional")
    parser.add_argument("--name", default="element_cross_check",
                        help="stem of the JSON and PNG written (the committed ones are "
                             "element_cross_check*.json: choose a new stem for new runs)")
    parser.add_argument("--dkt-from-cache", action="store_true",
                        help="take the DKT cases from (or solve them into) the cache, not "
                             "from fig06_07.json")
    args = parser.parse_args(argv)
    if args.conventional:
        return conventional(args)
    if args.p2:
        return in_plane_p2(args)
    meshes = args.meshes or ([1, 2] if args.quick else list(range(1, 10)) if args.full
                             else [1, 2, 3, 4, 5])
    document = {"edge_band_mm": EDGE_BAND, "meshes": meshes, "results": {}}
    for t in (int(t) for t in args.thickness):
        results = {"mitc4": [r for r in run(cases_for("mitc4", t, meshes), args) if r is not None]}
        if args.dkt_from_cache:
            results["dkt"] = [r for r in run(cases_for("dkt", t, meshes), args) if r is not None]
        by_label = {shell: {r.case.label.split()[0]: r for r in rs} for shell, rs in results.items()}
        dkt_committed = {} if args.dkt_from_cache else committed_dkt(t, meshes)
        rows, profiles = [], {}
        for i in meshes:
            label = f"LM{i}"
            row = {"mesh": label, "density": LOCAL_DENSITIES[i - 1]}
            for shell in SHELLS:
                r = by_label.get(shell, {}).get(label)
                if r is not None:
                    row[shell] = metrics(r)
                    row[shell]["elements_kind"] = "quad" if r.triangles.shape[0] == 4 else "tri"
                    _, on_line = interior(r)
                    profiles[f"{label} {shell.upper()}"] = (r.s[on_line],
                                                            np.asarray(r.w_line)[on_line] * 1e3)
                elif shell == "dkt" and label in dkt_committed:
                    row["dkt"] = {**dkt_committed[label], "source": "figures/fig06_07.json"}
            if row.get("dkt") and row.get("mitc4"):
                row["mitc4_over_dkt"] = {k: row["mitc4"][k] / row["dkt"][k] for k in COMPARED
                                         if row["dkt"].get(k)}
            if len(row) > 2:
                rows.append(row)
        print(f"t = {t} µm")
        for row in rows:
            for shell in SHELLS:
                if row.get(shell):
                    print(f"  {shell:>5}: " + fmt(row[shell]) +
                          f"  edge band {row[shell]['edge_band_max_height_um']:.1f} µm, "
                          f"{row[shell]['wall_time_s']:.0f} s")
        document["results"][f"{t}um"] = rows
        if rows:
            print("wrote", draw(rows, profiles, t, args.out, args.name))
        finest = by_label["mitc4"].get(f"LM{max(meshes)}")
        if finest is not None:              # a quick look at the finest MITC4 run's contour
            fig, ax = plt.subplots(figsize=(6, 5), constrained_layout=True)
            mesh_t = finest.triangles if finest.triangles.shape[0] == 3 else None
            if mesh_t is None:
                from skfem import MeshQuad1
                mesh_t = triangulated(MeshQuad1(finest.points, finest.triangles)).t
            inside, _ = interior(finest)
            w = np.asarray(finest.w) * 1e3
            top = float(np.abs(w[inside]).max())
            tri = ax.tripcolor(finest.points[0], finest.points[1], mesh_t.T, w, shading="gouraud",
                               cmap="RdBu_r", vmin=-top, vmax=top, rasterized=True)
            fig.colorbar(tri, ax=ax, label="w [µm]", extend="both")
            ax.set_aspect("equal")
            ax.set_title(f"{finest.case.label}, t = {t} µm (scale: the interior)", fontsize=9)
            print("wrote", plotting.save_figure(fig, args.out / f"{args.name}_contour_{t}um.png"))
    print("wrote", save_results(args.out / f"{args.name}.json", document))


if __name__ == "__main__":
    main()
