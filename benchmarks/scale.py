"""What the paper-scale runs cost, at this checkout and at a baseline commit, side by side
(issue 22): each case is run as a whole process with the same command at both commits,
in turn (this checkout first, then the baseline; with ``--repeat 2`` the second round in
the other order), so that the ratio holds when the machine is shared.

    python benchmarks/scale.py [--cases demo GM3 LM5-10um ...] [--baseline 79d1586]
                               [--python PY] [--python-default PY] [--out FILE]

Cases (``--cases``, default: the short ones, ``demo GM3 breakdown-LM2``):

========================  ==================================================================
demo                      ``skwrinkle demo`` with ``--python-default`` (the default install:
                          scipy's SuperLU, no pypardiso)
GM3                       ``skwrinkle global --density 3`` (the global analysis as shipped)
LM5-10um, LM5-2um,        ``skwrinkle local --density 5 | 12 [--thin]``: GM1 + LM5, LM9
LM9-2um
CM5-10um                  ``skwrinkle conventional --density 5``
breakdown-LMk             one process per commit: the global analysis on GM1, the local
                          model at density k (LM9: density 12 of the 2 um sheet, as
                          LM9-2um) and its stabilised solve, stopped after
                          ``--factorisations`` factorisations; the seconds per Newton
                          iteration of the shell kernel, the assembly (scatter), the
                          factorisation, the solve and everything else (glue)
========================  ==================================================================

With ``--stabilisation NAME=VALUE ...`` the local cases run through the API instead
(the CLI has no such option), with that :class:`~skwrinkle.solvers.Stabilisation` at both
commits. The processes other than ``demo`` run with ``--python`` (default: this interpreter; give
the one with the ``fast`` extra for PARDISO). Each row records the wall, user and system
seconds and the peak memory of the process (``os.wait4``), the load average before and
after, the linear solvers the interpreter has, and the answers (interior and largest
wrinkle height, wrinkle count along AA', stability; the global run's increments,
iterations and wrinkled area) read from the run's ``summary.json``. The baseline is a
``git worktree`` of ``--baseline`` under ``--trees`` (made when missing). The JSON goes to
``--out`` (default: outside the repository); ``benchmarks/results/`` holds the runs meant
to be kept.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BASELINE = "79d1586"
#: case -> (skwrinkle command line, uses the default-install interpreter)
COMMANDS = {
    "demo": (["demo"], True),
    "GM3": (["global", "--density", "3"], False),
    "LM5-10um": (["local", "--density", "5"], False),
    "LM5-2um": (["local", "--thin", "--density", "5"], False),
    "LM9-2um": (["local", "--thin", "--density", "12"], False),
    "CM5-10um": (["conventional", "--density", "5"], False),
}
#: the CLI as ``python -c`` (the baseline has no skwrinkle/__main__.py)
CLI = "import sys; from skwrinkle.cli import main; sys.exit(main())"
#: local cases -> (density, thin)
LOCAL_CASES = {"LM5-10um": (5, False), "LM5-2um": (5, True), "LM9-2um": (12, True)}
#: breakdown cases -> (density, thin): LM9 at 2 um as in the table's LM9-2um
BREAKDOWN_DENSITIES = {"LM2": (2, False), "LM3": (3, False), "LM5": (5, False),
                       "LM9": (12, True)}
SHORT_CASES = ["demo", "GM3", "breakdown-LM2"]
ALL_CASES = list(COMMANDS) + [f"breakdown-{k}" for k in BREAKDOWN_DENSITIES]


# ------------------------------------------------------------------ the trees

def baseline_tree(commit: str, trees: Path) -> Path:
    """A worktree of ``commit`` under ``trees`` (made with ``git worktree add --detach``
    when missing)."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", commit],
                         check=True, capture_output=True, text=True).stdout.strip()
    tree = trees / f"skwrinkle-{sha}"
    if not (tree / "skwrinkle").is_dir():
        trees.mkdir(parents=True, exist_ok=True)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(tree), sha],
                       check=True, capture_output=True)
    return tree


def commit_of(tree: Path) -> str:
    head = subprocess.run(["git", "-C", str(tree), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(tree), "status", "--porcelain", "--", "skwrinkle"],
                           capture_output=True, text=True).stdout.strip()
    return head + ("+changes" if dirty else "")


