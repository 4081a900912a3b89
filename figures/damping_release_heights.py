"""The wrinkle heights before and after the damping is released: one candidate cause of
our heights being about twice the paper's (figures/README.md).

ABAQUS ``*STATIC, STABILIZE`` ends its step with the viscous forces still acting, and
the paper reports that state; skwrinkle goes on at the full load until the state stops
moving (settle) and then removes the damping (release) to a true static equilibrium.
This script solves the same local analysis (GM1 x LMi, t = 10 um, T1 = 22.5 N, T2 = 30
N, LBC1, imperfection 1e-4 t) once, keeps every accepted state, and measures the
wrinkles at three points of the same path:

* **end of loading**: the first state at load factor 1, still damped (what ABAQUS
  reports at the end of its step);
* **settled**: the last damped state at the full load;
* **released**: the static equilibrium without damping (what skwrinkle reports).

``--constant-damping`` keeps c at its first-increment value through the loading (no
adaptive reduction; ABAQUS before its adaptive ALLSDTOL scheme), so the end-of-loading
state is the one a constant-damping ABAQUS step reports. ``--damping-factor c`` gives c
instead (constant): ABAQUS sizes c against the strain energy *extrapolated* to the end
of the step, skwrinkle (DESIGN.md §4.6) against the first increment's own, so for a
first increment of 0.025 of the load ABAQUS's c is larger by 1/0.025 = 40 (linear
extrapolation) to 1/0.025^2 = 1600 (quadratic). For each: the interior height (max |w| farther than 20 mm from the membrane's edges),
the height along AA', the count of wrinkles along AA', and the undamped residual
relative to the load (how far from a static equilibrium the state is).

``--T2``, ``--T1`` and ``--size`` (a corner patch instead of the region from the wrinkle
map) run another load level, e.g. Fig. 13's T2 = 3 N on its 175 mm patch;
``--end-of-loading`` skips the settle and measures only the end of loading and, where
plain Newton converges from it, the static state.

    python figures/damping_release_heights.py [--density 5] [--constant-damping]
                                              [--damping-factor C] [--solver auto]
                                              [--T2 30] [--T1 22.5] [--size MM]
                                              [--end-of-loading] [--accept-indefinite]
                                              [--out DIR]

Writes damping_release_heights_LM<density>[_T1=.._T2=..][_patch=MM][_end-of-loading]
[_accept-indefinite]_<adaptive|constant|c=C>.json and .png next to itself (or into
--out).
"""
from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.globallocal import EDGE_BAND, LocalOptions, ShellResult, local_model  # noqa: E402
from skwrinkle.postprocess import interior_height  # noqa: E402
from skwrinkle.problems.corner import CornerMembrane, solve_global  # noqa: E402
from skwrinkle.solvers import (LinearSolver, NonConvergenceError, Stabilisation,  # noqa: E402
                               load_stepping, print_progress)

HERE = Path(__file__).parent


def stage_states(path) -> dict:
    """Indices into ``path.states`` of the end of loading, the settled state and the
    released one (the last)."""
    at_full_load = np.flatnonzero(path.load_factors >= 1 - 1e-12)
    damped = [i for i in at_full_load if path.damping[i] > 0]
    return {"end of loading": int(at_full_load[0]),
            "settled": int(damped[-1]) if damped else int(at_full_load[0]),
            "released": len(path.states) - 1}


