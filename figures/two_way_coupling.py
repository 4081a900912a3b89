"""Two-way global/local coupling on the paper's problem (DESIGN.md §4.5b; figures/README.md,
*Two-way coupling*): GM1 + LM5 at 10 µm on the paper's 173.6 mm region, one-way (the
paper's procedure) against the mixed model (shell inside, membrane outside, one system)
and the non-intrusive iteration (Gendre et al. 2009), set beside CM5's committed
numbers (``fig04_05-stabilisation-<hash>.json`` and ``gamma_gap_sources-...json``;
CM5 is not solved again).

    python figures/two_way_coupling.py [--density 5] [--thickness-um 10|2]
                                       [--stabilisation NAME=VALUE ...]
                                       [--tolerance 1e-7] [--rtol 1e-11] [--solver auto]
                                       [--skip mixed|iterative ...] [--reuse JSON]
                                       [--one-way-seconds S] [--name SUFFIX]
                                       [--cache DIR] [--out DIR]

For each model: max |w| over the region and in its interior (further than four GM1
rows from the free edges, as in Figs. 4-5), along AA' and its wrinkle count, how far
Gamma moved from the one-way transfer, how much Gamma stretches and the gap at its two
free-edge ends to CM5 (CM5's end values from the committed one-way gaps), the
iterations and the wall times. Each stage checkpoints into ``--cache`` (default
/tmp/two_way_coupling) and resumes from there; ``--one-way-seconds`` gives the one-way
stage's wall time when it is resumed (that of the session that solved it), and
``--reuse`` copies the rows of the ``--skip``-ped models from an earlier JSON of the
same case. The iteration's shell re-solves use the stabilised continuation with the
same stabilisation. Writes two_way_coupling[-stabilisation-<hash>]-d<density>[-2um]
[<name>].json and .png into --out.
"""
from __future__ import annotations

import argparse
import json
from dataclasses import asdict
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import io, plotting  # noqa: E402
from skwrinkle.globallocal import (CouplingOptions, LocalOptions, ShellLocal,  # noqa: E402
                                   iterative_coupling, local_model, mixed_model,
                                   print_coupling_progress, solve_local, solve_mixed)
from skwrinkle.postprocess import wrinkle_metrics  # noqa: E402
from skwrinkle.problems.corner import CornerMembrane, solve_global  # noqa: E402
from skwrinkle.solvers import linear_solver, print_progress  # noqa: E402
from skwrinkle.studies.pairs import (in_region, paper_problem, percent, region_box,  # noqa: E402
                                    region_heights)

from pairs import stabilisation_of  # noqa: E402

HERE = Path(__file__).parent
PAPER_DIFFERENCE_PERCENT = 3.34
#: the one-way gap row of gamma_gap_sources' JSON that is GM1 (the global model here)
GM1_ROW = "GM1, P = 1e-3"


def stretch(points, uv) -> float:
    """How much the polyline ``points`` lengthens under ``uv`` (first order) [mm]."""
    tangent = np.diff(points, axis=1)
    tangent /= np.linalg.norm(tangent, axis=0)
    return float(np.sum(np.diff(uv, axis=1) * tangent))


def conventional_numbers(suffix: str, density: int) -> dict:
    """CM<density>'s heights, AA' metrics and run time (committed fig04_05 JSON) and its
    Gamma ends and stretch (committed gamma_gap_sources JSON, d = 5 only)."""
    path = HERE / f"fig04_05{suffix}.json"
    pairs = json.loads(path.read_text())["pairs"] if path.exists() else []
    pair = next((p for p in pairs if p["density"] == density), None)
    if pair is None:
        return {}
    comparison, conventional = pair["comparison"], pair["conventional"]
    numbers = {"heights_um": comparison["heights_um"]["conventional"],
               "max_height_AA_um": conventional["aa_metrics"]["max_height_um"],
               "wrinkle_count_AA": conventional["aa_metrics"]["count"],
               "unknowns": conventional["unknowns"],
               "wall_time_s": conventional["seconds"]["total"],
               "local_one_way_committed": {"heights_um": comparison["heights_um"]["local"],
                                           "wall_time_s": pair["local"]["seconds"]["with_global"]}}
    gap_file = HERE / f"gamma_gap_sources{suffix}.json"
    if density == 5 and gap_file.exists():
        scale = json.loads(gap_file.read_text())["paper_scale_against_CM5"]
        row = next(r for r in scale["rows"] if r["global"] == GM1_ROW)
        numbers["gamma_stretch_um"] = scale["conventional_gamma_stretch_um"]
        numbers["one_way_gamma_ends_gap_um"] = row["gamma_ends_gap_um"]
    return numbers


