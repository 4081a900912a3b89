"""Time per Newton iteration of the two shell families at the same number of unknowns:
the DKT triangle against MITC4 on the same nodes (a quad is two triangles, so MITC4 has
half the elements and, with 2 x 2 Gauss points against the DKT's 6, a third of the
quadrature points), split into the kernel (quadrature-point fields and element
arrays), the scatter to the global matrix, the condensation and the sparse factorisation
with solve; with the set-up time and the size of the tangent.

The problem is :func:`skwrinkle.problems.plate.sheared_sheet` (500 x 500 mm, t = 10 um,
E = 3500 MPa, sheared by its top edge, w = 0 on the boundary, seeded random heights of
1e-4 t), on an n x n grid: n x n x 2 triangles for the DKT, n x n quads for MITC4; the
second Newton iteration is timed, best of ``--repeat``.

    python benchmarks/shell_families.py [--dofs 10000 50000 200000] [--solver auto]
                                        [--repeat 3]

The machine is shared: the load average before and after each size is recorded with
it, so the timings can be read against it. Prints a table and writes
benchmarks/results/shell_families.json.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path


from skwrinkle.io import provenance, save_json
from skwrinkle.problems.plate import sheared_sheet
from skwrinkle.solvers import linear_solver


def one_iteration(model, free, x, solver) -> dict:
    """Time the parts of one Newton iteration at x (what ``model.internal`` does, split),
    and take the step."""
    kernel, K_b = model.kernel, model.bending_stiffness
    t0 = time.perf_counter()
    f, Ke = kernel.element_arrays(model.material, model._beta0, x, force=True,
                                  stiffness=True, stress=None)
    t1 = time.perf_counter()
    f = f + K_b @ x
    K = kernel.scatter.matrix(Ke, plus=K_b)
    t2 = time.perf_counter()
    A = K[free][:, free]
    t3 = time.perf_counter()
    step = solver(A, -f[free])
    t4 = time.perf_counter()
    x[free] += step
    return {"kernel_s": t1 - t0, "scatter_s": t2 - t1, "condense_s": t3 - t2,
            "factorise_solve_s": t4 - t3, "nnz": int(K.nnz)}


def measure(family: str, target: int, solver, repeat: int) -> dict:
    t0 = time.perf_counter()
    model, free, x = sheared_sheet(target, "P1", shell=family)
    model.bending_stiffness                         # assembled once, in the first iteration
    setup = time.perf_counter() - t0
    one_iteration(model, free, x, solver)           # the first iteration
    runs = [one_iteration(model, free, x.copy(), solver) for _ in range(repeat)]
    best = {key: min(r[key] for r in runs) for key in runs[0] if key.endswith("_s")}
    return {"family": family, "elements": int(model.mesh.nelements),
            "nodes": int(model.mesh.nvertices), "dofs": int(model.ndofs),
            "free_dofs": int(free.size), "quadrature_points": int(model.dx.size),
            "nnz": runs[0]["nnz"], "setup_s": setup, **best,
            "iteration_s": sum(best.values())}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dofs", type=int, nargs="+", default=[10_000, 50_000, 200_000])
    parser.add_argument("--solver", default="auto", choices=["auto", "scipy", "pardiso"])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--out", type=Path,
                        default=Path(__file__).parent / "results" / "shell_families.json")
    args = parser.parse_args(argv)
    solver = linear_solver(args.solver)
    print(f"linear solver: {solver.name}; load average {os.getloadavg()[0]:.2f} on "
          f"{os.cpu_count()} cores")
    print(f"{'family':>6} {'elements':>9} {'dofs':>8} {'qp':>8} {'nnz':>9} {'kernel':>8} "
          f"{'scatter':>8} {'condense':>8} {'factor':>8} {'iter s':>8} {'load':>5}")
    rows = []
    for target in args.dofs:
        for family in ("dkt", "mitc4"):
            load_before = os.getloadavg()[0]
            row = measure(family, target, solver, args.repeat)
            row["load_average"] = [load_before, os.getloadavg()[0]]
            rows.append(row)
            print(f"{family:>6} {row['elements']:9d} {row['dofs']:8d} {row['quadrature_points']:8d} "
                  f"{row['nnz']:9d} {row['kernel_s']:8.3f} {row['scatter_s']:8.3f} "
                  f"{row['condense_s']:8.3f} {row['factorise_solve_s']:8.3f} "
                  f"{row['iteration_s']:8.3f} {load_before:5.2f}", flush=True)
    save_json(args.out, {
        "benchmark": "one Newton iteration, DKT against MITC4 on the same nodes (sheared sheet)",
        "linear_solver": solver.name, "repeat": args.repeat, "cores": os.cpu_count(),
        "note": "shared machine (five helpers on 2 cores): read the times against "
                "load_average (1-minute, before and after each row)",
        "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
