"""The cost of a whole stabilised analysis (issue 5 item 5, second half): increments,
Newton iterations, factorisations, seconds and peak memory, for the two post-buckling
problems of the test suite at three sizes each, with scipy's SuperLU and with PARDISO.

* **plate**: the simply supported square under end shortening to 2.5 eps_cr with a
  random imperfection of 1e-4 t (:mod:`skwrinkle.problems.plate`), union-jack meshes
  refined 4, 5, 6 times (32, 64, 128 squares a side; 5.4k, 21k, 83k unknowns);
* **sheet**: the stretched clamped sheet, W/t = 1000, gamma = 0.08
  (:mod:`skwrinkle.problems.stretched_sheet`), half model with 7, 14, 24 elements per
  Cerda-Mahadevan wavelength (8.8k, 34k, 99k unknowns).

The problems are those the tests verify (``tests/test_postbuckling.py``,
``tests/test_stretched_sheet.py``), so the benchmark times exactly what they check.
Each (problem, size, solver) runs in its own process, so that its peak memory (VmHWM,
reset once the model is built) is its own; ``load_stepping`` with the default
``Stabilisation()`` (eta = 2e-4, tolerance 0.05), settle, release and the final
stability check (its shift-invert factorisation counts too) are all inside the timing.
The answer of each run (plate: W/t and sigma/sigma_cr; sheet: lobes, wavelength) is
recorded, so the solvers can be seen to agree.

    nice -n 10 /work/venv-fast/bin/python benchmarks/stabilised.py
        [--problems plate sheet] [--sizes 0 1 2] [--solvers scipy pardiso]

Prints a table and writes benchmarks/results/stabilised.json. PARDISO needs pypardiso
(pip install 'skwrinkle[fast]'); without it the PARDISO rows are left out.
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

RESULTS = Path(__file__).resolve().parent / "results"
#: problem -> the size parameter of each of the three sizes
SIZES = {"plate": (4, 5, 6),                 # mesh refinements of the union-jack square
         "sheet": (7.0, 14.0, 24.0)}         # elements per Cerda-Mahadevan wavelength
SOLVERS = ("scipy", "pardiso")


def _memory_kb(field: str) -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return -1


def _reset_peak_memory():
    with open("/proc/self/clear_refs", "w") as refs:      # VmHWM := current RSS
        refs.write("5")


def build(problem: str, size):
    """(system-like problem object, run function, answer function) of one case."""
    if problem == "plate":
        from skwrinkle.problems import plate as plates
        plate = plates.random_plate(refinements=int(size))

        def answer(path):
            return {"W_over_t": abs(plate.centre_deflection(path.x)) / plates.THICKNESS,
                    "stress_over_critical": plate.mean_stress(path.x) / plates.SIGMA_CR}
        return plate.system, (lambda solver: plates.stabilised_path(plate, solver)), answer
    if problem == "sheet":
        from skwrinkle.problems import stretched_sheet as sheets
        sheet = sheets.stretched_sheet(elements_per_wavelength=float(size))

        def answer(path):
            m = sheet.metrics(path.x)
            return {"lobes": m.count, "wavelength": m.wavelength,
                    "wavelength_cerda_mahadevan": sheet.wavelength_reference,
                    "max_height_over_t": m.max_height / sheet.thickness}
        return sheet.system, (lambda solver: sheets.stabilised_path(sheet, solver)), answer
    raise ValueError(f"problem {problem!r} is not known: choose from {sorted(SIZES)}")


def run_case(problem: str, size, solver: str) -> dict:
    """One stabilised analysis in this process."""
    import warnings

    from skwrinkle.solvers import LinearSolver
    t0 = time.perf_counter()
    system, run, answer = build(problem, size)
    setup = time.perf_counter() - t0
    baseline = _memory_kb("VmRSS")
    _reset_peak_memory()
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        path = run(solver)
    seconds = time.perf_counter() - t0
    peak = _memory_kb("VmHWM")
    stats = path.solver_stats
    loading = [r for r in path.table if r.increment > 0]
    return {"problem": problem, "size": size, "solver": LinearSolver(solver).name,
            "unknowns": int(system.ndofs), "free": int(system.free.size),
            "rows": len(path.table), "loading_increments": len(loading),
            "accepted_increments": sum(bool(r.accepted) for r in loading),
            "newton_iterations": path.newton_iterations,
            "analyses": stats.analyses, "factorisations": stats.factorisations,
            "solves": stats.solves, "analysis_seconds": stats.analysis_seconds,
            "factor_seconds": stats.factor_seconds, "solve_seconds": stats.solve_seconds,
            "seconds": seconds, "setup_seconds": setup,
            "seconds_per_iteration": seconds / max(path.newton_iterations, 1),
            "baseline_mb": baseline / 1024, "peak_mb": peak / 1024,
            "stable": path.stable, "final_energy_ratio": float(path.energy_ratio[-1]),
            "warnings": [str(w.message)[:200] for w in caught], **answer(path),
            "threads": {k: os.environ.get(k) for k in ("OMP_NUM_THREADS", "MKL_NUM_THREADS")}}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", nargs="+", default=list(SIZES), choices=list(SIZES))
    parser.add_argument("--sizes", type=int, nargs="+", default=(0, 1, 2),
                        help="which of the three sizes (0, 1, 2)")
    parser.add_argument("--solvers", nargs="+", default=list(SOLVERS), choices=SOLVERS)
    parser.add_argument("--case", nargs=3, help=argparse.SUPPRESS)   # internal: one process
    parser.add_argument("--out", default=RESULTS / "stabilised.json")
    args = parser.parse_args(argv)
    if args.case:
        problem, size, solver = args.case
        print(json.dumps(run_case(problem, float(size), solver)))
        return
    from skwrinkle.io import provenance, save_json
    from skwrinkle.solvers import available_linear_solvers

    solvers = [s for s in args.solvers if s in available_linear_solvers()]
    header = (f"{'problem':>7} {'unknowns':>8} {'solver':>8} {'incr':>5} {'iters':>5} "
              f"{'factor':>6} {'factor s':>8} {'solve s':>7} {'total s':>8} {'s/iter':>6} "
              f"{'peak MB':>7}  answer")
    print(header)
    rows = []
    for problem in args.problems:
        for index in args.sizes:
            size = SIZES[problem][index]
            for solver in solvers:
                done = subprocess.run([sys.executable, __file__, "--case", problem, str(size),
                                       solver], capture_output=True, text=True)
                if done.returncode != 0:
                    last = (done.stderr.strip().splitlines() or ["?"])[-1]
                    print(f"{problem:>7} size {size} {solver:>8} failed: {last}", flush=True)
                    rows.append({"problem": problem, "size": size, "solver": solver,
                                 "failed": done.stderr[-2000:]})
                    continue
                r = json.loads(done.stdout.strip().splitlines()[-1])
                rows.append(r)
                answer = (f"W/t {r['W_over_t']:.4f} sigma/sigma_cr {r['stress_over_critical']:.4f}"
                          if problem == "plate" else
                          f"{r['lobes']} lobes, lambda {r['wavelength']:.2f} mm")
                print(f"{problem:>7} {r['unknowns']:8d} {r['solver']:>8} "
                      f"{r['accepted_increments']:5d} {r['newton_iterations']:5d} "
                      f"{r['factorisations']:6d} {r['factor_seconds']:8.1f} "
                      f"{r['solve_seconds']:7.1f} {r['seconds']:8.1f} "
                      f"{r['seconds_per_iteration']:6.2f} {r['peak_mb']:7.0f}  {answer}"
                      f"{'' if r['stable'] else '  UNSTABLE'}", flush=True)
    load = os.getloadavg()
    save_json(args.out, {"benchmark": "whole stabilised analyses (load_stepping with "
                                      "Stabilisation(), settle, release, stability check)",
                         "cases": {"plate": "skwrinkle.problems.plate.random_plate, "
                                            "eps = 2.5 eps_cr, size = mesh refinements",
                                   "sheet": "skwrinkle.problems.stretched_sheet.stretched_sheet, "
                                            "W/t = 1000, gamma = 0.08, size = elements per "
                                            "Cerda-Mahadevan wavelength"},
                         "cpus": os.cpu_count(), "load_average_at_end": load,
                         "provenance": provenance(), "rows": rows})
    print(f"wrote {args.out} (load average at the end {load[0]:.1f})")


if __name__ == "__main__":
    main()
