"""Sparse direct solvers on the pattern of a P1 x DKT shell tangent: scipy (SuperLU, LU
and symmetric mode) against PARDISO (unsymmetric LU mtype 11, symmetric indefinite
LDL^T mtype -2, Cholesky mtype 2), through skwrinkle's LinearSolver, from 50k to 500k
unknowns.

The matrix is an SPD surrogate with the shell's pattern (5 unknowns per vertex of a
triangulated square, all coupled within an element) and a shell-like spread of scales:

    A = K_P1 (x) B + s I,   B = Q diag(1, 1, 1e-2, 1e-3, 1e-4) Q^T,   s = 1e-8 max|A_ii|

(K_P1 the P1 Laplacian on the interior vertices, as for a supported edge; Q a fixed
random rotation). Per case: the first factorisation
(symbolic analysis + numerical factorisation), one solve, and a second factorisation
of a matrix with the same pattern and new values, with and without reusing the analysis
(PARDISO phase 22 only; SuperLU always redoes its ordering). Each case runs in its own
process so that the peak memory (VmHWM, reset after the matrix is built) is its own.

    python benchmarks/solvers.py [--sizes 50000 100000 ...] [--cases scipy-lu ...]

Prints a table and writes benchmarks/results/solvers.json. Needs pypardiso for the
PARDISO cases (pip install 'skwrinkle[fast]'); they are left out without it.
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


def run_case(case: str, unknowns: int) -> dict:
    """One case in this process: times (s), memory (MB), residual."""
    from skwrinkle.solvers import LinearSolver

    A = shell_pattern_matrix(unknowns)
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
    factorization = solver.factorize(A)
    first = time.perf_counter() - t0
    stats = solver.stats
    t0 = time.perf_counter()
    x = factorization.solve(b)
    solve = time.perf_counter() - t0
    residual = float(np.linalg.norm(A @ x - b) / np.linalg.norm(b))
    peak = _memory_kb("VmHWM")
    del factorization
    B = (A + sp.diags(0.01 * A.diagonal())).tocsr()      # same pattern, new values, SPD
    for reuse in (True, False):
        refactor_solver = solver if reuse else LinearSolver(name, reuse_analysis=False, **options)
        if not reuse:
            refactor_solver.factorize(A)
        t0 = time.perf_counter()
        refactor_solver.factorize(B)
        if reuse:
            refactor = time.perf_counter() - t0
        else:
            refactor_without_reuse = time.perf_counter() - t0
    return {"case": case, "solver": solver.name, "unknowns": A.shape[0], "nnz": int(A.nnz),
            "symmetric": bool(symmetric), "symmetry_check_s": check,
            "first_factorization_s": first, "analysis_s": stats.analysis_seconds,
            "solve_s": solve, "refactorization_reusing_analysis_s": refactor,
            "refactorization_without_reuse_s": refactor_without_reuse,
            "matrix_mb": baseline / 1024, "peak_mb": peak / 1024,
            "factorization_mb": (peak - baseline) / 1024, "relative_residual": residual,
            "negative_pivots": solver.inertia, "threads": os.environ.get("OMP_NUM_THREADS", "all")}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--case", help=argparse.SUPPRESS)          # internal: one subprocess
    parser.add_argument("--out", default=Path(__file__).parent / "results" / "solvers.json")
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(run_case(args.case, args.sizes[0])))
        return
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
                                  str(unknowns)], capture_output=True, text=True)
            if out.returncode != 0:
                print(f"{case:>16} {unknowns:9d} failed: {out.stderr.strip().splitlines()[-1]}")
                rows.append({"case": case, "unknowns": unknowns, "failed": out.stderr[-2000:]})
                continue
            r = json.loads(out.stdout.strip().splitlines()[-1])
            rows.append(r)
            print(f"{r['case']:>16} {r['unknowns']:9d} {r['nnz']:10d} "
                  f"{r['first_factorization_s']:8.2f} {r['analysis_s']:8.2f} {r['solve_s']:7.3f} "
                  f"{r['refactorization_reusing_analysis_s']:8.2f} "
                  f"{r['refactorization_without_reuse_s']:8.2f} {r['peak_mb']:8.0f} "
                  f"{r['factorization_mb']:9.0f} {r['relative_residual']:9.1e}", flush=True)
    save_json(args.out, {"benchmark": "sparse direct solvers on a P1 x DKT shell pattern "
                                      "(SPD surrogate, 5 unknowns per vertex)",
                         "cpus": os.cpu_count(), "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
