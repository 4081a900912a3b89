"""Global/local against conventional (paper §IV.A): unknowns, wall time, Newton iterations
and peak memory of GM1 + LMd and of CMd at equal mesh density d.

    python benchmarks/globallocal.py [--densities 2 3] [--full] [--local-only 5] [--merge]
                                     [--solver auto] [--estimate 5] [--cache DIR | --no-cache]
                                     [--stabilisation NAME=VALUE ...] [--checkpoint]

Each case runs in its own process so that its peak memory (ru_maxrss) is its own. The
solved cases go into the cache of figures/fig04_05_global_local_vs_conventional.py
(:mod:`skwrinkle.studies.pairs`), so the figure re-plots them without solving again.
``--estimate`` extrapolates time and memory to another density by a power law in the
unknowns fitted to the measured ones. Prints a table and writes
benchmarks/results/globallocal.json.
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

import numpy as np

from skwrinkle.solvers import Stabilisation
from skwrinkle.studies import pairs

HERE = Path(__file__).parent
#: the cache folder of figures/fig04_05_global_local_vs_conventional.py
FIGURE_CACHE = HERE.parent / "figures" / "cache_fig04_05"


def run_case(kind: str, density: int, solver: str, cache: Path | None,
             stabilisation: list[str] = (), checkpoint: bool = False) -> dict:
    """Solve one case in a child process; its numbers (with its own peak memory)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "numbers.json"
        command = [sys.executable, __file__, "--case", kind, "--density", str(density),
                   "--solver", solver, "--numbers", str(out)]
        if stabilisation:
            command += ["--stabilisation", *stabilisation]
        if checkpoint:
            command += ["--checkpoint"]
        if cache is not None:
            command += ["--cache", str(cache)]
        t0 = time.perf_counter()
        subprocess.run(command, check=True)
        numbers = json.loads(out.read_text())
    numbers["process_seconds"] = time.perf_counter() - t0
    numbers["load_average_after"] = os.getloadavg()[0]
    return numbers


def child(kind: str, density: int, solver: str, cache: str | None, numbers_path: str,
          stabilisation: list[str] = (), checkpoint: bool = False):
    """Inside the child: solve, cache, write the numbers."""
    from skwrinkle.io import save_json
    from skwrinkle.solvers import print_progress

    settings = pairs.case_settings(kind, density, pairs.paper_problem(), stabilisation=(
        Stabilisation.from_strings(stabilisation) if stabilisation else None))
    ckpt = None
    if checkpoint:
        if cache is None:
            raise SystemExit("--checkpoint needs the cache folder (it writes beside the case)")
        ckpt = pairs.checkpoint_path(pairs.cache_path(Path(cache), settings))
    numbers, arrays = pairs.solve_case(settings, solver, print_progress, ckpt)
    if cache is not None:
        pairs.pair_cache(cache).save(pairs.case_name(settings), numbers, arrays)
    numbers["peak_memory_mb"] = pairs.peak_memory_mb()
    save_json(numbers_path, numbers)


def row_of(kind: str, numbers: dict) -> dict:
    row = {"model": f"{'LM' if kind == 'local' else 'CM'}{numbers['settings']['density']}",
           "kind": kind, "density": numbers["settings"]["density"],
           "shell_elements": numbers["counts"]["shell_elements"],
           "nodes": numbers["counts"]["nodes"], "unknowns": numbers["unknowns"],
           "free_unknowns": numbers["free_unknowns"], "increments": numbers["increments"],
           "newton_iterations": numbers["newton_iterations"],
           "setup_s": numbers["seconds"]["setup"], "solve_s": numbers["seconds"]["solve"],
           "wall_time_s": numbers["seconds"]["total"],
           "peak_memory_mb": numbers["peak_memory_mb"],
           "memory_at_start_mb": numbers["memory_at_start_mb"],
           "stable": numbers["stable"], "max_height_AA_um": numbers["aa_metrics"]["max_height_um"],
           "linear_solver": numbers["linear_solver"],
           "load_average_after": numbers.get("load_average_after"),
           "stabilisation_given": numbers["settings"].get("stabilisation")}
    if kind == "local":
        g = numbers["global"]
        row.update({"global_unknowns": g["dofs"], "global_elements": g["membrane_elements"],
                    "global_newton_iterations": g["newton_iterations"],
                    "global_wall_time_s": g["seconds"],
                    "global_plus_local_wall_time_s": numbers["seconds"]["with_global"],
                    "global_plus_local_newton_iterations":
                        g["newton_iterations"] + numbers["newton_iterations"]})
    return row


