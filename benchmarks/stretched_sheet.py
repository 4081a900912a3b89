r"""Wrinkles of the stretched clamped sheet over a sweep of thickness, against the
Cerda-Mahadevan scaling (VERIFICATION.md §6.1; issue 5 item 4).

The sheet, its boundary conditions and the wavelength measurement are those of
:mod:`skwrinkle.problems.stretched_sheet` (which ``tests/test_stretched_sheet.py``
verifies, so test and sweep are one problem): L x W = 280 x 140 mm, E = 1.3158 MPa,
nu = 0.49, nominal strain gamma = 0.08, half model with the mirror plane x = L/2,
random imperfection 1e-4 t. For each W/t the mesh has the same number of elements (7)
per Cerda-Mahadevan wavelength, so the discretisation error is the same fraction of
every wavelength and cannot bend the fitted exponent of

.. math::  \lambda = \frac{(2\pi L t)^{1/2}}{[3(1-\nu^2)\gamma]^{1/4}} \propto t^{1/2}.

**Two protocols.** The stretched sheet has many stable wrinkle patterns at one
stretch (they differ in the number of lobes), and which one a static solver ends in
depends on the path:

1. *quasi-static*: the plain stabilised run from the flat sheet. The wrinkles form at
   the onset (gamma ~ 0.018 (1000 t/W)^2, linear buckling) with the onset's wavelength,
   which does not depend on t, and then mostly keep their number while the stretch
   grows: far above the onset the wavelength lags behind the scaling;
2. *least energy*: seeded candidates. The stabilised run starts from the random
   imperfection plus a wrinkle-like seed of n half-waves across the width (amplitude
   1 t); at the final stretch the seed is removed in steps with Newton, and the
   stability of the unseeded state is checked. Among the stable states reached (and
   the quasi-static one) the one of least strain energy (all have the same boundary
   displacements and no loads, so this is the potential energy) estimates the ground
   state, which is what the energy argument of Cerda and Mahadevan describes. The seeds
   span 0.6-1.3 times the scaling's count of half-waves 2W/lambda_CM; the count the
   state settles to is measured, not imposed.

``--mesh-check`` repeats the least-energy candidate of the first thickness on a mesh
twice as fine.

    nice -n 10 /work/venv-fast/bin/python benchmarks/stretched_sheet.py
        [--slenderness 1000 1414 2000 2828 4000] [--strain 0.08] [--solver auto]
        [--seeds 5] [--spread 0.6 1.3] [--mesh-check]

Writes benchmarks/results/stretched_sheet.json (per candidate: mesh, unknowns, lobes,
wavelength and its ratio to the scaling, heights, energy, stability, solver counts,
seconds; the least-energy state of every thickness; the fitted exponents) and
benchmarks/results/stretched_sheet.png (w of the least-energy states on the whole
sheet, and lambda against t for both protocols).
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from skwrinkle.problems import stretched_sheet as sheet_problem
from skwrinkle.solvers import (LinearSolver, NonConvergenceError, Stabilisation, System,
                               load_stepping, newton, stability)

RESULTS = Path(__file__).resolve().parent / "results"
SLENDERNESS = (1000.0, 1414.0, 2000.0, 2828.0, 4000.0)


def _row(sheet, x, path, seconds, solver, label, **extra) -> dict:
    """The JSON row of a final state x of ``sheet``."""
    m = sheet.metrics(x)
    reference = sheet.wavelength_reference
    stats = path.solver_stats
    loading = [r for r in path.table if r.increment > 0]
    return {
        "label": label, "slenderness": sheet.width / sheet.thickness,
        "thickness": sheet.thickness, "strain": sheet.strain,
        "elements": sheet.model.nelements, "vertices": sheet.model.mesh.nvertices,
        "unknowns": sheet.model.ndofs,
        "lobes": m.count, "wavelength": m.wavelength,
        "wavelength_cerda_mahadevan": reference, "ratio": m.wavelength / reference,
        "max_height": m.max_height, "max_height_over_t": m.max_height / sheet.thickness,
        "peaks": m.peaks, "strain_energy": float(sheet.model.strain_energy(x)),
        "max_energy_ratio": float(np.nanmax(path.energy_ratio)),
        "increments": len(loading), "newton_iterations": path.newton_iterations,
        "factorisations": stats.factorisations, "factor_seconds": stats.factor_seconds,
        "solver": LinearSolver(solver).name, "seconds": seconds, **extra}


def _print(row):
    print(f"{row['label']:>14} W/t {row['slenderness']:6.0f} dofs {row['unknowns']:6d} "
          f"lobes {row['lobes']:2d} lambda {row['wavelength']:6.2f} CM "
          f"{row['wavelength_cerda_mahadevan']:6.2f} ratio {row['ratio']:.3f} "
          f"height {row['max_height_over_t']:5.2f} t E {row['strain_energy']:.10g} "
          f"stable {row['stable']} iters {row['newton_iterations']} {row['seconds']:.0f} s",
          flush=True)


def quasi_static(slenderness: float, strain: float, solver: str, label: str = "quasi-static",
                 **options) -> tuple[dict, object, np.ndarray]:
    """The plain stabilised run from the flat sheet with its random imperfection."""
    sheet = sheet_problem.stretched_sheet(slenderness, strain, **options)
    t0 = time.perf_counter()
    try:
        path = sheet_problem.stabilised_path(sheet, solver)
    except NonConvergenceError as err:
        print(f"  {label} W/t {slenderness:.0f}: {err}", flush=True)
        return {"label": label, "slenderness": slenderness, "failed": str(err),
                "stable": False}, sheet, err.x
    row = _row(sheet, path.x, path, time.perf_counter() - t0, solver, label,
               stable=bool(path.stable), options=options)
    _print(row)
    return row, sheet, path.x


def seed_pattern(sheet, half_waves: int, amplitude: float) -> np.ndarray:
    r"""A wrinkle-like initial shape with ``half_waves`` half-waves across the width,
    :math:`w_s = a \sin^2(\pi x/L)\cos(n\pi(y + W/2)/W)` (zero with zero slope at the
    clamp, zero slope at the mirror plane), as DKT vertex values (3, nvertices)."""
    x, y = sheet.model.mesh.p
    L, W = sheet.length, sheet.width
    k = half_waves * np.pi / W
    envelope, envelope_x = np.sin(np.pi * x / L) ** 2, np.pi / L * np.sin(2 * np.pi * x / L)
    phase = k * (y + W / 2)
    return amplitude * np.array([envelope * np.cos(phase), envelope_x * np.cos(phase),
                                 -envelope * k * np.sin(phase)])


SEED_REMOVAL = (0.5, 0.25, 0.1, 0.03, 0.0)


def seeded(slenderness: float, strain: float, half_waves: int, solver: str,
           amplitude_over_t: float = 1.0, **options) -> tuple[dict | None, object, np.ndarray]:
    """One candidate wrinkle pattern: the stabilised run from the sheet whose initial
    shape is its random imperfection plus :func:`seed_pattern` (amplitude 1 t), then
    the seed removed at the final stretch in steps s = 1 -> 0 (w0 = random + s seed,
    the total shape w0 + w carried over, Newton at each s), and the stability of the
    unseeded state checked. None if Newton fails on the way."""
    sheet = sheet_problem.stretched_sheet(slenderness, strain, **options)
    base = sheet.model
    seed = seed_pattern(sheet, half_waves, amplitude_over_t * sheet.thickness)
    t0 = time.perf_counter()
    linear = LinearSolver(solver)

    def system_of(model):
        s = sheet.system
        return System(model.ndofs, model.internal, model.zeros(), s.fixed, s.prescribed,
                      mass=model.lumped_mass(), energy=model.strain_energy)

    try:
        path = load_stepping(system_of(base.with_imperfection(base.w0 + seed)),
                             stabilisation=Stabilisation(), increment=0.05, max_increment=0.1,
                             solver=linear)
    except NonConvergenceError as err:
        print(f"  seed {half_waves}: {err}", flush=True)
        return None, sheet, err.x
    x, previous, iterations = path.x.copy(), 1.0, 0
    d = base.dofs
    for s in SEED_REMOVAL:
        system = system_of(base.with_imperfection(base.w0 + s * seed))
        for dofs, values in zip((d.w, d.w_x, d.w_y), seed):      # keep the total shape
            x[dofs] += (previous - s) * values
        result = newton(system, x, 1.0, solver=linear)
        iterations += result.iterations
        if not result.converged:
            print(f"  seed {half_waves}: Newton failed removing the seed at s = {s} "
                  f"({result.reason})", flush=True)
            return None, sheet, x
        x, previous = result.x, s
    check = stability(system, x, solver=linear)
    row = _row(sheet, x, path, time.perf_counter() - t0, solver, f"seed {half_waves}",
               stable=bool(check.stable), lowest_eigenvalue=float(check.eigenvalues[0]),
               seed_half_waves=half_waves, seed_amplitude_over_t=amplitude_over_t,
               removal_iterations=iterations, options=options)
    row["newton_iterations"] += iterations
    _print(row)
    return row, sheet, x


def minimum_energy(slenderness, strain, solver, seeds_per_case, spread):
    """The quasi-static state and seeded candidates around the Cerda-Mahadevan count
    (half-waves 2W/lambda_CM times ``spread``); the stable one of least strain energy
    (same boundary displacements, no loads: the potential energy) is the ground-state
    estimate."""
    rows, states = [], []
    row, sheet, x = quasi_static(slenderness, strain, solver)
    rows.append(row)
    states.append(x)
    if "failed" in row:                          # keep the list aligned: nothing to measure
        row.update(thickness=sheet.thickness, strain_energy=np.inf)
    n_cm = 2 * sheet.width / sheet.wavelength_reference
    for n in sorted({int(round(f * n_cm)) for f in np.linspace(*spread, seeds_per_case)}):
        row, _, x = seeded(slenderness, strain, n, solver)
        if row is not None:
            rows.append(row)
            states.append(x)
    stable = [k for k, r in enumerate(rows) if r["stable"]]
    best = min(stable, key=lambda k: rows[k]["strain_energy"])
    return rows, best, sheet, states[best]


def fitted_exponent(rows) -> tuple[float, float]:
    """Least-squares fit log lambda = p log t + log c; returns (p, c)."""
    t = np.array([r["thickness"] for r in rows])
    lam = np.array([r["wavelength"] for r in rows])
    p, logc = np.polyfit(np.log(t), np.log(lam), 1)
    return float(p), float(np.exp(logc))


def picture(cases, ground, history, exponents, path_png):
    """w contours of the least-energy states on the whole sheet (the half mirrored
    about x = L/2), and lambda(t) of both protocols against the scaling."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.tri import Triangulation

    from skwrinkle.plotting import save_figure

    n = len(cases)
    fig = plt.figure(figsize=(max(3.0 * n, 9.0), 7.5), constrained_layout=True)
    grid = fig.add_gridspec(2, n, height_ratios=[1.0, 1.3])
    for k, (sheet, x) in enumerate(cases):
        ax = fig.add_subplot(grid[0, k])
        mesh = sheet.model.mesh
        w = x[sheet.model.dofs.w] / sheet.thickness
        top = np.abs(w).max()
        for xs in (mesh.p[0], sheet.length - mesh.p[0]):            # the half and its mirror
            image = ax.tripcolor(Triangulation(xs, mesh.p[1], mesh.t.T), w, shading="gouraud",
                                 cmap="RdBu_r", vmin=-top, vmax=top, rasterized=True)
        ax.axvline(sheet.length / 2, color="k", lw=0.5, ls=":")
        ax.set_aspect("equal")
        ax.set_title(f"W/t = {sheet.width / sheet.thickness:.0f}", fontsize=9)
        ax.set_xlabel("x [mm]")
        if k == 0:
            ax.set_ylabel("y [mm]")
        fig.colorbar(image, ax=ax, orientation="horizontal", label="w / t", shrink=0.8)
    ax = fig.add_subplot(grid[1, :])
    t = np.array([r["thickness"] for r in ground])
    ref = np.array([r["wavelength_cerda_mahadevan"] for r in ground])
    tt = np.geomspace(t.min() / 1.2, t.max() * 1.2, 50)
    scale = ref[0] / np.sqrt(t[0])
    ax.loglog(tt, scale * np.sqrt(tt), "k-",
              label=r"Cerda–Mahadevan $(2\pi Lt)^{1/2}/[3(1-\nu^2)\gamma]^{1/4}$")
    ax.fill_between(tt, 0.8 * scale * np.sqrt(tt), 1.2 * scale * np.sqrt(tt), color="0.88",
                    label="±20 %")
    ax.loglog(t, [r["wavelength"] for r in ground], "o", color="C3", ms=7,
              label=f"least-energy stable state (exponent {exponents['ground']:.3f})")
    ax.loglog([r["thickness"] for r in history], [r["wavelength"] for r in history], "s",
              mfc="none", color="C0", ms=7,
              label=f"quasi-static stabilised run (exponent {exponents['history']:.3f})")
    ax.set_xlabel("t [mm]")
    ax.set_ylabel("wavelength λ at x = L/2 [mm]")
    ax.legend(fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    return save_figure(fig, path_png)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--slenderness", type=float, nargs="+", default=SLENDERNESS)
    parser.add_argument("--strain", type=float, default=sheet_problem.STRAIN)
    parser.add_argument("--solver", default="auto", choices=("auto", "pardiso", "scipy"))
    parser.add_argument("--seeds", type=int, default=5,
                        help="seeded candidates per thickness (0: quasi-static runs only)")
    parser.add_argument("--spread", type=float, nargs=2, default=(0.6, 1.3),
                        help="seed half-waves from/to these multiples of 2W/lambda_CM")
    parser.add_argument("--mesh-check", action="store_true",
                        help="repeat the first thickness's least-energy case on a finer mesh")
    parser.add_argument("--out", default=RESULTS / "stretched_sheet.json")
    args = parser.parse_args(argv)
    from skwrinkle.io import provenance, save_json

    cases, ground, history, candidates = [], [], [], []
    for slenderness in args.slenderness:
        if args.seeds:
            rows, best, sheet, x = minimum_energy(slenderness, args.strain, args.solver,
                                                  args.seeds, args.spread)
        else:
            row, sheet, x = quasi_static(slenderness, args.strain, args.solver)
            rows, best = [row], 0
        candidates.append(rows)
        history.append(rows[0])
        ground.append(rows[best])
        cases.append((sheet, x))
        print(f"  W/t {slenderness:.0f}: least energy = {rows[best]['label']} "
              f"(lambda / lambda_CM = {rows[best]['ratio']:.3f})", flush=True)
    history = [r for r in history if "failed" not in r]          # failed runs: in candidates
    exponents = {"ground": fitted_exponent(ground)[0],
                 "history": fitted_exponent(history)[0] if len(history) > 1 else float("nan")}
    far = [r for r in ground if r["slenderness"] >= 2000]
    if len(far) >= 2:
        exponents["ground, W/t >= 2000"] = fitted_exponent(far)[0]
    print("fitted exponents of lambda vs t (Cerda-Mahadevan 0.5): "
          + ", ".join(f"{k} {v:.3f}" for k, v in exponents.items()))
    print(f"{'W/t':>6} {'t':>7} {'dofs':>6} {'CM':>6} | {'least-energy':>12} {'ratio':>6} "
          f"{'lobes':>5} | {'quasi-static':>12} {'ratio':>6} {'lobes':>5}")
    quasi = {r["slenderness"]: r for r in history}
    for g in ground:
        h = quasi.get(g["slenderness"])
        last = (f"{h['wavelength']:12.2f} {h['ratio']:6.3f} {h['lobes']:5d}" if h else
                f"{'failed':>12}")
        print(f"{g['slenderness']:6.0f} {g['thickness']:7.4f} {g['unknowns']:6d} "
              f"{g['wavelength_cerda_mahadevan']:6.2f} | {g['wavelength']:12.2f} {g['ratio']:6.3f} "
              f"{g['lobes']:5d} | {last}")
    mesh_check = None
    if args.mesh_check:
        first, fine = ground[0], dict(elements_per_wavelength=14.0)
        if "seed_half_waves" in first:
            mesh_check = seeded(first["slenderness"], args.strain, first["seed_half_waves"],
                                args.solver, **fine)[0]
        else:
            mesh_check = quasi_static(first["slenderness"], args.strain, args.solver,
                                      **fine)[0]
        if mesh_check is not None:
            print(f"mesh check W/t {first['slenderness']:.0f}: lambda {first['wavelength']:.2f} "
                  f"-> {mesh_check['wavelength']:.2f} mm with twice the elements per wavelength")
    out = Path(args.out)
    png = picture(cases, ground, history, exponents, out.with_suffix(".png"))
    save_json(out, {
        "benchmark": "stretched clamped sheet: wrinkle wavelength vs thickness (Cerda-Mahadevan)",
        "set_up": {"length": sheet_problem.LENGTH, "width": sheet_problem.WIDTH,
                   "young": sheet_problem.YOUNG, "nu": sheet_problem.NU, "strain": args.strain,
                   "imperfection_over_t": sheet_problem.IMPERFECTION, "seed": sheet_problem.SEED,
                   "model": "half (mirror x = L/2), P1 x DKT, uniform right triangles, "
                            "7 elements per Cerda-Mahadevan wavelength",
                   "wavelength": "2 x mean distance of neighbouring lobe peaks of w(y) at x = L/2",
                   "seeds": args.seeds, "spread": args.spread,
                   "seed_removal": SEED_REMOVAL},
        "fitted_exponents": exponents,
        "least_energy": ground, "quasi_static": history, "candidates": candidates,
        "mesh_check": mesh_check,
        "picture": str(png), "cpus": os.cpu_count(), "provenance": provenance()})
    print(f"wrote {out} and {png}")


if __name__ == "__main__":
    main()