def measured(name, result, line, box, problem, uv, uv_one_way, gamma, seconds) -> dict:
    """The numbers of one model (heights as in Figs. 4-5)."""
    mesh = result.shell.mesh
    heights = region_heights({"p": mesh.p, "w": result.w}, box, problem)
    metrics = wrinkle_metrics(line.s, result.w_line)
    peak = mesh.p[:, np.argmax(np.where(in_region(mesh.p, box), np.abs(result.w), -1.0))]
    where = {"at_mm": peak.tolist(),
             "from_free_edge_mm": float(min(problem.side - peak[0], problem.side - peak[1])),
             "from_gamma_mm": float(min(peak[0] - box[0], peak[1] - box[1]))}
    return {"model": name, "heights_um": heights, "region_max": where,
            "max_height_AA_um": metrics.max_height * 1e3,
            "wrinkle_count_AA": metrics.count, "wavelength_AA_mm": metrics.wavelength,
            "gamma_shift_um": float(np.abs(uv - uv_one_way).max() * 1e3),
            "gamma_stretch_um": 1e3 * stretch(gamma, uv),
            "gamma_ends_um": [(uv[:, 0] * 1e3).tolist(), (uv[:, -1] * 1e3).tolist()],
            "stable": result.path.stable, "wall_time_s": seconds}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--density", type=int, default=5)
    parser.add_argument("--tolerance", type=float, default=1e-7)
    parser.add_argument("--rtol", type=float, default=CouplingOptions().rtol,
                        help="Newton's tolerance of the iteration's re-solves (on the "
                             "paper's LM5 the residual stops falling near 1e-10)")
    parser.add_argument("--solver", default="auto")
    parser.add_argument("--stabilisation", nargs="*", default=[
        "max_damping_increases=0", "energy_extrapolation=linear", "gradient_length=2",
        "negative_curvature_modes=16", "newton_rate_check=8"], metavar="NAME=VALUE",
        help="as LM5/CM5 of Figs. 4-5 were solved with (default: those of the committed "
             "-stabilisation-4b3993fe results)")
    parser.add_argument("--skip", nargs="*", default=[], choices=("mixed", "iterative"))
    parser.add_argument("--thickness-um", type=int, default=10, choices=(10, 2),
                        help="10: the paper's membrane; 2: CornerMembrane.thin() (T1 = 4.5 N, "
                             "T2 = 6 N)")
    parser.add_argument("--reuse", type=Path, default=None,
                        help="an earlier JSON of the same case whose rows of the --skip-ped "
                             "models are copied in")
    parser.add_argument("--one-way-seconds", type=float, default=None,
                        help="the one-way stage's wall time when it is resumed from --cache")
    parser.add_argument("--name", default="", help="a suffix of the output files")
    parser.add_argument("--cache", type=Path, default=Path("/tmp/two_way_coupling"))
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    stabilisation, suffix = stabilisation_of(args)
    args.cache.mkdir(parents=True, exist_ok=True)
    thin = "-2um" if args.thickness_um == 2 else ""
    tag = f"d{args.density}{suffix}{thin}"
    problem = paper_problem() if args.thickness_um == 10 else CornerMembrane.thin()
    solver = linear_solver(args.solver)
    print(f"two-way coupling, LM{args.density} on GM1, linear solver {solver.name}", flush=True)

    t0 = time.perf_counter()
    g = solve_global(problem, max_iter=30, solver=solver)
    t_global = time.perf_counter() - t0
    options = LocalOptions(density=args.density)
    model = local_model(g, options)
    boundary, line = model.boundary, model.boundary.region.aa_line()
    gamma, box = boundary.mesh.p[:, boundary.chain], region_box(
        {"region": {"size_mm": boundary.region.size}}, problem)
    stepping = dict(stabilisation=stabilisation, solver=solver, progress=print_progress)

    resumed = []

    def checkpoint(stage):
        path = args.cache / f"{stage}-{tag}.npz"
        if path.exists():
            resumed.append(stage)             # its wall time is then this session's only
        return {"checkpoint": path, "resume": path if path.exists() else None}

    t1 = time.perf_counter()
    one_way = solve_local(model, **stepping, **checkpoint("one-way"))
    t_one_way = time.perf_counter() - t1 + t_global
    if "one-way" in resumed and args.one_way_seconds is not None:
        t_one_way = args.one_way_seconds
    shells = [one_way]
    rows = [measured("one-way", one_way, line, box, problem, model.gamma_displacement,
                     model.gamma_displacement, gamma, t_one_way)]
    print(f"one-way: {rows[-1]['heights_um']}, {t_one_way:.0f} s", flush=True)
    coupling = None
    if "iterative" not in args.skip:
        t2 = time.perf_counter()
        files = checkpoint("iterative")
        local = ShellLocal(model, solver, solved=one_way, stabilisation=stabilisation,
                           progress=print_progress)
        result = iterative_coupling(g, local,
                                    CouplingOptions(tolerance=args.tolerance, rtol=args.rtol),
                                    solver=solver,
                                    progress=print_coupling_progress,
                                    checkpoint=files["checkpoint"], resume=files["resume"],
                                    metadata={"local": asdict(options), "tag": tag})
        t_iterative = time.perf_counter() - t2
        rows.append(measured("iterative", result.local, line, box, problem,
                             result.gamma_displacement, model.gamma_displacement, gamma,
                             t_one_way + t_iterative))
        coupling = result.summary()
        shells.append(result.local)
        rows[-1].update(iterations=result.iterations, coupling=coupling,
                        extra_wall_time_s=t_iterative)
        print(f"iterative: {rows[-1]['heights_um']}, {result.iterations} iterations, "
              f"{t_iterative:.0f} s more", flush=True)
    if "mixed" not in args.skip:
        t3 = time.perf_counter()
        mixed = solve_mixed(mixed_model(g, options, model), **stepping, **checkpoint("mixed"))
        t_mixed = time.perf_counter() - t3 + t_global
        shells.append(mixed.local)
        rows.append(measured("mixed", mixed.local, line, box, problem, mixed.gamma_displacement,
                             model.gamma_displacement, gamma, t_mixed))
        rows[-1].update(unknowns=int(mixed.model.system.ndofs), reactions_N=mixed.reactions)
        print(f"mixed: {rows[-1]['heights_um']}, {t_mixed:.0f} s", flush=True)
    if args.reuse is not None:
        earlier = {row["model"]: row for row in json.loads(args.reuse.read_text())["models"]}
        for name in args.skip:
            if name in earlier:
                row = {k: v for k, v in earlier[name].items() if k != "cost_vs_one_way"}
                rows.append({**row, "reused_from": args.reuse.name})   # its cost: there

    cm = {} if thin else conventional_numbers(suffix, args.density)
    for row in rows:
        if "reused_from" not in row:
            row["cost_vs_one_way"] = row["wall_time_s"] / t_one_way
        if not cm:
            continue
        row["interior_vs_CM_percent"] = percent(row["heights_um"]["interior"],
                                                cm["heights_um"]["interior"])
        row["region_vs_CM_percent"] = percent(row["heights_um"]["region"],
                                              cm["heights_um"]["region"])
        if "one_way_gamma_ends_gap_um" in cm:       # CM5's ends = one-way ends - one-way gap
            one_way_ends = np.array(rows[0]["gamma_ends_um"])
            cm_ends = one_way_ends - np.array(cm["one_way_gamma_ends_gap_um"])
            gap = np.array(row["gamma_ends_um"]) - cm_ends
            row["gamma_ends_gap_to_CM_um"] = gap.tolist()
            row["gamma_ends_gap_to_CM_norm_um"] = np.linalg.norm(gap, axis=1).tolist()
    data = {"figure": "two-way coupling", "density": args.density,
            "thickness_um": args.thickness_um, "one_way_wall_time_s": t_one_way,
            "paper_difference_percent": PAPER_DIFFERENCE_PERCENT,
            "region_size_mm": boundary.region.size, "gamma_length_mm": boundary.length,
            "local_unknowns": int(model.parts.ndofs), "global_wall_time_s": t_global,
            "linear_solver": solver.name, "tolerance": args.tolerance, "rtol": args.rtol,
            "stabilisation": None if stabilisation is None else stabilisation.changed(),
            "models": rows, "resumed_stages": resumed, "conventional_committed": cm, "provenance": io.provenance()}
    name = f"two_way_coupling{suffix}-d{args.density}{thin}{args.name}"
    io.save_json(args.out / f"{name}.json", data)

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.5), constrained_layout=True)
    for row, shell in zip([r for r in rows if "reused_from" not in r], shells):
        plotting.profile(line.s, shell.w_line, axes[0],
                         label=f"{row['model']}: interior {row['heights_um']['interior']:.1f} µm")
    axes[0].set_title(f"w along AA', LM{args.density} on GM1" + (
        f" (CM{args.density} interior {cm['heights_um']['interior']:.1f} µm)" if cm else ""))
    if coupling is None:
        axes[1].set_axis_off()                   # --skip iterative: no convergence to draw
    else:
        mismatch = coupling["mismatch_history"]
        axes[1].semilogy(np.arange(1, len(mismatch) + 1), mismatch, "o-")
        axes[1].set_xlabel("coupling iteration")
        axes[1].set_ylabel("mismatch on Γ / Γ force")
        axes[1].grid(alpha=0.3, which="both")
    plotting.save_figure(fig, args.out / f"{name}.png")
    print(json.dumps({r["model"]: {k: r.get(k) for k in ("heights_um", "interior_vs_CM_percent",
                                                         "wrinkle_count_AA", "gamma_shift_um",
                                                         "cost_vs_one_way")} for r in rows},
                     indent=1, default=float), flush=True)


if __name__ == "__main__":
    main()
