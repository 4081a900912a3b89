"""PARDISO's factorisation and solve of a shell tangent with MKL's default iparm and with
skwrinkle's (:data:`skwrinkle.solvers.linear.SYMMETRIC_IPARM`, used on more than one
thread), and whether each counts the negative pivots (issue 22).

    MKL_THREADING_LAYER=SEQUENTIAL python benchmarks/pardiso_threads.py [--density 5] [--out F]
    python benchmarks/pardiso_threads.py                 # MKL's threads (TBB with the fast extra)

The tangent is the local model's (GM1 + LMk, 10 um) at the unloaded state plus a seeded
random perturbation; the inertia check factorises it shifted by a multiple of its mean
diagonal, so that it has negative eigenvalues, with both settings. Prints and writes JSON
(default: outside the repository; ``benchmarks/results/`` holds the runs meant to be kept).
"""
from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp


def timed_phases(backend, handle, M, ia, ja, n: int, repeats: int) -> dict:
    """Best seconds of ``repeats`` factorisations (phase 22) and solves (33) of M."""
    dummy = np.zeros((n, 1), order="F")
    t0 = time.perf_counter()
    backend._call(handle, 11, M, dummy, ia, ja)
    analysis = time.perf_counter() - t0
    factor, solve = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        backend._call(handle, 22, M, dummy, ia, ja)
        factor.append(time.perf_counter() - t0)
    b = np.asfortranarray(np.ones((n, 1)))
    for _ in range(repeats):
        t0 = time.perf_counter()
        x = backend._call(handle, 33, M, b, ia, ja)
        solve.append(time.perf_counter() - t0)
    return {"analysis_s": analysis, "factor_s": min(factor), "solve_s": min(solve),
            "negative_pivots": int(handle.iparm[22]), "fill": int(handle.iparm[17]),
            "x": x[:, 0]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=4)
    parser.add_argument("--shift", type=float, default=1e-4,
                        help="of the mean diagonal, for the inertia check")
    parser.add_argument("--out", type=Path,
                        default=Path(tempfile.gettempdir()) / "skwrinkle-pardiso-threads.json")
    args = parser.parse_args(argv)
    import pypardiso

    from skwrinkle.globallocal import LocalOptions, local_model
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers.linear import SYMMETRIC_IPARM, LinearSolver, _mkl_threads, _Pattern

    model = local_model(solve_global(CornerMembrane()), LocalOptions(density=args.density))
    system = model.system
    x = model.parts.initial_state()
    x += 1e-3 * np.random.default_rng(0).standard_normal(system.ndofs)
    x[system.fixed] = 0.0
    K = system.free_matrix(system.internal(x)[1])
    n = K.shape[0]
    backend = LinearSolver("pardiso")._backend
    rows = []
    for shift in (0.0, args.shift):
        A = (K - shift * K.diagonal().mean() * sp.eye(n)).tocsr()
        A.sort_indices()
        M = _Pattern(A.indptr, A.indices, n).upper_triangle(A)
        ia, ja = (M.indptr + 1).astype(np.int32), (M.indices + 1).astype(np.int32)
        for name, iparm in (("MKL defaults", None), ("SYMMETRIC_IPARM", SYMMETRIC_IPARM[-2])):
            handle = pypardiso.PyPardisoSolver(mtype=-2)
            if iparm is not None:
                handle.iparm[0] = 1
                for index, value in iparm.items():
                    handle.iparm[index] = value
            row = timed_phases(backend, handle, M, ia, ja, n, args.repeats)
            row["residual"] = float(np.linalg.norm(A @ row.pop("x") - 1.0) / np.sqrt(n))
            rows.append({"iparm": name, "shift_of_mean_diagonal": shift, **row})
            print(f"{name:16s} shift {shift:g}: analysis {row['analysis_s']:.3f} s, factor "
                  f"{row['factor_s']:.3f} s, solve {row['solve_s']:.3f} s, negative pivots "
                  f"{row['negative_pivots']}, fill {row['fill']}", flush=True)
    result = {"density": args.density, "unknowns": int(n), "nnz": int(K.nnz),
              "mkl_threads": _mkl_threads(handle),
              "MKL_THREADING_LAYER": os.environ.get("MKL_THREADING_LAYER"),
              "load_average": list(os.getloadavg()), "rows": rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
