"""Figs. 4-5 follow-up: where the global membrane's u, v on Gamma depart from the
conventional shell's, and why (figures/README.md, *Global/local against conventional*).

LMd driven by CMd's u, v on Gamma matches CMd, driven by the global membrane's it is
taller (fig04_05_gamma_from_conventional.py; the numbers are in figures/README.md): the
difference is the boundary data. This script measures that data's departure for other
global models:

* ``paper``: the global membrane at the paper's scale (t = 10 um, T2 = 30 N) for GM1-GM3
  with quadrilaterals, the wrinkling penalty P = 1e-2, 1e-3 (ours), 1e-4, and P1
  triangles on the conventional model's own mesh (the shell's in-plane element, so that
  only the physics differs), each against CM5 on the LM5 Gamma: largest and rms gap,
  how much Gamma stretches, the gap at its two free-edge ends, and the gap along the
  free edge y = 500 mm; and CM5's principal membrane forces where the global membrane is
  wrinkled (from CM5's checkpoint). Needs CM5 in the cache of
  fig04_05_global_local_vs_conventional.py (``--stabilisation`` as it was solved with).
* ``small``: the small membrane of tests/test_globallocal.py at t = 20, 10, 5 um with
  the loads scaled with t (the same stresses): the global membrane with P1 triangles
  on CMd's mesh against CMd itself, over corner 3's quadrant and its free edge. If the
  gap is the shell's bending stiffness (wrinkles of finite wavelength near Gamma and
  the free edges) it shrinks with t; a discretisation gap would not.

    python figures/gamma_gap_sources.py [--part paper small] [--density 3]
                                        [--stabilisation NAME=VALUE ...]
                                        [--cache DIR] [--out DIR]

Writes gamma_gap_sources[-stabilisation-<hash>].json next to this script (or into
--out).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import time

import numpy as np
from matplotlib.tri import LinearTriInterpolator, Triangulation
from scipy.spatial import cKDTree

from skwrinkle import io
from skwrinkle.boundaries import corner_patch
from skwrinkle.globallocal import LocalOptions, conventional_model, local_model, solve_conventional
from skwrinkle.materials import WRINKLED, principal
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.solvers import linear_solver
from skwrinkle.studies.pairs import checkpoint_path, paper_problem

import pairs
from pairs import CACHE, solved

#: the small membrane of tests/test_globallocal.py (20 um, 100 mm)
SMALL = CornerMembrane.small_wrinkling()
#: (label, changes to the paper's problem) of the global models compared with CM5
GLOBAL_VARIANTS = (("GM1, P = 1e-3", {}), ("GM1, P = 1e-2", {"penalty": 1e-2}),
                   ("GM1, P = 1e-4", {"penalty": 1e-4}), ("GM2", {"density": 2}),
                   ("GM3", {"density": 3}), ("GM3, P1 triangles", {"density": 3, "element": "tri"}),
                   ("GM5, P1 triangles (CM5's mesh)", {"density": 5, "element": "tri"}))
FREE_EDGE_X = (200.0, 250.0, 300.0, 350.0, 400.0, 450.0)


def stretch(points, uv) -> float:
    """How much the polyline ``points`` lengthens under ``uv`` (first order) [mm]."""
    tangent = np.diff(points, axis=1)
    tangent /= np.linalg.norm(tangent, axis=0)
    return float(np.sum(np.diff(uv, axis=1) * tangent))


def paper_scale(stabilisation, solver, cache=CACHE) -> dict:
    """The global variants against CM5 on the LM5 Gamma and the free edge y = side."""
    problem = paper_problem()
    path, (_, cm) = solved("conventional", 5, stabilisation, cache, hint=" --full")
    shell = Triangulation(*cm["p"], cm["t"][:3].T)
    interpolators = [LinearTriInterpolator(shell, c) for c in cm["uv"]]
    at = lambda points: np.vstack([f(*points).filled(np.nan) for f in interpolators])  # noqa: E731
    gm1 = solve_global(problem, max_iter=30, solver=solver)
    boundary = local_model(gm1, LocalOptions(density=5)).boundary
    gamma = boundary.mesh.p[:, boundary.chain]
    edge = np.vstack([FREE_EDGE_X, np.full(len(FREE_EDGE_X), problem.side - 1e-3)])
    shell_gamma, shell_edge = at(gamma), at(edge)
    rows = []
    for label, changes in GLOBAL_VARIANTS:
        t0 = time.perf_counter()
        result = gm1 if not changes else solve_global(dataclasses.replace(problem, **changes),
                                                      max_iter=40, solver=solver)
        uv = result.membrane.displacement_at(gamma)
        gap = (uv - shell_gamma) * 1e3
        norm = np.linalg.norm(gap, axis=0)
        edge_gap = (result.membrane.displacement_at(edge) - shell_edge)[0] * 1e3
        rows.append({"global": label, "seconds": time.perf_counter() - t0,
                     "gamma_gap_max_um": float(norm.max()),
                     "gamma_gap_rms_um": float(np.sqrt(np.mean(norm**2))),
                     "gamma_stretch_um": 1e3 * stretch(gamma, uv),
                     "gamma_ends_gap_um": [gap[:, 0].tolist(), gap[:, -1].tolist()],
                     "free_edge_u_gap_um": dict(zip(map(str, FREE_EDGE_X), edge_gap.tolist()))})
        print(f"{label:32s} Gamma gap max {norm.max():.2f} µm, rms "
              f"{rows[-1]['gamma_gap_rms_um']:.2f} µm, stretch "
              f"{rows[-1]['gamma_stretch_um']:.2f} µm, end gap "
              f"{np.linalg.norm(gap[:, 0]):.2f} µm",
              flush=True)
    return {"gamma_length_mm": boundary.length, "gamma_nodes": int(boundary.chain.size),
            "conventional_gamma_stretch_um": 1e3 * stretch(gamma, shell_gamma),
            "rows": rows,
            "conventional_in_the_wrinkled_zone": wrinkled_zone_forces(problem, gm1, boundary,
                                                                      path)}


def wrinkled_zone_forces(problem, global_result, boundary, case_path) -> dict | None:
    """CM5's principal membrane forces [N/mm] (area means) at its quadrature points in
    the local region where the global membrane is wrinkled: is the shell a tension
    field there, as the membrane assumes? Needs CM5's final checkpoint (the full state)."""
    checkpoint = checkpoint_path(case_path)
    if not checkpoint.exists():
        return None
    model = conventional_model(problem, 5)
    with np.load(checkpoint, allow_pickle=False) as data:
        x = model.T @ data["x"]                        # the checkpoint is in the rotated frame
    shell = model.parts.shell
    n1, n2, _ = principal(*shell.membrane_stress(x[:shell.ndofs]))
    q, dx = shell.quadrature_points(), shell.dx
    membrane = global_result.membrane
    centres = np.asarray(membrane.basis.global_coordinates()).reshape(2, -1)
    _, nearest = cKDTree(centres.T).query(q.reshape(2, -1).T)
    wrinkled = (membrane.state.reshape(-1)[nearest] == WRINKLED).reshape(dx.shape)
    box = problem.side - boundary.region.size
    zone = wrinkled & (q[0] > box) & (q[1] > box)
    mean = lambda f: float((f[zone] * dx[zone]).sum() / dx[zone].sum())  # noqa: E731
    return {"area_mm2": float(dx[zone].sum()), "mean_N1": mean(n1), "mean_N2": mean(n2),
            "N2_quantiles_5_50_95": np.quantile(n2[zone], [0.05, 0.5, 0.95]).tolist()}


