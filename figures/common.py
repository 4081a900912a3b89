"""What the study scripts of Figs. 6-14 share: the paper's two membranes, the command
line options, the run of a study through the :mod:`skwrinkle.studies` cache, and the
wrinkle metrics and pictures away from the membrane's free edges.

The scripts run as ``python figures/<script>.py``, so this folder is on ``sys.path``
and they ``import common``.
"""
from __future__ import annotations

import concurrent.futures as cf
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from skwrinkle import io, plotting, studies
from skwrinkle.globallocal import EDGE_BAND
from skwrinkle.postprocess import wrinkle_metrics
from skwrinkle.problems.corner import CornerMembrane

HERE = Path(__file__).parent
CACHE = HERE / "_cache"
PAPER_LOADS = {10: (22.5, 30.0), 2: (4.5, 6.0)}


def problem(thickness_um: float, T1: float | None = None, T2: float | None = None):
    """The corner-loaded membrane at 10 um (22.5/30 N) or 2 um (4.5/6 N), other loads
    if given."""
    if thickness_um not in (10, 2):
        raise ValueError(f"thickness {thickness_um} um: choose 10 or 2")
    base = CornerMembrane() if thickness_um == 10 else CornerMembrane.thin()
    changes = {k: v for k, v in (("T1", T1), ("T2", T2)) if v is not None}
    return replace(base, **changes) if changes else base


def add_common_options(parser, quick_help: str, full_help: str):
    size = parser.add_mutually_exclusive_group()
    size.add_argument("--quick", action="store_true", help=quick_help)
    size.add_argument("--full", action="store_true", help=full_help)
    parser.add_argument("--thickness", type=float, nargs="+", default=[10, 2],
                        choices=[10, 2], help="membrane thicknesses [um] (default: both)")
    parser.add_argument("--out", type=Path, default=HERE, help="folder for the PNG and JSON")
    parser.add_argument("--cache", type=Path, default=CACHE, help="result cache folder")
    parser.add_argument("--workers", type=int, default=1,
                        help="cases solved at once (default 1: one heavy job at a time)")
    parser.add_argument("--cached-only", action="store_true",
                        help="plot the cases already in the cache, solve nothing")
    parser.add_argument("--progress", action="store_true", help="print the load-stepping table")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="[Tum[/LMi]:]NAME=VALUE",
                        help="Stabilisation options replacing the defaults (cached apart), "
                             "e.g. gradient_length=2 energy_extrapolation=linear; prefixed "
                             "with a thickness (2um:gradient_length=2) for that one only, "
                             "or with a thickness and a mesh (10um/LM9:...) for one case")


def add_density_option(parser):
    """``--density``: the local mesh density, overriding --quick (1), --full (12) and the
    default (5, LM5); read it with :func:`density`."""
    parser.add_argument("--density", type=int, default=None,
                        help="local mesh density (overrides --quick/--full)")


def density(args) -> int:
    """The local mesh density that ``--density``, ``--quick`` and ``--full`` ask for."""
    return args.density or (1 if args.quick else 12 if args.full else 5)


def save_results(path: Path, document: dict) -> Path:
    """Write a figure's JSON; the ``results`` of thicknesses this run did not compute
    are kept from the file already there (one thickness can be re-run on its own)."""
    path = Path(path)
    if path.exists():
        earlier = json.loads(path.read_text()).get("results", {})
        document = {**document, "results": {**earlier, **document["results"]}}
    return io.save_json(path, document)


def run(cases, args) -> list:
    """Results of ``cases`` through the skwrinkle.studies cache, each with the
    ``--stabilisation`` options for its thickness and mesh (None for a case skipped by
    ``--cached-only`` or failed), solved one at a time in this process (``--workers``
    > 1: that many processes)."""
    from skwrinkle.solvers import print_progress

    cases = [replace(case, stabilisation=studies.stabilisation_for(
        args.stabilisation, round(1e3 * case.problem.thickness, 6), case.label))
        for case in cases]
    serial = args.workers <= 1
    executor = studies.InlineExecutor() if serial else cf.ProcessPoolExecutor(args.workers)
    with executor:
        return studies.run_study(cases, args.cache, executor,
                                 stepping_progress=print_progress if serial and args.progress
                                 else None,
                                 cached_only=args.cached_only, skip_failed=True)


def aa_points(r) -> np.ndarray:
    """The AA' sample points (2, n) of a corner-3 result, from its region size."""
    region = r.summary["local_region"]
    side = r.case.problem.side
    if region["corner"] != 3:
        raise ValueError("the study scripts draw corner 3 only")
    a, b = np.array([side - region["size_mm"], side]), np.array([side, side - region["size_mm"]])
    t = r.s / r.s[-1]
    return a[:, None] + np.outer(b - a, t)


def edge_distance(points, side: float) -> np.ndarray:
    """Distance [mm] of points (2, n) from the free edges x = side and y = side."""
    return np.minimum(side - points[0], side - points[1])


def interior(r, band: float = EDGE_BAND):
    """(vertex mask, AA' mask) of the points farther than ``band`` from the free edges."""
    side = r.case.problem.side
    return edge_distance(r.points, side) > band, edge_distance(aa_points(r), side) > band