def measure(model, x, damping: float, state: int | None = None) -> dict:
    """Heights [um], wrinkle count and undamped residual of the state ``x``."""
    shell = model.parts.shell
    line = model.boundary.region.aa_line()
    result = ShellResult(model.parts, x, None, line,
                         shell.deflection_at(x[:shell.ndofs], line.points), 0.0)
    interior, near_edges = interior_height(shell.mesh, result.w, result.edge_facets, EDGE_BAND)
    metrics = result.metrics()
    return {"state": state, "damping": float(damping),
            "interior_max_height_um": interior * 1e3,
            "near_edges_max_height_um": near_edges * 1e3,
            "AA_max_height_um": metrics.max_height * 1e3,
            "AA_wrinkle_count": metrics.count,
            "undamped_residual_over_load": model.system.residual_norm(x)
            / float(np.linalg.norm(model.system.external)),
            "s": line.s, "w_line_um": result.w_line * 1e3}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=int, default=5, help="local mesh density (LM5: 5)")
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--constant-damping", action="store_true",
                        help="keep c from the first increment (no adaptive reduction)")
    parser.add_argument("--damping-factor", type=float, default=None,
                        help="constant c given [N s/mm in load-factor time]")
    parser.add_argument("--T2", type=float, default=30.0, help="corner 1 and 3 load [N]")
    parser.add_argument("--T1", type=float, default=22.5, help="corner 2 and 4 load [N]")
    parser.add_argument("--size", type=float, default=None,
                        help="corner patch side [mm] (default: the region from the wrinkle map)")
    parser.add_argument("--end-of-loading", action="store_true",
                        help="no settle: measure the end of loading and, if plain Newton "
                             "converges from it, the static state")
    parser.add_argument("--accept-indefinite", action="store_true",
                        help="never cut an increment back for an indefinite damped tangent "
                             "(ABAQUS does not check it)")
    parser.add_argument("--progress", action="store_true", help="print the load-stepping table")
    parser.add_argument("--out", type=Path, default=HERE, help="folder for the PNG and JSON")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    problem = CornerMembrane(T1=args.T1, T2=args.T2)
    model = local_model(solve_global(problem, max_iter=30),
                        LocalOptions(density=args.density, size=args.size))
    given = args.damping_factor is not None
    stabilisation = Stabilisation(damping_factor=args.damping_factor,
                                  adaptive=not (args.constant_damping or given),
                                  accept_indefinite_below=(math.inf if args.accept_indefinite
                                                           else 0.0),
                                  **({"max_settle_steps": 0, "release_steps": 0}
                                     if args.end_of_loading else {}))
    damping = (f"c={args.damping_factor:g}" if given
               else "constant" if args.constant_damping else "adaptive")
    try:
        path = load_stepping(model.system, model.parts.initial_state(), increment=0.025,
                             max_iter=25, stabilisation=stabilisation, keep_states=True,
                             solver=LinearSolver(args.solver),
                             progress=print_progress if args.progress else None)
        stages = {name: measure(model, path.states[i], path.damping[i], i)
                  for name, i in stage_states(path).items()}
        if args.end_of_loading:
            stages = {"end of loading": stages["end of loading"], "static": stages["released"]}
    except NonConvergenceError as error:
        if not (args.end_of_loading and error.load_factor >= 1 - 1e-12):
            raise
        print(f"no static state: {error}")
        damped = [row.damping for row in error.table if row.accepted]
        stages = {"end of loading": measure(model, error.x, damped[-1])}
    seconds = time.perf_counter() - t0
    fig, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
    for name, r in stages.items():
        ax.plot(r["s"], r["w_line_um"], label=f"{name}: AA' max {r['AA_max_height_um']:.1f} µm, "
                f"interior {r['interior_max_height_um']:.1f} µm")
    ax.set(xlabel="s along AA' [mm]", ylabel="w [µm]",
           title=f"GM1 × LM density {args.density}, t = 10 µm, T2 = {args.T2:g} N, "
                 f"{damping} c: damped and released")
    ax.legend(fontsize=8)
    tag = ("" if (args.T1, args.T2) == (22.5, 30.0) else f"_T1={args.T1:g}_T2={args.T2:g}")
    tag += "" if args.size is None else f"_patch={args.size:g}"
    tag += "_end-of-loading" if args.end_of_loading else ""
    tag += "_accept-indefinite" if args.accept_indefinite else ""
    png = args.out / f"damping_release_heights_LM{args.density}{tag}_{damping}.png"
    plotting.save_figure(fig, png, dpi=130)
    print(f"{'stage':>15} {'state':>5} {'c':>10} {'interior um':>11} {'AA um':>7} {'count':>5} "
          f"{'residual/load':>13}")
    for name, r in stages.items():
        state = "-" if r["state"] is None else r["state"]
        print(f"{name:>15} {state:>5} {r['damping']:10.3e} {r['interior_max_height_um']:11.2f} "
              f"{r['AA_max_height_um']:7.2f} {r['AA_wrinkle_count']:5d} "
              f"{r['undamped_residual_over_load']:13.2e}")
    io.save_json(png.with_suffix(".json"),
                 {"density": args.density, "damping": damping, "T1_N": args.T1, "T2_N": args.T2,
                  "patch_size_mm": args.size, "unknowns": int(model.system.ndofs),
                  "seconds": seconds, "linear_solver": LinearSolver(args.solver).name,
                  "stages": {k: {a: b for a, b in r.items() if a not in ("s", "w_line_um")}
                             for k, r in stages.items()},
                  "provenance": io.provenance()})
    print(f"wrote {png} and {png.with_suffix('.json')}")


if __name__ == "__main__":
    main()
