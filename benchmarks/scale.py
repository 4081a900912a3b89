"""Scale of the local analysis: GM1 x LM5, LM8, LM9 at t = 2 um (and LM5 at 10 um), the
paper's largest local meshes (issue 7: LM5 in under 5 minutes, LM9 in under an hour on
the 2-core machine).

    nice -n 10 python benchmarks/scale.py [--cases LM5-10um LM5-2um LM8-2um LM9-2um]
                                          [--solver auto] [--cache figures/_cache]
                                          [--damping-factor C] [--stabilisation NAME=VALUE ...]

Each case runs in a fresh process (so its peak memory is its own): the global analysis
on GM1, the local model and the stabilised post-buckling solve with exactly the settings
of :func:`skwrinkle.studies.run_case`. It records the unknowns, wall times (global, local
build, local solve), Newton increments and iterations, the linear solver's analyses,
factorisations and their seconds, the peak resident memory, the solver used and the
machine load; the result is also stored in the figure cache (same key and format as
``skwrinkle.studies``), so the figure scripts re-plot it without solving again.

With ``--checkpoint DIR`` the load stepping writes DIR/<case>.npz as it goes and a
later run of the same case resumes from it (the row then says how many seconds the
earlier session spent). Results are merged case by case into
benchmarks/results/scale.json. Cases not run get a prediction from the measured ones
(time per Newton iteration ~ unknowns^alpha).
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import resource
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).parent
ROOT = HERE.parent
CASES = {                      # name -> (LM index, density, thickness)
    "LM5-10um": (5, 5, 0.01),
    "LM5-2um": (5, 5, 0.002),
    "LM8-2um": (8, 10, 0.002),
    "LM9-2um": (9, 12, 0.002),
}
TARGETS_S = {"LM5": 300.0, "LM9": 3600.0}


def _problem(thickness):
    from skwrinkle.problems.corner import CornerMembrane
    return CornerMembrane() if thickness == 0.01 else CornerMembrane.thin()


def run_one(name: str, solver_name: str, cache: str, checkpoint: str | None, queue,
            stabilisation: list[str] = ()) -> None:
    """Child process: one case, measured; puts a dict (or an error) on ``queue``.
    ``stabilisation``: NAME=VALUE options of a Stabilisation replacing the default."""
    try:
        queue.put(_run_one(name, solver_name, cache, checkpoint, stabilisation))
    except Exception as err:                                   # reported, not raised
        queue.put({"case": name, "error": f"{type(err).__name__}: {err}"})


def _run_one(name, solver_name, cache, checkpoint, options=()):
    from skwrinkle.globallocal import LocalOptions
    from skwrinkle.solvers import LinearSolver, Stabilisation, print_progress
    from skwrinkle.studies import Case, cache_file, run_case

    index, density, thickness = CASES[name]
    case = Case(_problem(thickness), LocalOptions(density=density), solver_name, label=f"LM{index}",
                stabilisation=Stabilisation.from_strings(options) if options else None)
    stabilisation = case.stabilisation
    if cache_file(case, cache).exists():
        raise RuntimeError(f"{name} is already in the cache {cache}: nothing to time "
                           "(remove its case file to run it again)")
    load0 = os.getloadavg()
    solver = LinearSolver(solver_name)
    print(f"{name}: solver {solver.name}", flush=True)
    ckpt = resume = None
    if checkpoint:
        ckpt = Path(checkpoint) / f"{name}.npz"
        ckpt.parent.mkdir(parents=True, exist_ok=True)
        if ckpt.exists():
            resume = ckpt
            print(f"{name}: resuming from its checkpoint {ckpt}", flush=True)
    t0 = time.perf_counter()
    r = run_case(case, cache, solver=solver, progress=print_progress, checkpoint=ckpt,
                 resume=resume)
    total = time.perf_counter() - t0
    summary = r.summary
    local = summary["local"]
    stats = solver.stats
    counts = local["counts"]
    return {
        "case": name, "mesh": f"GM1 x LM{index}", "density": density,
        "thickness_mm": thickness, "T1_N": case.problem.T1, "T2_N": case.problem.T2,
        "damping_factor_given": None if stabilisation is None else stabilisation.damping_factor,
        "stabilisation_given": None if stabilisation is None else stabilisation.changed(),
        "unknowns": counts["dofs"], "shell_elements": counts["shell_elements"],
        "nodes": counts["nodes"], "solver": solver.name,
        "wall_time_s": {"total": total, **summary["timings_s"]},
        "resumed_from": local.get("resumed_from"),
        "newton": {"increments": local["newton"]["increments"],
                   "iterations": local["newton"]["iterations"],
                   "final_residual": local["newton"]["final_residual"]},
        "linear_solver": {"analyses": stats.analyses, "factorizations": stats.factorisations,
                          "symmetric_factorizations": stats.symmetric_factorisations,
                          "solves": stats.solves, "analysis_s": stats.analysis_seconds,
                          "factor_s": stats.factor_seconds, "solve_s": stats.solve_seconds},
        "peak_memory_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "static_equilibrium": local.get("static_equilibrium", True),
        "stabilised": local.get("stabilised"),
        "stable": local["stable"],
        "max_wrinkle_height_um": local["max_wrinkle_height_um"],
        "w_range_um": local["w_range_um"],
        "load_average": {"start": list(load0), "end": list(os.getloadavg())},
        "cache_key": case.key(),
        "library": summary.get("library"),
    }


def predict(results: dict) -> dict:
    """Fit seconds per Newton iteration and peak memory against unknowns (power laws,
    from the 2 um cases run) and predict the cases not run."""
    runs = [r for r in results.values() if "error" not in r and r.get("thickness_mm") == 0.002]
    if not runs:
        runs = [r for r in results.values() if "error" not in r]
    if not runs:
        return {}
    n = np.array([r["unknowns"] for r in runs], float)
    per_iter = np.array([r["wall_time_s"]["local_solve"] / max(r["newton"]["iterations"], 1)
                         for r in runs])
    mem = np.array([r["peak_memory_MB"] for r in runs])
    iters = max(r["newton"]["iterations"] for r in runs)
    if len(runs) >= 2 and np.ptp(np.log(n)) > 0:
        a_t = float(np.polyfit(np.log(n), np.log(per_iter), 1)[0])
        a_m = float(np.polyfit(np.log(n), np.log(mem), 1)[0])
    else:
        a_t, a_m = 1.1, 1.0              # assembly-dominated: about linear in the unknowns
    ref = int(np.argmax(n))
    out = {}
    # 5 unknowns per vertex (Table 2 of figures/: LM5 15,851, LM8 62,901, LM9 90,457
    # vertices) plus the pin and the cable tip
    unknowns = {"LM5": 79_269, "LM8": 5 * 62_901 + 24, "LM9": 5 * 90_457 + 28}
    for name, (index, density, thickness) in CASES.items():
        if name in results and "error" not in results[name]:
            continue
        nn = unknowns.get(f"LM{index}", n[ref] * (density / 5) ** 2)
        t_iter = per_iter[ref] * (nn / n[ref]) ** a_t
        out[name] = {"unknowns_approx": nn, "exponent_time": a_t, "exponent_memory": a_m,
                     "seconds_per_iteration": t_iter,
                     "iterations_assumed": iters,
                     "local_solve_s": t_iter * iters,
                     "peak_memory_MB": mem[ref] * (nn / n[ref]) ** a_m,
                     "basis": [r["case"] for r in runs]}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="*", choices=list(CASES), default=["LM5-10um", "LM5-2um"])
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--cache", type=Path, default=ROOT / "figures" / "_cache")
    parser.add_argument("--checkpoint", type=Path, default=None,
                        help="folder for checkpoints of the load stepping")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "scale.json")
    parser.add_argument("--damping-factor", type=float, default=None,
                        help="give the damping factor c instead of choosing it from the "
                             "first increment (recorded with the result)")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="NAME=VALUE",
                        help="Stabilisation options replacing the defaults (recorded), e.g. "
                             "gradient_length=2 energy_extrapolation=linear")
    parser.add_argument("--label", default=None,
                        help="store the result under this name instead of the case's (one "
                             "case; e.g. a second stabilisation of the same case)")
    parser.add_argument("--note", action="append", default=[],
                        help="CASE=text: why a case was not run (kept in the JSON)")
    args = parser.parse_args(argv)
    if args.label and len(args.cases) != 1:
        parser.error("--label needs exactly one case")
    from skwrinkle.io import provenance, save_json

    data = json.loads(args.out.read_text()) if args.out.exists() else {}
    results = data.get("results", {})
    notes = data.get("not_run", {})
    for item in args.note:
        case, _, text = item.partition("=")
        notes[case] = text
    options = list(args.stabilisation) + ([] if args.damping_factor is None
                                           else [f"damping_factor={args.damping_factor!r}"])
    ctx = mp.get_context("spawn")
    for name in args.cases:
        queue = ctx.Queue()
        proc = ctx.Process(target=run_one, args=(name, args.solver, str(args.cache),
                                                 str(args.checkpoint) if args.checkpoint else None,
                                                 queue, options))
        proc.start()
        row = queue.get()
        proc.join()
        if "error" in row:
            print(f"{name}: FAILED {row['error']}", flush=True)
        else:
            w = row["wall_time_s"]
            target = TARGETS_S.get(name.split("-")[0])
            row["target_s"] = target
            row["meets_target"] = None if target is None else bool(w["total"] <= target)
            notes.pop(name, None)
            print(f"{name}: {row['unknowns']} unknowns, total {w['total']:.0f} s (global "
                  f"{w['global']:.0f}, local solve {w['local_solve']:.0f}), "
                  f"{row['newton']['increments']} increments, {row['newton']['iterations']} "
                  f"iterations, {row['linear_solver']['factorizations']} factorisations, peak "
                  f"{row['peak_memory_MB']:.0f} MB, max |w| {row['max_wrinkle_height_um']:.2f} µm",
                  flush=True)
        results[args.label or name] = row
        data = {"provenance": provenance(), "cpus": os.cpu_count(), "results": results,
                "not_run": notes, "predicted": predict(results)}
        save_json(args.out, data)
    if not args.cases:
        save_json(args.out, {"provenance": provenance(), "cpus": os.cpu_count(),
                             "results": results, "not_run": notes, "predicted": predict(results)})


if __name__ == "__main__":
    main()
