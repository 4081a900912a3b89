"""Figs. 4-5 follow-up: is the local model or its boundary data behind the LMd/CMd
height difference? The local model LMd is solved again with u, v on Gamma taken from the
conventional shell CMd (its nodes coincide with LMd's Gamma nodes) instead of from the
global membrane, and its heights are set beside both cached runs. ``--global-density K``
takes them instead from a finer global membrane GMK (its FE field at the same Gamma
nodes; the region and the local mesh stay GM1's).

    python figures/fig04_05_gamma_from_conventional.py [--density 5] [--global-density K]
                                                       [--stabilisation NAME=VALUE ...]
                                                       [--cache DIR] [--out DIR]

Needs the LMd and CMd cases of fig04_05_global_local_vs_conventional.py with the same
--stabilisation in its cache (the conventional case keeps u, v at every node). Writes
fig04_05_gamma_from_conventional[-stabilisation-<hash>][-GMK].json next to this script
(or into --out).
"""
from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
from scipy.spatial import cKDTree

from skwrinkle import io
from skwrinkle.globallocal import (LocalOptions, local_model, solve_local,
                                   with_gamma_displacements)
from skwrinkle.problems.corner import solve_global
from skwrinkle.solvers import linear_solver, print_progress
from skwrinkle.studies.pairs import (KINDS, gamma_transfer, paper_problem, percent,
                                     region_box, region_heights)

import pairs
from pairs import solved


def gamma_from_conventional(model, conventional: dict):
    """The local model with u, v on Gamma from the conventional shell's (its nodes) and
    the largest change of a prescribed value [mm]."""
    points = model.shell.mesh.p[:, model.boundary.chain]
    distance, nearest = cKDTree(conventional["p"].T).query(points.T)
    distance = distance.max()
    if distance > 1e-9:
        raise ValueError(f"the Gamma nodes are not conventional-mesh nodes "
                         f"(off by {distance:.3g} mm)")
    uv = conventional["uv"][:, nearest]
    return with_gamma_displacements(model, uv), float(np.abs(uv - model.gamma_displacement).max())


def gamma_from_finer_global(model, problem, density: int, solver):
    """The local model with u, v on Gamma from the global membrane GM``density`` (its FE
    field at Gamma's nodes) and the largest change of a prescribed value [mm]."""
    finer = solve_global(dataclasses.replace(problem, density=density), max_iter=40,
                         solver=solver)
    points = model.shell.mesh.p[:, model.boundary.chain]
    uv = finer.membrane.displacement_at(points)
    return with_gamma_displacements(model, uv), float(np.abs(uv - model.gamma_displacement).max())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=int, default=5)
    parser.add_argument("--global-density", type=int, default=None, metavar="K",
                        help="u, v on Gamma from the global membrane GMK instead of CMd")
    pairs.add_follow_up_options(parser)
    args = parser.parse_args(argv)
    options, suffix = pairs.stabilisation_of(args)
    if args.global_density is not None:
        suffix += f"-GM{args.global_density}"
    problem = paper_problem()
    cache = pairs.cache_of(args)
    cached = {kind: solved(kind, args.density, options, cache)[1] for kind in KINDS}
    (ln, la), (_, ca) = cached["local"], cached["conventional"]
    solver = linear_solver(args.solver)
    global_result = solve_global(problem, max_iter=30, solver=solver)
    model = local_model(global_result, LocalOptions(density=args.density))
    swapped_model, change = (gamma_from_conventional(model, ca) if args.global_density is None
                             else gamma_from_finer_global(model, problem, args.global_density,
                                                          solver))
    t0 = time.perf_counter()
    result = solve_local(swapped_model, stabilisation=options, solver=solver,
                         progress=print_progress)
    box = region_box(ln, problem)
    swapped = region_heights({"p": result.shell.mesh.p, "w": result.w}, box, problem)
    conventional = region_heights(ca, box, problem)
    from_global = region_heights(la, box, problem)
    source = "conventional" if args.global_density is None else f"GM{args.global_density}"
    out = {"density": args.density, "gamma_from": source,
           "stabilisation": None if options is None else options.changed(),
           "gamma_uv_change_um": change * 1e3,
           "gamma_uv_global_minus_conventional": gamma_transfer(la, ca, problem),
           "heights_um": {f"local_gamma_from_{source}": swapped,
                          "local_gamma_from_global": from_global, "conventional": conventional},
           "interior_difference_percent": {
               name: percent(h["interior"], conventional["interior"])
               for name, h in ((f"gamma_from_{source}", swapped),
                               ("gamma_from_global", from_global))},
           "wrinkle_count_AA": result.metrics().count, "stable": result.path.stable,
           "seconds": time.perf_counter() - t0, "provenance": io.provenance()}
    for name, h in out["heights_um"].items():
        print(f"{name:32s} interior {h['interior']:.2f} µm, region {h['region']:.2f} µm")
    print(f"interior difference to CM{args.density}: {out['interior_difference_percent']}")
    target = args.out / f"fig04_05_gamma_from_conventional{suffix}.json"
    print(f"wrote {io.save_json(target, out)}")


if __name__ == "__main__":
    main()