def shell_unknowns(kind: str, density: int) -> int:
    """Unknowns of LMd or CMd without building the shell: 5 per vertex (u, v, w, w_x, w_y),
    a pin rotation per pin vertex and 3 per cable tip."""
    from skwrinkle import meshes
    problem = pairs.paper_problem()
    if kind == "conventional":
        mesh = meshes.global_mesh(density, "tri")
        corners = 4
    else:
        from skwrinkle.boundaries import region_from_wrinkles
        from skwrinkle.problems.corner import solve_global
        region = region_from_wrinkles(solve_global(problem, max_iter=30), 3)
        tri = meshes.triangulated(region.base)
        elements = np.sort(np.concatenate([2 * region.elements, 2 * region.elements + 1]))
        mesh = meshes.local_mesh(elements, density, "tri", tri)
        corners = 1
    pin_vertices = corners * (2 * density + 1)
    return int(5 * mesh.nvertices + pin_vertices + 3 * corners)


def power_law(x, y, at):
    """y(at) from the fit log y = a + b log x (b, and the estimate)."""
    b, a = np.polyfit(np.log(x), np.log(y), 1)
    return float(b), float(np.exp(a + b * np.log(at)))


def estimate(rows: list, density: int) -> dict:
    """Extrapolated unknowns, wall time and peak memory at ``density``."""
    out = {}
    for kind in ("local", "conventional"):
        measured = [r for r in rows if r["kind"] == kind and r["density"] != density]
        if len(measured) < 2:
            continue
        n = shell_unknowns(kind, density)
        x = [r["unknowns"] for r in measured]
        time_exponent, seconds = power_law(x, [r["wall_time_s"] for r in measured], n)
        memory_exponent, memory = power_law(
            x, [r["peak_memory_mb"] - r["memory_at_start_mb"] for r in measured], n)
        out[f"{'LM' if kind == 'local' else 'CM'}{density}"] = {
            "unknowns": n, "wall_time_s": seconds, "time_exponent": time_exponent,
            "peak_memory_mb_above_start": memory, "memory_exponent": memory_exponent,
            "from": [r["model"] for r in measured]}
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--densities", type=int, nargs="*", default=[2, 3],
                        help="densities d of the LMd/CMd pairs (default 2 3)")
    parser.add_argument("--local-only", type=int, nargs="*", default=[],
                        help="densities of LMd alone (CMd estimated too costly)")
    parser.add_argument("--merge", action="store_true",
                        help="keep the rows of --out that this run does not measure again")
    parser.add_argument("--full", action="store_true", help="add d = 5 (LM5/CM5)")
    parser.add_argument("--solver", default="auto", help="linear solver: auto, pardiso, scipy")
    parser.add_argument("--estimate", type=int, nargs="*", default=[5],
                        help="densities to extrapolate time and memory to (default 5)")
    parser.add_argument("--cache", type=Path, default=FIGURE_CACHE,
                        help="the figure's cache folder to fill")
    parser.add_argument("--no-cache", action="store_true", help="do not write the cache")
    parser.add_argument("--out", type=Path, default=HERE / "results" / "globallocal.json")
    parser.add_argument("--stabilisation", nargs="*", default=[], metavar="NAME=VALUE",
                        help="Stabilisation options replacing the defaults, e.g. "
                             "accept_indefinite_below=inf saddle_kick=1e-4 (cached apart)")
    parser.add_argument("--checkpoint", action="store_true",
                        help="write a load-stepping checkpoint beside each case in the cache "
                             "and resume from it if one is there")
    parser.add_argument("--case", choices=("local", "conventional"), help=argparse.SUPPRESS)
    parser.add_argument("--density", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--numbers", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    cache = None if args.no_cache else args.cache
    if args.case:
        child(args.case, args.density, args.solver, None if cache is None else str(cache),
              args.numbers, args.stabilisation, args.checkpoint)
        return

    densities = sorted(set(args.densities + ([5] if args.full else [])))
    local_only = sorted(set(args.local_only) - set(densities))
    cases = [(d, kind) for d in densities for kind in ("local", "conventional")]
    cases += [(d, "local") for d in local_only]
    print(f"{'model':>5} {'shells':>7} {'unknowns':>9} {'incr':>5} {'iters':>6} {'wall s':>8} "
          f"{'peak MB':>8} {'max|w| AA µm':>13}", flush=True)
    rows = []
    for d, kind in sorted(cases):
        row = row_of(kind, run_case(kind, d, args.solver, cache, args.stabilisation,
                                    args.checkpoint))
        rows.append(row)
        extra = (f"  (+ GM1: {row['global_unknowns']} unknowns, "
                 f"{row['global_newton_iterations']} iterations, "
                 f"{row['global_wall_time_s']:.1f} s)" if kind == "local" else "")
        print(f"{row['model']:>5} {row['shell_elements']:7d} {row['unknowns']:9d} "
              f"{row['increments']:5d} {row['newton_iterations']:6d} {row['wall_time_s']:8.1f} "
              f"{row['peak_memory_mb']:8.0f} {row['max_height_AA_um']:13.2f}{extra}",
              flush=True)
    if args.merge and args.out.exists():
        measured = {r["model"] for r in rows}
        kept = [r for r in json.loads(args.out.read_text())["rows"] if r["model"] not in measured]
        rows = sorted(kept + rows, key=lambda r: (r["density"], r["kind"] != "local"))
    pairs = []
    for d in sorted({r["density"] for r in rows}):
        lm = next((r for r in rows if r["density"] == d and r["kind"] == "local"), None)
        cm = next((r for r in rows if r["density"] == d and r["kind"] == "conventional"), None)
        if lm is None or cm is None:
            continue
        pairs.append({"density": d,
                      "unknowns_ratio_CM_over_LM": cm["unknowns"] / lm["unknowns"],
                      "wall_time_ratio_CM_over_GM1_plus_LM":
                          cm["wall_time_s"] / lm["global_plus_local_wall_time_s"],
                      "peak_memory_ratio_CM_over_GM1_plus_LM":
                          cm["peak_memory_mb"] / lm["peak_memory_mb"]})
        print(f"d = {d}: CM/LM unknowns {pairs[-1]['unknowns_ratio_CM_over_LM']:.1f}x, wall time "
              f"{pairs[-1]['wall_time_ratio_CM_over_GM1_plus_LM']:.1f}x (GM1 + LM), peak memory "
              f"{pairs[-1]['peak_memory_ratio_CM_over_GM1_plus_LM']:.1f}x")
    estimates = {}
    for d in args.estimate or []:
        estimates.update({name: e for name, e in estimate(rows, d).items()
                          if name not in {r["model"] for r in rows}})
    for name, e in estimates.items():
        print(f"estimate {name}: {e['unknowns']} unknowns, ~{e['wall_time_s'] / 60:.0f} min "
              f"(time ~ n^{e['time_exponent']:.2f}), ~{e['peak_memory_mb_above_start']:.0f} MB "
              f"above the start (memory ~ n^{e['memory_exponent']:.2f}), from {e['from']}")
    from skwrinkle.io import provenance, save_json
    save_json(args.out, {
        "benchmark": "global/local (GM1 + LMd) against conventional (CMd), paper §IV.A problem",
        "problem": "t = 10 um, T1 = 22.5 N, T2 = 30 N, LBC1, imperfection 1e-4 t, seed 0",
        "machine_note": f"{os.cpu_count()} cores shared with other jobs (nice 10); "
                        f"load average at the end {os.getloadavg()[0]:.1f}",
        "rows": rows, "pairs": pairs, "estimates": estimates, "provenance": provenance()})
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
