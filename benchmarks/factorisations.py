"""Where the factorisations of a stabilised local solve go (issue 22): GM1, the local
model at a density, its solve with a counting linear solver, and per row of the
load-stepping table (one Newton attempt) its iterations, factorisations, negative pivots
and outcome; then the totals by outcome (accepted, cut back because the damped tangent
turned indefinite, failed and redone with a larger c, ...), and the answers (interior
and largest wrinkle height, wrinkle count along AA', stability). Counts do not depend
on the machine's load, so a lever that changes them can be judged on a shared machine.

    python benchmarks/factorisations.py [--density 2] [--thin]
                                        [--stabilisation NAME=VALUE ...]
                                        [--solver auto|scipy|pardiso] [--out FILE]

``--density 2`` is the demo's local model (LM2), ``--density 5`` LM5; the settings of
``--stabilisation`` are those of :meth:`skwrinkle.solvers.Stabilisation.from_strings`
(e.g. ``newton_rate_check=8``). The JSON goes to ``--out`` (default: outside the
repository); ``benchmarks/results/factorisations.json`` holds the runs meant to be kept,
one entry per case name (``LM2``, ``LM2-newton_rate_check=8``, ...).
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

#: the outcome of a table row, by the start of its note (rows not accepted)
OUTCOMES = (("cut back: damped tangent indefinite", "cut back: damped tangent indefinite"),
            ("cut back: first increment past an instability", "cut back: first increment"),
            ("cut back: Newton", "cut back: Newton failed"),
            ("c increased", "failed: c increased"),
            ("c reduced", "redone: c reduced"),
            ("settle", "settle step too long"))


def outcome(row) -> str:
    """What became of a table row: "accepted", or why it was thrown away."""
    if row.accepted is not False:
        return "accepted"
    for start, name in OUTCOMES:
        if row.note.startswith(start):
            return name
    return "other: " + row.note.split(";")[0]


def run(density: int, thin: bool, options: list[str], solver_name: str) -> dict:
    """The local solve of GM1 + LM``density`` with the Stabilisation of ``options``."""
    from skwrinkle.globallocal import GlobalLocalResult, LocalOptions, local_model, solve_local
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers import LinearSolver, Stabilisation

    problem = CornerMembrane.thin() if thin else CornerMembrane()
    global_result = solve_global(problem)
    model = local_model(global_result, LocalOptions(density=density))
    solver = LinearSolver(solver_name)
    counted = [0]
    per_row = []

    def progress(row):
        done = solver.stats.factorisations
        per_row.append(done - counted[0])
        counted[0] = done

    t0 = time.perf_counter()
    result = solve_local(model, solver=solver, progress=progress,
                         stabilisation=Stabilisation.from_strings(options))
    seconds = time.perf_counter() - t0
    rows = []
    for row, factorisations in zip(result.path.table, per_row):
        rows.append({"step": row.step, "load_factor": row.load_factor,
                     "increment": row.increment, "iterations": row.iterations,
                     "factorisations": factorisations, "converged": row.converged,
                     "negative_pivots": row.negative_pivots, "outcome": outcome(row),
                     "note": row.note, "seconds": row.seconds})
    totals = {}
    for row in rows:
        entry = totals.setdefault(row["outcome"], {"rows": 0, "iterations": 0,
                                                   "factorisations": 0})
        entry["rows"] += 1
        entry["iterations"] += row["iterations"]
        entry["factorisations"] += row["factorisations"]
    summary = GlobalLocalResult(global_result, model, result).summary()
    local = summary.get("local", summary)
    keys = ("max_wrinkle_height_interior_um", "max_wrinkle_height_um", "wrinkle_count_AA",
            "stable")
    return {"density": density, "thin": thin, "unknowns": int(model.system.ndofs),
            "stabilisation": options, "solver": solver.name,
            "answers": {k: local.get(k) for k in keys},
            "iterations": result.path.newton_iterations,
            "factorisations": solver.stats.factorisations,
            "factorisations_after_the_table": solver.stats.factorisations - sum(per_row),
            "by_outcome": totals, "local_solve_s": seconds, "rows": rows}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=int, default=2)
    parser.add_argument("--thin", action="store_true", help="the 2 um sheet")
    parser.add_argument("--stabilisation", nargs="+", default=[], metavar="NAME=VALUE")
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--out", type=Path,
                        default=Path(tempfile.gettempdir()) / "skwrinkle-factorisations.json")
    args = parser.parse_args(argv)
    from skwrinkle.io import provenance, save_json

    case = f"LM{args.density}" + ("-2um" if args.thin else "") + "".join(
        f"-{item}" for item in args.stabilisation)
    entry = run(args.density, args.thin, args.stabilisation, args.solver)
    print(f"{case}: {entry['unknowns']} unknowns, {entry['iterations']} iterations, "
          f"{entry['factorisations']} factorisations, {entry['local_solve_s']:.1f} s; "
          f"answers {entry['answers']}")
    for name, total in entry["by_outcome"].items():
        print(f"  {name:40s} {total['rows']:4d} rows {total['iterations']:5d} iterations "
              f"{total['factorisations']:5d} factorisations")
    data = json.loads(args.out.read_text()) if args.out.exists() else {}
    cases = data.get("cases", {})
    cases[case] = entry
    save_json(args.out, {"benchmark": "where the factorisations of a stabilised local solve go",
                         "provenance": provenance(), "cases": cases})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