def solvers_of(python: str) -> list[str]:
    code = "import importlib.util as u; print('pardiso' if u.find_spec('pypardiso') else '')"
    out = subprocess.run([python, "-c", code], capture_output=True, text=True).stdout.strip()
    return ([out] if out else []) + ["scipy"]


# ------------------------------------------------------------------ one process

def timed(argv: list[str], env: dict, cwd: Path, log: Path, timeout: float | None) -> dict:
    """Run argv to its end; wall, user, sys seconds and peak memory of the process."""
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    with open(log, "w") as out:
        proc = subprocess.Popen(argv, env=env, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        except BaseException:
            proc.kill()
            raise
        proc.returncode = os.waitstatus_to_exitcode(status)
    wall = time.perf_counter() - t0
    if timeout is not None and wall > timeout:
        print(f"   (over the {timeout:.0f} s expected)", flush=True)
    return {"exit_code": proc.returncode, "wall_s": wall, "user_s": usage.ru_utime,
            "sys_s": usage.ru_stime, "peak_memory_MB": usage.ru_maxrss / 1024,
            "load_average": {"start": list(load0), "end": list(os.getloadavg())}}


def needs_force(python: str, tree: Path, command: str, cwd: Path) -> bool:
    """Whether this tree's CLI has ``--force`` (the size check came after the baseline).
    ``cwd`` must not hold a skwrinkle package (``python -c`` imports from it first)."""
    help_text = subprocess.run([python, "-c", CLI, command, "--help"], cwd=cwd,
                               env=_env(tree), capture_output=True, text=True).stdout
    return "--force" in help_text


def _env(tree: Path) -> dict:
    return dict(os.environ, PYTHONPATH=str(tree), MPLBACKEND="Agg")


def answers(summary: dict) -> dict:
    """The numbers the runs must agree on, from a summary.json."""
    local = summary.get("local", summary)
    keys = ("max_wrinkle_height_um", "max_wrinkle_height_interior_um",
            "max_wrinkle_height_AA_um", "wrinkle_count_AA", "stable")
    out = {k: local[k] for k in keys if k in local}
    if "local" in summary:
        out["local_newton"] = local.get("newton")
    glob = summary.get("global", summary)
    if "newton" in glob and "wrinkled_area_mm2" in summary:
        out["global_newton"] = glob["newton"]
        out["wrinkled_area_mm2"] = summary["wrinkled_area_mm2"]
    if "wall_time_s" in summary:
        out["stage_seconds"] = summary["wall_time_s"]
    return out


def run_command(case: str, tree: Path, python: str, scratch: Path) -> dict:
    args, _ = COMMANDS[case]
    out = scratch / f"{case}-{tree.name}"
    argv = [python, "-c", CLI, *args, "--out", str(out), "--quiet"]
    if case != "demo" and needs_force(python, tree, args[0], scratch):
        argv.append("--force")
    row = timed(argv, _env(tree), scratch, scratch / f"{case}-{tree.name}.log", None)
    summary = out / "summary.json"
    row["answers"] = answers(json.loads(summary.read_text())) if summary.exists() else None
    row["argv"] = ["skwrinkle", *argv[3:]]
    return row


def run_breakdown(case: str, tree: Path, python: str, scratch: Path, factorisations: int,
                  solver: str) -> dict:
    density, thin = BREAKDOWN_DENSITIES[case.split("-", 1)[1]]
    result = scratch / f"{case}-{tree.name}.json"
    argv = [python, str(Path(__file__).resolve()), "--child-breakdown", str(density),
            "--factorisations", str(factorisations), "--solver", solver, "--out", str(result),
            *(["--thin"] if thin else [])]
    row = timed(argv, _env(tree), scratch, scratch / f"{case}-{tree.name}.log", None)
    if result.exists():
        row["breakdown"] = json.loads(result.read_text())
    return row


def run_local_api(case: str, tree: Path, python: str, scratch: Path, stabilisation,
                  solver: str) -> dict:
    density, thin = LOCAL_CASES[case]
    result = scratch / f"{case}-{tree.name}.json"
    argv = [python, str(Path(__file__).resolve()), "--child-local", str(density),
            "thin" if thin else "paper", "--stabilisation", *stabilisation, "--solver", solver,
            "--out", str(result)]
    row = timed(argv, _env(tree), scratch, scratch / f"{case}-{tree.name}.log", None)
    row["answers"] = answers(json.loads(result.read_text())) if result.exists() else None
    row["stabilisation"] = list(stabilisation)
    return row


def child_local(density: int, thin: bool, options, solver_name: str, out: Path) -> None:
    """In the tree on PYTHONPATH: GM1 and the local model at ``density`` solved with a
    Stabilisation of ``options``; writes the pipeline's summary."""
    import inspect

    from skwrinkle.globallocal import GlobalLocalResult, LocalOptions, local_model, solve_local
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers import LinearSolver, Stabilisation

    t0 = time.perf_counter()
    problem = CornerMembrane.thin() if thin else CornerMembrane()
    global_result = solve_global(problem)
    model = local_model(global_result, LocalOptions(density=density))
    t1 = time.perf_counter()
    shell_solve = sys.modules[solve_local.__module__].solve_shell
    keyword = "solver" if "solver" in inspect.signature(shell_solve).parameters else "solve"
    result = solve_local(model, stabilisation=Stabilisation.from_strings(options),
                         **{keyword: LinearSolver(solver_name)})
    summary = GlobalLocalResult(global_result, model, result).summary()
    summary["wall_time_s"] = {"global_and_setup": t1 - t0, "local_solve": time.perf_counter() - t1}
    out.write_text(json.dumps(summary, default=float))


# ------------------------------------------------------------------ the breakdown child

class _Enough(BaseException):
    """Raised past the factorisations asked for (not an Exception: nothing catches it)."""


def child_breakdown(density: int, factorisations: int, solver_name: str, out: Path,
                    thin: bool = False) -> None:
    """In the tree on PYTHONPATH: GM1 (the 2 um sheet if ``thin``), the local model at
    ``density``, its solve stopped after ``factorisations`` factorisations; seconds by
    part."""
    import skwrinkle.assembly as assembly
    import skwrinkle.shell as shell
    from skwrinkle.globallocal import LocalOptions, local_model, solve_local
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers import LinearSolver

    problem = CornerMembrane.thin() if thin else CornerMembrane()
    model = local_model(solve_global(problem), LocalOptions(density=density))
    solver = LinearSolver(solver_name)
    seconds = {"internal": 0.0, "assembly": 0.0}
    counts = {"internal": 0, "factorisations": 0}
    depth = [0]

    def timing(function, key):
        def wrapper(*args, **kwargs):
            depth[0] += 1
            t0 = time.perf_counter()
            try:
                return function(*args, **kwargs)
            finally:
                depth[0] -= 1
                if depth[0] == 0 or key == "assembly":
                    seconds[key] += time.perf_counter() - t0
                    counts[key] = counts.get(key, 0) + 1
        return wrapper

    shell.ShellModel.internal = timing(shell.ShellModel.internal, "internal")
    assembly.Scatter.matrix = timing(assembly.Scatter.matrix, "assembly")
    assembly.Scatter.vector = timing(assembly.Scatter.vector, "assembly")
    name = "factorise" if hasattr(LinearSolver, "factorise") else "factorize"
    original = getattr(LinearSolver, name)

    def factorise(self, A, *args, **kwargs):
        if counts["factorisations"] >= factorisations:
            raise _Enough
        counts["factorisations"] += 1
        return original(self, A, *args, **kwargs)
    setattr(LinearSolver, name, factorise)
    t0 = time.perf_counter()
    import inspect
    shell_solve = sys.modules[solve_local.__module__].solve_shell      # the baseline's: solve=
    keyword = "solver" if "solver" in inspect.signature(shell_solve).parameters else "solve"
    try:
        solve_local(model, **{keyword: solver})
        finished = True
    except _Enough:
        finished = False
    total = time.perf_counter() - t0
    stats = solver.stats
    factor = stats.factor_seconds + stats.analysis_seconds
    # the scatter runs inside ShellModel.internal: its seconds are assembly, not kernel
    parts = {"kernel": seconds["internal"] - seconds["assembly"],
             "assembly": seconds["assembly"], "factorisation": factor,
             "solve": stats.solve_seconds}
    parts["glue"] = total - sum(parts.values())
    n = max(counts["factorisations"], 1)
    per = {k: v / n for k, v in parts.items()}
    per["all_but_factorisation_and_solve_over_factorisation"] = (
        (parts["kernel"] + parts["assembly"] + parts["glue"]) / factor if factor else None)
    out.write_text(json.dumps({
        "density": density, "thin": thin, "unknowns": int(model.system.ndofs),
        "solver": solver.name,
        "factorisations": counts["factorisations"], "finished": finished,
        "internal_calls": counts["internal"], "seconds": parts, "total_s": total,
        "per_factorisation_s": per}, indent=1))


# ------------------------------------------------------------------ main

def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", nargs="+", choices=ALL_CASES, default=SHORT_CASES)
    parser.add_argument("--baseline", default=BASELINE, help="the commit to compare with")
    parser.add_argument("--trees", type=Path, default=Path(tempfile.gettempdir()),
                        help="where the baseline's worktree is made")
    parser.add_argument("--python", default=sys.executable,
                        help="interpreter of the runs (the one with the fast extra)")
    parser.add_argument("--python-default", default=sys.executable,
                        help="interpreter of the demo (the default install: no pypardiso)")
    parser.add_argument("--repeat", type=int, default=1, help="rounds (alternating order)")
    parser.add_argument("--factorisations", type=int, default=60,
                        help="breakdown cases: stop after this many factorisations")
    parser.add_argument("--solver", default="auto", help="breakdown cases: linear solver")
    parser.add_argument("--out", type=Path,
                        default=Path(tempfile.gettempdir()) / "skwrinkle-scale.json")
    parser.add_argument("--stabilisation", nargs="+", default=None, metavar="NAME=VALUE",
                        help="local cases: run through the API (not the CLI) with these "
                             "Stabilisation options, at both commits, e.g. gradient_length=2 "
                             "energy_extrapolation=linear max_damping_increases=0")
    parser.add_argument("--child-breakdown", type=int, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--child-local", nargs=2, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--thin", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child_breakdown is not None:
        return child_breakdown(args.child_breakdown, args.factorisations, args.solver, args.out,
                               args.thin)
    if args.child_local is not None:
        return child_local(int(args.child_local[0]), args.child_local[1] == "thin",
                           args.stabilisation, args.solver, args.out)

    sys.path.insert(0, str(ROOT))
    from skwrinkle.io import provenance, save_json

    trees = {"head": ROOT, "baseline": baseline_tree(args.baseline, args.trees)}
    commits = {k: commit_of(t) for k, t in trees.items()}
    data = json.loads(args.out.read_text()) if args.out.exists() else {}
    rows = data.get("results", {})
    scratch = Path(tempfile.mkdtemp(prefix="skwrinkle-scale-"))
    print(f"head {commits['head']}, baseline {commits['baseline']}; logs in {scratch}", flush=True)
    for case in args.cases:
        python = args.python_default if COMMANDS.get(case, (None, False))[1] else args.python
        runs = {"head": [], "baseline": []}
        for round_ in range(args.repeat):
            order = ("head", "baseline") if round_ % 2 == 0 else ("baseline", "head")
            for which in order:
                if case in LOCAL_CASES and args.stabilisation:
                    row = run_local_api(case, trees[which], python, scratch,
                                        args.stabilisation, args.solver)
                elif case in COMMANDS:
                    row = run_command(case, trees[which], python, scratch)
                else:
                    row = run_breakdown(case, trees[which], python, scratch,
                                        args.factorisations, args.solver)
                runs[which].append(row)
                print(f"{case} at {which} ({commits[which]}): {row['wall_s']:.1f} s, "
                      f"peak {row['peak_memory_MB']:.0f} MB, exit {row['exit_code']}, load "
                      f"{row['load_average']['start'][0]:.2f}", flush=True)
        ratios = [h["wall_s"] / b["wall_s"] for h, b in zip(runs["head"], runs["baseline"])]
        rows[case] = {"python": python, "linear_solvers": solvers_of(python),
                      "commits": commits, "head": runs["head"], "baseline": runs["baseline"],
                      "wall_ratio_head_over_baseline": ratios}
        print(f"{case}: head/baseline wall {', '.join(f'{r:.3f}' for r in ratios)}", flush=True)
        save_json(args.out, {"provenance": provenance(), "cpus": os.cpu_count(),
                             "results": rows})
    print(f"wrote {args.out}", flush=True)


if __name__ == "__main__":
    main()
