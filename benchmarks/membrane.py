"""Time per Newton iteration of the wrinkling membrane, split into material update,
assembly and linear solve, on P1 meshes from 1k to 250k elements.

A 500 x 500 mm square (t = 10 um) is sheared by its top edge so that most of it is
wrinkled; the second Newton iteration is timed. The scikit-fem forms are timed as well,
up to --forms-max elements, to show what the vectorised kernel saves.

    python benchmarks/membrane.py [--sizes 1000 4000 ...] [--solver auto|scipy|pardiso]

Prints a table and writes benchmarks/results/membrane.json.
"""
from __future__ import annotations

import argparse
import resource
import time
from pathlib import Path

import numpy as np
from skfem import MeshTri

from skwrinkle.io import provenance, save_json
from skwrinkle.materials import WRINKLED, Wrinkling
from skwrinkle.membrane import (boundary_dofs, membrane_fields, membrane_model,
                                membrane_residual, membrane_tangent)
from skwrinkle.solvers import linear_solver

SIZES = (1_000, 4_000, 16_000, 64_000, 100_000, 250_000)


def sheared_square(nelems: int):
    n = max(2, int(round(np.sqrt(nelems / 2))))
    mesh = MeshTri.init_tensor(np.linspace(0, 500, n + 1), np.linspace(0, 500, n + 1)).with_defaults()
    model = membrane_model(mesh, Wrinkling(3500.0, 0.3, 0.01, P=1e-3), "P1")
    b = model.basis
    bottom, top_u, top_v = (boundary_dofs(b, "bottom"), boundary_dofs(b, "top", ("u",)),
                            boundary_dofs(b, "top", ("v",)))
    fixed = np.concatenate([bottom, top_u, top_v])
    values = np.concatenate([np.zeros(bottom.size), np.full(top_u.size, 1.0), np.full(top_v.size, 0.2)])
    return model, fixed, values


def time_iteration(nelems: int, solver, forms_max: int) -> dict:
    t0 = time.perf_counter()
    model, fixed, values = sheared_square(nelems)
    setup = time.perf_counter() - t0
    b = model.basis
    free = np.setdiff1d(np.arange(model.ndofs), fixed)
    x = np.zeros(model.ndofs)
    x[fixed] = values
    row = {"elements": b.mesh.nelements, "nodes": b.mesh.nvertices, "dofs": model.ndofs,
           "quadrature_points": int(b.dx.size), "setup_s": setup}
    for it in range(2):                              # time the second iteration
        t0 = time.perf_counter()
        q = membrane_fields(b, model.material, x)
        t1 = time.perf_counter()
        f, K = model.kernel(q)
        t2 = time.perf_counter()
        A = K[free][:, free]
        t3 = time.perf_counter()
        x[free] += solver(A, -f[free])
        t4 = time.perf_counter()
    row.update(material_s=t1 - t0, assembly_s=t2 - t1, condense_s=t3 - t2, solve_s=t4 - t3,
               wrinkled_fraction=float(np.mean(q["response"].state == WRINKLED)))
    if b.mesh.nelements <= forms_max:
        fields = {k: v for k, v in q.items() if k != "response"}
        t0 = time.perf_counter()
        membrane_residual.assemble(b, **fields)
        membrane_tangent.assemble(b, **fields)
        row["skfem_forms_assembly_s"] = time.perf_counter() - t0
    row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return row


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--forms-max", type=int, default=120_000)
    parser.add_argument("--out", default=Path(__file__).parent / "results" / "membrane.json")
    args = parser.parse_args(argv)
    solver = linear_solver(args.solver)
    print(f"linear solver: {solver.name}")
    print(f"{'elements':>9} {'dofs':>8} {'material':>9} {'assembly':>9} {'solve':>8} "
          f"{'mat+asm/solve':>13} {'skfem forms':>11} {'RSS MB':>7}")
    rows = []
    for n in args.sizes:
        r = time_iteration(n, solver, args.forms_max)
        rows.append(r)
        ratio = (r["material_s"] + r["assembly_s"]) / r["solve_s"]
        forms = f"{r['skfem_forms_assembly_s']:11.3f}" if "skfem_forms_assembly_s" in r else f"{'-':>11}"
        print(f"{r['elements']:9d} {r['dofs']:8d} {r['material_s']:9.3f} {r['assembly_s']:9.3f} "
              f"{r['solve_s']:8.3f} {ratio:13.2f} {forms} {r['peak_rss_mb']:7.0f}", flush=True)
    save_json(args.out, {"benchmark": "membrane Newton iteration (P1, sheared square)",
                         "linear_solver": solver.name, "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