def metrics(r, band: float = EDGE_BAND) -> dict:
    """Wrinkle numbers of a result [um, mm]: over the whole local region (as
    skwrinkle reports them), away from the free edges, and along AA' away from them."""
    inside, on_line = interior(r, band)
    w = np.asarray(r.w) * 1e3
    s, wl = r.s[on_line], np.asarray(r.w_line)[on_line] * 1e3
    m = wrinkle_metrics(s, wl, 0.1)
    far = np.flatnonzero(inside)
    k = far[np.argmax(np.abs(w[far]))]
    return {"label": r.case.label, "density": r.case.options.density,
            "lbc": r.case.options.lbc, "thickness_um": r.case.problem.thickness * 1e3,
            "T1_N": r.case.problem.T1, "T2_N": r.case.problem.T2,
            "unknowns": r.summary["local"]["counts"]["dofs"],
            "shell_elements": r.summary["local"]["counts"]["shell_elements"],
            "region_w_max_um": float(w.max()), "region_w_min_um": float(w.min()),
            "interior_w_max_um": float(w[inside].max()), "interior_w_min_um": float(w[inside].min()),
            "interior_max_height_um": float(np.abs(w[inside]).max()),
            "interior_max_at_mm": [float(r.points[0, k]), float(r.points[1, k])],
            "edge_band_max_height_um": float(np.abs(w[~inside]).max()),
            "AA_interior_max_height_um": m.max_height, "AA_interior_count": m.count,
            "AA_interior_wavelength_mm": m.wavelength,
            "AA_interior_s_range_mm": [float(s[0]), float(s[-1])],
            "newton_iterations": r.summary["local"]["newton"]["iterations"],
            "stable": r.summary["local"]["stable"],
            "static_equilibrium": r.summary["local"].get("static_equilibrium"),
            "kept_damping": (r.summary["local"].get("stabilised") or {}).get("damping"),
            "damping_given": (r.summary["local"].get("damping_fallback") or {}).get("damping_factor"),
            "stabilisation_given": r.summary["local"].get("stabilisation_given"),
            "library_commit": (r.summary.get("library") or {}).get("commit"),
            "wall_time_s": r.summary["local"]["wall_time_s"]}


def contour(ax, r, vmax: float | None = None, title: str = "", band: float = EDGE_BAND):
    """w [um] over the local mesh, the colour scale set by the interior (values beyond
    it, in the free-edge band, saturate) unless ``vmax`` is given."""
    inside, _ = interior(r, band)
    w = np.asarray(r.w) * 1e3
    top = vmax if vmax is not None else float(np.abs(w[inside]).max())
    triangles = plotting.triangles_of(r.triangles).T
    tri = ax.tripcolor(r.points[0], r.points[1], triangles, w, shading="gouraud",
                       cmap="RdBu_r", vmin=-top, vmax=top, rasterized=True)
    side = r.case.problem.side
    x0 = side - r.summary["local_region"]["size_mm"]
    ax.plot([x0, side - band, side - band], [side - band, side - band, x0], "k:", lw=0.6)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.figure.colorbar(tri, ax=ax, label="w [µm]", shrink=0.8, extend="both")
    return ax


def profiles(ax, results, band: float = EDGE_BAND, zoom=None):
    """w along AA' of several results, the y range set by the interior part; the
    free-edge bands are shaded."""
    top = 0.0
    for r in results:
        _, on_line = interior(r, band)
        ax.plot(r.s, np.asarray(r.w_line) * 1e3, lw=1, label=r.case.label)
        seg = on_line if zoom is None else on_line & (r.s >= zoom[0]) & (r.s <= zoom[1])
        top = max(top, float(np.abs(np.asarray(r.w_line)[seg]).max() * 1e3))
    r = results[0]
    _, on_line = interior(r, band)
    s_in = r.s[on_line]
    ax.axvspan(r.s[0], s_in[0], color="0.85", lw=0)
    ax.axvspan(s_in[-1], r.s[-1], color="0.85", lw=0)
    ax.set_ylim(-1.25 * top, 1.25 * top)
    if zoom is not None:
        ax.set_xlim(*zoom)
    else:
        ax.set_xlim(r.s[0], r.s[-1])
    ax.set_xlabel("s along AA' [mm]")
    ax.set_ylabel("w [µm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=3)
    return ax


def fmt(m: dict) -> str:
    """One line of a result's metrics (:func:`metrics`)."""
    return (f"{m['label']:>24s}  {m['unknowns']:7d} dofs  interior w {m['interior_w_max_um']:+8.3f}"
            f" / {m['interior_w_min_um']:+8.3f} µm  AA' {m['AA_interior_max_height_um']:7.3f} µm, "
            f"{m['AA_interior_count']:2d} lobes, λ {m['AA_interior_wavelength_mm']:6.2f} mm  "
            f"region {m['region_w_min_um']:+8.2f} .. {m['region_w_max_um']:+7.2f} µm"
            + ("" if m["static_equilibrium"] is not False else
               f"  [stabilised, c = {m['kept_damping']:.2e} kept]"))
