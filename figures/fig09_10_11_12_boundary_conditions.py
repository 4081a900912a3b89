"""Figs. 9-12: the effect of the local boundary conditions LBC1-3 (Fig. 8): w contours
for t = 10 um (Fig. 9) and 2 um (Fig. 10), and w along AA' for LBC1-3 zoomed to the
second quarter of AA' (Figs. 11 and 12), GM1 x LM at one density.

    python figures/fig09_10_11_12_boundary_conditions.py [--quick | --full]
                                    [--thickness 10 2] [--density 5] [--cached-only]

--quick: density 1 (LM1); default: density 5 (LM5, the mesh of the paper's Figs. 4-5);
--full: density 12 (LM9). Cached in figures/_cache/ (skwrinkle.studies). Writes
fig09_lbc_contours_10um.png, fig10_lbc_contours_2um.png, fig11_lbc_profiles_10um.png,
fig12_lbc_profiles_2um.png and fig09_12.json next to this script.
"""
from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from skwrinkle import plotting, studies  # noqa: E402
from skwrinkle.globallocal import LocalOptions  # noqa: E402

import common  # noqa: E402

FIGURE = {10: (9, 11), 2: (10, 12)}


def differences(results) -> dict:
    """How far LBC2 and LBC3 are from LBC1: max heights (interior) and the largest
    difference of w along AA' (interior part and second quarter), relative to LBC1's
    max height there."""
    base = results[0]
    _, on_line = common.interior(base)
    quarter = (base.s >= 0.25 * base.s[-1]) & (base.s <= 0.5 * base.s[-1])
    w0 = np.asarray(base.w_line)
    out = {}
    for r in results[1:]:
        w = np.asarray(r.w_line)
        out[f"{r.case.options.lbc}_vs_{base.case.options.lbc}"] = {
            "AA_interior_max_abs_diff_um": float(np.abs(w - w0)[on_line].max() * 1e3),
            "AA_interior_rel_diff": float(np.abs(w - w0)[on_line].max() / np.abs(w0[on_line]).max()),
            "AA_second_quarter_max_abs_diff_um": float(np.abs(w - w0)[quarter].max() * 1e3),
            "AA_second_quarter_rel_diff": float(np.abs(w - w0)[quarter].max()
                                                / np.abs(w0[quarter]).max()),
        }
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    common.add_common_options(parser, "density 1 (LM1)", "density 12 (LM9)")
    common.add_density_option(parser)
    args = parser.parse_args(argv)
    density = common.density(args)
    numbers = {}
    for t in (int(t) for t in args.thickness):
        cases = studies.boundary_condition_study(common.problem(t), density, options=LocalOptions())
        results = common.run(cases, args)
        if any(r is None for r in results):
            print(f"t = {t} µm: not every LBC is cached, no figure")
            continue
        ms = [common.metrics(r) for r in results]
        numbers[f"{t}um"] = {"density": density, "results": ms, "differences": differences(results)}
        print(f"t = {t} µm, density {density}")
        for m in ms:
            print("  " + common.fmt(m))
        for k, v in numbers[f"{t}um"]["differences"].items():
            print(f"  {k}: max |Δw| along AA' (interior) {v['AA_interior_max_abs_diff_um']:.3f} µm "
                  f"({100 * v['AA_interior_rel_diff']:.1f} %), second quarter "
                  f"{v['AA_second_quarter_max_abs_diff_um']:.3f} µm "
                  f"({100 * v['AA_second_quarter_rel_diff']:.1f} %)")
        fc, fp = FIGURE[t]
        T1, T2 = common.PAPER_LOADS[t]
        vmax = max(m["interior_max_height_um"] for m in ms)
        fig, axs = plt.subplots(1, 3, figsize=(17, 5.2), constrained_layout=True)
        for ax, r, m, letter in zip(axs, results, ms, "abc"):
            common.contour(ax, r, vmax=vmax, title=(
                f"{letter}) {r.case.options.lbc}: w {m['interior_w_min_um']:.2f} .. "
                f"{m['interior_w_max_um']:.2f} µm inside the dotted line\n(region "
                f"{m['region_w_min_um']:.1f} .. {m['region_w_max_um']:.1f} µm)"))
        fig.suptitle(f"Fig. {fc}: t = {t} µm, T1 = {T1:g} N, T2 = {T2:g} N, GM1 × "
                     f"LM density {density} "
                     f"({ms[0]['unknowns']} unknowns)", fontsize=10)
        plotting.save_figure(fig, args.out / f"fig{fc:02d}_lbc_contours_{t}um.png", dpi=100)

        fig, axs = plt.subplots(1, 2, figsize=(13, 4), constrained_layout=True,
                                gridspec_kw={"width_ratios": [1.3, 1]})
        common.profiles(axs[0], results)
        axs[0].set_title(f"w along AA' (t = {t} µm, density {density})", fontsize=9)
        L = results[0].s[-1]
        common.profiles(axs[1], results, zoom=(0.25 * L, 0.5 * L))
        axs[1].set_title(f"Fig. {fp}: second quarter of AA', s = {0.25 * L:.0f} .. "
                         f"{0.5 * L:.0f} mm", fontsize=9)
        plotting.save_figure(fig, args.out / f"fig{fp:02d}_lbc_profiles_{t}um.png", dpi=110)
    common.save_results(args.out / "fig09_12.json", {"edge_band_mm": common.EDGE_BAND,
                                                     "results": numbers})


if __name__ == "__main__":
    main()
