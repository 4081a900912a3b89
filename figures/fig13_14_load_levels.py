r"""Figs. 13-14: the effect of the load level on the wrinkles at corner 3: t = 10 um at
(T1, T2) = (22.5, 3) and (22.5, 30) N (Fig. 13), t = 2 um at (4.5, 0.06), (4.5, 0.6)
and (4.5, 6) N (Fig. 14; the caption is partly lost, see figures/README.md for why
these three), GM1 x LM at one density.

    python figures/fig13_14_load_levels.py [--quick | --full] [--thickness 10 2]
                                           [--density 5] [--cached-only]

--quick: density 1 (LM1); default: density 5 (LM5); --full: density 12 (LM9).

At the reduced loads the global analysis wrinkles most of the membrane, and the
automatic region (wrinkled extent + 50 mm) would not fit in the quadrant, so every load
level uses the same local region: the 175 mm corner patch of GM1 (624 elements, the
region the automatic choice gives at the full loads; checked below).

The reduced loads are solved by static increments of trust_region_newton from the
start (``--stabilisation trust_region=always`` added beneath the options given): the
corner is close to slack there, and the damped increments crawl or fail
(figures/README.md, *Load levels*). The JSON also records, per load, the shortening the
global membrane leaves to the wrinkles in the patch
(:func:`skwrinkle.postprocess.excess_strain`) and the wave amplitude it implies,
:math:`A = (\lambda/\pi)\sqrt{\varepsilon_w}` with the wavelength found along AA'.
Cached in figures/_cache/ (skwrinkle.studies). Writes fig13_load_levels_10um.png,
fig14_load_levels_2um.png and fig13_14.json next to this script.
"""
from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from skwrinkle import plotting  # noqa: E402
from skwrinkle.globallocal import LocalOptions  # noqa: E402
from skwrinkle.meshes import DEFAULT_PATCH_SIZE  # noqa: E402
from skwrinkle.studies import Case  # noqa: E402

import common  # noqa: E402

LOADS = {10: [(22.5, 3.0), (22.5, 30.0)],
         2: [(4.5, 0.06), (4.5, 0.6), (4.5, 6.0)]}
PAPER = {10: ["±0.0009 µm (nucleation; the imperfection shows)", "24.1 / −24.0 µm"],
         2: ["three panels: 15.2/−15.4, 12.2/−12.3, 5.53/−5.35 µm", "", ""]}
FIGURE = {10: 13, 2: 14}


def reduced(case) -> bool:
    """Whether a case is one of the reduced loads (not the paper's full load)."""
    t = round(case.problem.thickness * 1e3)
    return (case.problem.T1, case.problem.T2) != common.PAPER_LOADS[t]


def solve(cases, args) -> list:
    """common.run, the reduced loads by trust-region increments (see the docstring)."""
    full = [c for c in cases if not reduced(c)]
    low = [c for c in cases if reduced(c)]
    static = argparse.Namespace(**{**vars(args), "stabilisation": ["trust_region=always"]
                                   + list(args.stabilisation)})
    done = dict(zip(full, common.run(full, args) if full else []))
    done.update(zip(low, common.run(low, static) if low else []))
    return [done[c] for c in cases]


def excess_length(problem, wavelength_mm: float) -> dict:
    r"""What the global membrane leaves to the wrinkles in the corner patch: area
    fractions of the states, the excess strain (mean over the wrinkled points, and its
    largest) and the amplitudes :math:`(\lambda/\pi)\sqrt{\varepsilon_w}` they imply
    for waves of the given length."""
    import numpy as np

    from skwrinkle.boundaries import corner_patch
    from skwrinkle.materials import SLACK, TAUT, WRINKLED
    from skwrinkle.postprocess import excess_strain
    from skwrinkle.problems.corner import solve_global

    membrane = solve_global(problem, max_iter=30).membrane
    elements = corner_patch(membrane.mesh, 3, DEFAULT_PATCH_SIZE).elements
    state, area = membrane.state[elements], membrane.basis.dx[elements]
    excess = excess_strain(membrane, problem.nu)[elements]
    wrinkled = state == WRINKLED
    mean = float((excess * area)[wrinkled].sum() / area[wrinkled].sum()) if wrinkled.any() else 0.0
    top = float(excess[wrinkled].max()) if wrinkled.any() else 0.0
    return {"area_fraction": {name: float(area[state == k].sum() / area.sum())
                              for name, k in (("taut", TAUT), ("wrinkled", WRINKLED),
                                              ("slack", SLACK))},
            "excess_strain_mean": mean, "excess_strain_max": top,
            "wavelength_mm": wavelength_mm,
            "amplitude_mean_um": 1e3 * wavelength_mm / np.pi * np.sqrt(mean),
            "amplitude_max_um": 1e3 * wavelength_mm / np.pi * np.sqrt(top)}


def cases(t: int, density: int) -> list:
    out = []
    for T1, T2 in LOADS[t]:
        full = (T1, T2) == common.PAPER_LOADS[t]
        # the full loads: the automatic region (same as Figs. 6-12, shares their cache)
        options = LocalOptions(density=density, size=None if full else DEFAULT_PATCH_SIZE)
        out.append(Case(common.problem(t, T1, T2), options, label=f"T1 = {T1:g} N, T2 = {T2:g} N"))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common.add_common_options(parser, "density 1 (LM1)", "density 12 (LM9)")
    common.add_density_option(parser)
    args = parser.parse_args(argv)
    density = common.density(args)
    numbers = {}
    for t in (int(t) for t in args.thickness):
        results = solve(cases(t, density), args)
        results = [r for r in results if r is not None]
        if not results:
            continue
        regions = {r.summary["local_region"]["global_elements"] for r in results}
        if len(regions) != 1:
            raise RuntimeError(f"the load levels use different local regions: {regions}")
        ms = [common.metrics(r) for r in results]
        for m, r in zip(ms, results):
            m["excess_length"] = excess_length(r.case.problem, m["AA_interior_wavelength_mm"])
        numbers[f"{t}um"] = {"density": density, "region_global_elements": regions.pop(),
                             "results": ms}
        print(f"t = {t} µm, density {density}")
        for m in ms:
            print("  " + common.fmt(m))
        fig, axs = plt.subplots(1, len(results), figsize=(6 * len(results), 5.3),
                                constrained_layout=True, squeeze=False)
        for ax, r, m, letter in zip(axs[0], results, ms, "abc"):
            top = m["interior_max_height_um"]
            digits = 4 if top < 0.01 else 2
            common.contour(ax, r, title=(
                f"{letter}) {r.case.label}: w {m['interior_w_min_um']:.{digits}f} .. "
                f"{m['interior_w_max_um']:.{digits}f} µm inside the dotted line\n(region "
                f"{m['region_w_min_um']:.{digits}g} .. {m['region_w_max_um']:.{digits}g} µm; "
                f"{m['AA_interior_count']} lobes on AA')"))
        fig.suptitle(f"Fig. {FIGURE[t]}: load levels, t = {t} µm, GM1 × LM density {density} "
                     f"({ms[0]['unknowns']} unknowns), each panel on its own colour scale",
                     fontsize=10)
        plotting.save_figure(fig, args.out / f"fig{FIGURE[t]}_load_levels_{t}um.png", dpi=100)
    common.save_results(args.out / "fig13_14.json", {"edge_band_mm": common.EDGE_BAND,
                                               "loads": {f"{t}um": LOADS[t] for t in LOADS},
                                               "paper": {f"{t}um": PAPER[t] for t in PAPER},
                                               "results": numbers})


if __name__ == "__main__":
    main()
