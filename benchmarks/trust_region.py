"""The cost of the trust-region route to a stable equilibrium against the stabilised
load path: seconds, Newton updates and factorisations, and the answer, for

* **plate**: the simply supported square of :mod:`skwrinkle.problems.plate` (end
  shortening 2.5 eps_cr, random imperfection 1e-4 t), union-jack meshes refined 3, 4, 5
  times (16, 32, 64 squares a side): the stabilised load stepping (default
  ``Stabilisation()``), ``trust_region_newton`` from the flat plate at the full
  shortening (no path), and ``Stabilisation(trust_region="always")`` (static
  trust-region increments); the answer W/t at the centre;
The corner-loaded membrane's reduced loads (Figs. 13-14, ``trust_region="always"``)
record their own times, updates and factorisations in ``figures/fig13_14.json``.

    nice -n 10 /work/venv-fast/bin/python benchmarks/trust_region.py [--sizes 3 4 5]
        [--solver auto] [--out FILE]

Prints a table and writes benchmarks/results/trust_region.json (or ``--out``), with the
load average of the machine at the start of each run: the timings are only comparable
when it is low.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).resolve().parent / "results"
sys.path.insert(0, str(ROOT))

from skwrinkle.io import save_json  # noqa: E402
from skwrinkle.problems.plate import STEPPING, THICKNESS, random_plate  # noqa: E402
from skwrinkle.solvers import LinearSolver, Stabilisation, load_stepping, trust_region_newton  # noqa: E402


def timed(run):
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    out = run()
    return out, time.perf_counter() - t0, load


def plate_rows(refinements: int, solver: str) -> list[dict]:
    plate = random_plate(refinements=refinements)
    system = plate.system
    rows = []

    def row(route, seconds, load, x, updates, factorisations, converged):
        rows.append({"problem": "plate", "size": refinements, "unknowns": int(system.ndofs),
                     "route": route, "seconds": seconds, "load_average": load,
                     "updates": int(updates), "factorisations": int(factorisations),
                     "converged": bool(converged),
                     "answer": {"W_over_t": abs(plate.centre_deflection(x)) / THICKNESS}})

    for route, stabilisation in (("stabilised path", Stabilisation()),
                                 ("trust-region increments", Stabilisation(trust_region="always"))):
        linear = LinearSolver(solver)
        path, seconds, load = timed(lambda: load_stepping(system, stabilisation=stabilisation,
                                                          solver=linear, **STEPPING))
        row(route, seconds, load, path.x, path.newton_iterations, linear.stats.factorisations,
            path.stable)
    flat = np.zeros(system.ndofs)
    flat[system.fixed] = system.prescribed
    res, seconds, load = timed(lambda: trust_region_newton(system, flat, damping=system.mass,
                                                           solver=LinearSolver(solver)))
    row("trust region, no path", seconds, load, res.x, len(res.residuals) - 1,
        res.factorisations, res.converged)
    return rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 4, 5],
                        help="plate mesh refinements (default 3 4 5)")
    parser.add_argument("--solver", default="auto", help="linear solver (auto, scipy, pardiso)")
    parser.add_argument("--out", type=Path, default=RESULTS / "trust_region.json")
    args = parser.parse_args(argv)
    rows = []
    for refinements in args.sizes:
        rows += plate_rows(refinements, args.solver)
    print(f"{'problem':>8} {'size':>4} {'unknowns':>8} {'route':>24} {'seconds':>8} "
          f"{'updates':>7} {'factor.':>7} {'load':>5}  answer")
    for r in rows:
        print(f"{r['problem']:>8} {r['size']:4d} {r['unknowns']:8d} {r['route']:>24} "
              f"{r['seconds']:8.2f} {r['updates']:7d} {r['factorisations']:7d} "
              f"{r['load_average']:5.2f}  {r['answer']}" + ("" if r["converged"] else "  NOT CONVERGED"))
    save_json(args.out, {"solver": args.solver, "rows": rows})


if __name__ == "__main__":
    main()
