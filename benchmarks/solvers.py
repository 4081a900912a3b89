"""Sparse direct solvers on P1 x DKT shell tangents: scipy (SuperLU, LU and symmetric
mode) against PARDISO (unsymmetric LU mtype 11, symmetric indefinite LDL^T mtype -2,
Cholesky mtype 2), through skwrinkle's LinearSolver, from 50k to 500k unknowns.

``--matrix tangent`` (default): the true tangent of the sheared sheet
(:func:`skwrinkle.problems.plate.sheared_sheet`, whose Newton iterations
``benchmarks/shell.py`` times: 500 x 500 mm, t = 10 um, E = 3500 MPa, w = 0 on the edges) at
the homogeneous in-plane state of load factor 0.01 (u = 0.01 y/500, v = 0.002 y/500 mm),
condensed to the free unknowns: membrane stiffness, DKT bending (t^2/h^2 ~ 4e-6 to
4e-5 below it, h the element size) and the geometric stiffness of the shear, already
past the first buckling load (so indefinite), as in a local model at the wrinkling
onset. ``--matrix surrogate``: an SPD matrix with the same pattern and a milder spread
of scales,

    A = K_P1 (x) B + s I,   B = Q diag(1, 1, 1e-2, 1e-3, 1e-4) Q^T,   s = 1e-8 max|A_ii|

(K_P1 the P1 Laplacian on the interior vertices; Q a fixed random rotation), which
needs no shell assembly. Per case: the first factorisation (symbolic analysis +
numerical factorisation), one solve and its relative residual, and a second
factorisation of a matrix with the same pattern and new values, with and without
reusing the analysis (PARDISO phase 22 only; SuperLU always redoes its ordering). Each
case runs in its own process so that the peak memory (VmHWM, reset after the matrix is
built) is its own.

    python benchmarks/solvers.py [--matrix tangent|surrogate] [--sizes 50000 ...]
                                 [--cases scipy-lu ...]

Prints a table and writes benchmarks/results/solvers.json (solvers_surrogate.json for
the surrogate). Needs pypardiso for the PARDISO cases (pip install 'skwrinkle[fast]');
they are left out without it.

Measured (``results/solvers.json``): SuperLU's symmetric mode factorises these tangents
about 3.5x faster than its default LU, with half the fill.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp

SIZES = (50_000, 100_000, 200_000, 500_000)
#: case -> LinearSolver options
CASES = {
    "scipy-lu": dict(name="scipy", symmetric=False),
    "scipy-symmetric": dict(name="scipy", symmetric="auto"),
    "pardiso-lu": dict(name="pardiso", symmetric=False),
    "pardiso-ldlt": dict(name="pardiso", symmetric="auto"),
    "pardiso-cholesky": dict(name="pardiso", symmetric="auto", positive_definite=True),
}
UNKNOWNS_PER_VERTEX = 5


def shell_pattern_matrix(unknowns: int) -> sp.csr_matrix:
    """The SPD surrogate with about ``unknowns`` unknowns (see the module docstring)."""
    from skfem import Basis, BilinearForm, ElementTriP1, MeshTri
    from skfem.helpers import dot, grad

    n = max(3, int(round(np.sqrt(unknowns / UNKNOWNS_PER_VERTEX)))) + 2
    mesh = MeshTri.init_tensor(np.linspace(0, 1, n), np.linspace(0, 1, n))
    laplacian = BilinearForm(lambda u, v, w: dot(grad(u), grad(v))).assemble(
        Basis(mesh, ElementTriP1()))
    interior = mesh.interior_nodes()
    laplacian = laplacian[interior][:, interior]
    rotation, _ = np.linalg.qr(np.random.default_rng(0).standard_normal((5, 5)))
    block = rotation @ np.diag([1.0, 1.0, 1e-2, 1e-3, 1e-4]) @ rotation.T
    A = sp.kron(laplacian, block, format="csr")
    A = A + 1e-8 * abs(A.diagonal()).max() * sp.identity(A.shape[0], format="csr")
    A.sort_indices()
    return A.tocsr()


def _memory_kb(field: str) -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return -1


def shell_tangent(unknowns: int) -> sp.csr_matrix:
    """The sheared sheet's tangent with about ``unknowns`` unknowns, condensed to the
    free ones (see the module docstring)."""
    from skwrinkle.problems.plate import SHEARED_SIDE, sheared_sheet

    model, free, x = sheared_sheet(unknowns, "P1")
    y = model.mesh.p[1] / SHEARED_SIDE
    x[model.dofs.u], x[model.dofs.v] = 0.01 * y, 0.002 * y
    _, K = model.internal(x)
    A = sp.csr_matrix(K)[free][:, free]
    A.sort_indices()
    return A


MATRICES = {"tangent": shell_tangent, "surrogate": shell_pattern_matrix}


def run_case(case: str, unknowns: int, matrix: str = "tangent") -> dict:
    """One case in this process: times (s), memory (MB), residual."""
    from skwrinkle.solvers import LinearSolver

    A = MATRICES[matrix](unknowns)
    b = np.ones(A.shape[0])
    options = dict(CASES[case])
    name = options.pop("name")
    solver = LinearSolver(name, **options)
    t0 = time.perf_counter()
    symmetric = solver.is_symmetric(A)
    check = time.perf_counter() - t0
    baseline = _memory_kb("VmRSS")
    with open("/proc/self/clear_refs", "w") as refs:      # reset VmHWM to the current RSS
        refs.write("5")
    t0 = time.perf_counter()
    factorisation = solver.factorise(A)
    first = time.perf_counter() - t0
    stats = solver.stats
    t0 = time.perf_counter()
    x = factorisation.solve(b)
    solve = time.perf_counter() - t0
    residual = float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))
    peak = _memory_kb("VmHWM")
    del factorisation
    B = (A + sp.diags(0.01 * A.diagonal())).tocsr()      # same pattern, new values
    for reuse in (True, False):
        refactor_solver = solver if reuse else LinearSolver(name, reuse_analysis=False, **options)
        if not reuse:
            refactor_solver.factorise(A)
        t0 = time.perf_counter()
        refactor_solver.factorise(B)
        if reuse:
            refactor = time.perf_counter() - t0
        else:
            refactor_without_reuse = time.perf_counter() - t0
    return {"case": case, "matrix": matrix, "solver": solver.name, "unknowns": A.shape[0],
            "nnz": int(A.nnz),
            "symmetric": bool(symmetric), "symmetry_check_s": check,
            "first_factorisation_s": first, "analysis_s": stats.analysis_seconds,
            "solve_s": solve, "refactorisation_reusing_analysis_s": refactor,
            "refactorisation_without_reuse_s": refactor_without_reuse,
            "matrix_mb": baseline / 1024, "peak_mb": peak / 1024,
            "factorisation_mb": (peak - baseline) / 1024, "relative_residual": residual,
            "negative_pivots": solver.inertia, "threads": os.environ.get("OMP_NUM_THREADS", "all")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--matrix", choices=list(MATRICES), default="tangent")
    parser.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--case", help=argparse.SUPPRESS)          # internal: one subprocess
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(args.case, args.sizes[0], args.matrix)))
        return
    args.out = args.out or Path(__file__).parent / "results" / (
        "solvers.json" if args.matrix == "tangent" else f"solvers_{args.matrix}.json")
    from skwrinkle.io import provenance, save_json
    from skwrinkle.solvers import available_linear_solvers

    cases = [c for c in args.cases
             if CASES[c]["name"] in available_linear_solvers()]
    print(f"{'case':>16} {'unknowns':>9} {'nnz':>10} {'factor':>8} {'analysis':>8} "
          f"{'solve':>7} {'refactor':>8} {'no reuse':>8} {'peak MB':>8} {'factor MB':>9} "
          f"{'residual':>9}")
    rows = []
    for unknowns in args.sizes:
        for case in cases:
            out = subprocess.run([sys.executable, __file__, "--case", case, "--sizes",
                                  str(unknowns), "--matrix", args.matrix],
                                 capture_output=True, text=True)
            if out.returncode != 0:
                print(f"{case:>16} {unknowns:9d} failed: {out.stderr.strip().splitlines()[-1]}")
                rows.append({"case": case, "unknowns": unknowns, "failed": out.stderr[-2000:]})
                continue
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rows.append(r)
            print(f"{r['case']:>16} {r['unknowns']:9d} {r['nnz']:10d} "
                  f"{r['first_factorisation_s']:8.2f} {r['analysis_s']:8.2f} {r['solve_s']:7.3f} "
                  f"{r['refactorisation_reusing_analysis_s']:8.2f} "
                  f"{r['refactorisation_without_reuse_s']:8.2f} {r['peak_mb']:8.0f} "
                  f"{r['factorisation_mb']:9.0f} {r['relative_residual']:9.1e}", flush=True)
    what = {"tangent": "P1 x DKT shell tangents (sheared sheet at the wrinkling onset)",
            "surrogate": "an SPD surrogate with the P1 x DKT shell pattern"}[args.matrix]
    save_json(args.out, {"benchmark": f"sparse direct solvers on {what}", "matrix": args.matrix,
                         "cpus": os.cpu_count(), "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
