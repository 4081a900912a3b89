"""Global analysis of the corner-loaded membrane on GM1..GM5: total time and Newton
iterations, and the time of one Newton iteration split into material update, membrane
assembly, pins and cables, the whole system (all of these again, coupled and rotated to
the skew support frames, as the solver receives it) and the linear solve.

    python benchmarks/global.py [--densities 1 2 3 4 5] [--element quad|tri] [--solver auto]

Prints a table and writes benchmarks/results/global.json (or global_<element>.json).
"""
from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from skwrinkle.io import provenance, save_json
from skwrinkle.membrane import membrane_fields
from skwrinkle.problems.corner import CornerMembrane, solve_global
from skwrinkle.solvers import linear_solver


def breakdown(result, solver) -> dict:
    """Time each part of one Newton iteration at the converged state."""
    model = result.model
    membrane, x = model.membrane, result.x
    t0 = time.perf_counter()
    q = membrane_fields(membrane.basis, membrane.material, x[:membrane.ndofs])
    t1 = time.perf_counter()
    membrane.kernel(q)
    t2 = time.perf_counter()
    for part in model.coupled.parts[1:]:
        part.internal(x)
    t3 = time.perf_counter()
    f, K = model.system.internal(model.T.T @ x)
    free = model.system.free
    A = sp.csr_matrix(K)[free][:, free]
    t4 = time.perf_counter()
    solver(A, -f[free])
    t5 = time.perf_counter()
    return {"material_s": t1 - t0, "membrane_assembly_s": t2 - t1, "lines_s": t3 - t2,
            "system_assembly_s": t4 - t3, "solve_s": t5 - t4}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--densities", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    parser.add_argument("--element", choices=("quad", "tri"), default="quad")
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    out = args.out or Path(__file__).parent / "results" / (
        "global.json" if args.element == "quad" else f"global_{args.element}.json")
    solver = linear_solver(args.solver)
    print(f"linear solver: {getattr(solver, 'name', args.solver)}")
    print(f"{'mesh':>5} {'elements':>9} {'dofs':>8} {'incr':>5} {'iters':>5} {'total s':>8} "
          f"{'material':>9} {'membrane':>9} {'lines':>7} {'system':>7} {'solve':>7} {'RSS MB':>7}")
    rows = []
    for k in args.densities:
        t0 = time.perf_counter()
        result = solve_global(CornerMembrane(density=k, element=args.element), max_iter=30,
                              solver=solver)
        total = time.perf_counter() - t0
        row = {"mesh": f"GM{k}", **result.model.counts(), "increments": len(result.path.table),
               "newton_iterations": result.path.newton_iterations, "total_s": total,
               "stages_s": result.seconds, "iteration": breakdown(result, solver),
               "wrinkled_area_mm2": result.wrinkled_area_by_corner(),
               "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
        rows.append(row)
        it = row["iteration"]
        print(f"{row['mesh']:>5} {row['membrane_elements']:9d} {row['dofs']:8d} {row['increments']:5d} "
              f"{row['newton_iterations']:5d} {total:8.1f} {it['material_s']:9.3f} "
              f"{it['membrane_assembly_s']:9.3f} {it['lines_s']:7.3f} {it['system_assembly_s']:7.3f} "
              f"{it['solve_s']:7.3f} {row['peak_rss_mb']:7.0f}", flush=True)
    save_json(out, {"benchmark": "global analysis of the corner-loaded membrane",
                    "element": args.element, "linear_solver": getattr(solver, "name", args.solver),
                    "provenance": provenance(), "rows": rows})
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
