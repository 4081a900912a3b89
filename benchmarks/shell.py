"""Time per Newton iteration of the von Kármán DKT shell against the number of unknowns
(10k to 500k), split into the quadrature-point fields plus vectorised assembly, the
condensation to the free dofs and the sparse direct solve; with the model set-up time,
the linear solver used and the peak memory.

The problem is a local-model-like one, :func:`skwrinkle.problems.plate.sheared_sheet`: a
500 x 500 mm sheet (t = 10 um, E = 3500 MPa) sheared by its top edge (u, v prescribed,
w = 0 on the boundary), with a seeded random imperfection of 1e-4 t; the second Newton
iteration is timed. Each size runs in its own process, so the peak resident memory
(``ru_maxrss``) belongs to that size alone.

    python benchmarks/shell.py [--max-dofs 500000] [--in-plane P1 P2] [--solver auto]
                               [--chunks 512 16384]

``--chunks``: elements per chunk of the vectorised kernel (``skwrinkle.shell.kernel.CHUNK``),
each size run once per value (the temporaries of a small chunk stay in the cache).
The bending stiffness, constant, is assembled in the first iteration and reused.

Prints a table and writes benchmarks/results/shell.json.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

from skwrinkle.shell import kernel
from skwrinkle.io import provenance, save_json
from skwrinkle.problems.plate import sheared_sheet
from skwrinkle.solvers import linear_solver

TARGET_DOFS = (10_000, 25_000, 50_000, 100_000, 200_000, 350_000, 500_000)


def one_size(target: int, in_plane: str, solver: str, chunk: int) -> dict:
    kernel.CHUNK = chunk
    t0 = time.perf_counter()
    model, free, x = sheared_sheet(target, in_plane)
    setup = time.perf_counter() - t0
    mesh = model.mesh
    linear = linear_solver(solver)
    for _ in range(2):                      # time the second iteration
        t1 = time.perf_counter()
        f, K = model.internal(x)
        t2 = time.perf_counter()
        A = K[free][:, free]
        t3 = time.perf_counter()
        x[free] += linear(A, -f[free])
        t4 = time.perf_counter()
    return {"in_plane": in_plane, "chunk": chunk, "elements": int(mesh.nelements), "vertices": int(mesh.nvertices),
            "dofs": int(model.ndofs), "free_dofs": int(free.size), "intorder": model.intorder,
            "quadrature_points": int(model.dx.size), "nnz": int(K.nnz),
            "setup_s": setup, "assembly_s": t2 - t1, "condense_s": t3 - t2, "solve_s": t4 - t3,
            "elements_per_s": int(mesh.nelements) / (t2 - t1), "linear_solver": linear.name,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max-dofs", type=int, default=max(TARGET_DOFS),
                        help="largest number of unknowns (default %(default)s)")
    parser.add_argument("--in-plane", nargs="+", default=["P1", "P2"], choices=["P1", "P2"])
    parser.add_argument("--solver", default="auto", choices=["auto", "scipy", "pardiso"])
    parser.add_argument("--out", default=Path(__file__).parent / "results" / "shell.json")
    parser.add_argument("--chunks", nargs="+", type=int, default=[kernel.CHUNK],
                        help="elements per kernel chunk, each timed (default %(default)s)")
    parser.add_argument("--single", nargs=3, metavar=("TARGET", "IN_PLANE", "CHUNK"),
                        help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.single:
        print(json.dumps(one_size(int(args.single[0]), args.single[1], args.solver,
                                  int(args.single[2]))))
        return
    if args.max_dofs < min(TARGET_DOFS):
        parser.error(f"--max-dofs must be at least {min(TARGET_DOFS)}")
    if min(args.chunks) < 1:
        parser.error("--chunks must be positive integers")
    print(f"linear solver: {linear_solver(args.solver).name}")
    print(f"{'in-plane':>8} {'chunk':>6} {'elements':>9} {'dofs':>8} {'setup':>7} {'assembly':>9} "
          f"{'el/s':>8} {'solve':>8} {'RSS MB':>7}", flush=True)
    rows = []
    for in_plane, chunk in ((p, c) for p in args.in_plane for c in args.chunks):
        for target in (t for t in TARGET_DOFS if t <= args.max_dofs):
            done = subprocess.run([sys.executable, __file__, "--single", str(target), in_plane,
                                   str(chunk), "--solver", args.solver],
                                  capture_output=True, text=True)
            if done.returncode != 0:
                print(f"{in_plane:>8} {chunk:6d} {target:>9}: failed\n{done.stderr[-2000:]}",
                      flush=True)
                rows.append({"in_plane": in_plane, "chunk": chunk, "target_dofs": target,
                             "failed": done.stderr[-2000:]})
                break
            r = json.loads(done.stdout.strip().splitlines()[-1])
            rows.append(r)
            print(f"{in_plane:>8} {chunk:6d} {r['elements']:9d} {r['dofs']:8d} {r['setup_s']:7.2f} "
                  f"{r['assembly_s']:9.3f} {r['elements_per_s']:8.0f} {r['solve_s']:8.2f} "
                  f"{r['peak_rss_mb']:7.0f}", flush=True)
    save_json(args.out, {"benchmark": "shell Newton iteration (DKT, sheared sheet)",
                         "linear_solver": linear_solver(args.solver).name,
                         "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