def small_membrane(density: int, stabilisation, solver) -> dict:
    """The membrane/shell gap of the small membrane at t = 20, 10, 5 um."""
    rows = []
    for t_um in (20, 10, 5):
        scale = t_um / 20
        problem = dataclasses.replace(SMALL, thickness=t_um * 1e-3, T1=SMALL.T1 * scale,
                                      T2=SMALL.T2 * scale)
        membrane = solve_global(dataclasses.replace(problem, density=density, element="tri"),
                                max_iter=40, solver=solver)
        line = corner_patch(problem.mesh(), 3, 0.5 * problem.side).aa_line()  # w is not used
        t0 = time.perf_counter()
        shell = solve_conventional(conventional_model(problem, density), line,
                                   stabilisation=stabilisation, solver=solver)
        seconds = time.perf_counter() - t0
        p = shell.shell.mesh.p
        if not np.allclose(membrane.membrane.basis.mesh.p, p):
            raise RuntimeError("the membrane and the shell meshes differ")
        uv_shell = shell.shell.dofs.in_plane_values(shell.x)
        x = membrane.x[:membrane.model.membrane.ndofs]
        u, v = membrane.membrane.basis.nodal_dofs
        gap = np.linalg.norm(np.vstack([x[u], x[v]]) - uv_shell, axis=0) * 1e3
        L = problem.side
        quadrant = (p[0] > 0.5 * L) & (p[1] > 0.5 * L)
        free_edge = quadrant & (p[1] > L - 1e-9) & (p[0] < L - problem.cut_edge - 1.0)
        size = float(np.abs(uv_shell[:, quadrant]).max() * 1e3)
        rows.append({"thickness_um": t_um, "T1_N": problem.T1, "T2_N": problem.T2,
                     "conventional_seconds": seconds,
                     "conventional_unknowns": int(shell.parts.ndofs),
                     "max_abs_w_um": float(np.abs(shell.w).max() * 1e3),
                     "largest_displacement_um": size,
                     "quadrant_gap_max_um": float(gap[quadrant].max()),
                     "quadrant_gap_rms_um": float(np.sqrt(np.mean(gap[quadrant]**2))),
                     "free_edge_gap_max_um": float(gap[free_edge].max()),
                     "free_edge_gap_over_largest": float(gap[free_edge].max() / size),
                     "stable": shell.path.stable})
        r = rows[-1]
        print(f"t = {t_um:2d} µm: quadrant gap max {r['quadrant_gap_max_um']:.2f} µm, rms "
              f"{r['quadrant_gap_rms_um']:.2f} µm; free edge {r['free_edge_gap_max_um']:.2f} µm "
              f"({100 * r['free_edge_gap_over_largest']:.2f} % of {size:.0f} µm)", flush=True)
    return {"density": density, "rows": rows}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", nargs="+", choices=("paper", "small"), default=["paper", "small"])
    parser.add_argument("--density", type=int, default=3, help="CMd density of the small part")
    pairs.add_follow_up_options(parser)
    args = parser.parse_args(argv)
    options, suffix = pairs.stabilisation_of(args)
    solver = linear_solver(args.solver)
    target = args.out / f"gamma_gap_sources{suffix}.json"
    out = json.loads(target.read_text()) if target.exists() else {}   # keeps the other part
    out["stabilisation"] = None if options is None else options.changed()
    if "paper" in args.part:
        out["paper_scale_against_CM5"] = paper_scale(options, solver, pairs.cache_of(args))
    if "small" in args.part:
        key = f"small_membrane_by_thickness_CM{args.density}"
        out[key] = small_membrane(args.density, options, solver)
    out["provenance"] = io.provenance()
    print(f"wrote {io.save_json(target, out)}")


if __name__ == "__main__":
    main()
