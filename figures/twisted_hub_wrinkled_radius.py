"""The twisted-hub annulus (Stein & Hedgepeth's tension field): the wrinkled radius of the
global analysis against the tension-field closed form on a mesh sequence, the fitted
rate, and the wrinkle map with the spiral tension directions.

    python figures/twisted_hub_wrinkled_radius.py [--quick] [--rings 8 16 32 64] [--out DIR]

Writes twisted_hub.json, twisted_hub_convergence.png and twisted_hub_wrinkle_map.png
(next to this script unless --out).
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import io, plotting
from skwrinkle.materials import WRINKLED
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import (TwistedHub, taut_field_radius, tension_angle,
                                            wrinkled_area_radius, wrinkled_radius)

HERE = Path(__file__).parent


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="8, 16 and 32 rings only")
    parser.add_argument("--rings", type=int, nargs="+", default=[8, 12, 16, 24, 32, 48, 64])
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    rings = [8, 16, 32] if args.quick else args.rings
    hub = TwistedHub()
    field = hub.tension_field()
    rows, results = [], {}
    for n in rings:
        problem = TwistedHub(radial_divisions=n)
        t0 = time.perf_counter()
        result = solve_description(problem.description())
        seconds = time.perf_counter() - t0
        L = wrinkled_radius(result, hub.E, hub.nu)
        radius, angle = tension_angle(result)
        wrinkled = result.membrane.state == WRINKLED
        angle_error = np.degrees(np.abs(angle[wrinkled] - field.angle(radius[wrinkled])))
        rows.append({"rings": n, "h_mm": (hub.R_out - hub.R_in) / n,
                     "elements": int(result.membrane.mesh.nelements),
                     "wrinkled_radius_mm": L, "error_mm": L - field.L,
                     "wrinkled_area_radius_mm": wrinkled_area_radius(result, hub.R_in),
                     "taut_field_radius_mm": taut_field_radius(result, hub)[0],
                     "angle_error_mean_deg": float(angle_error.mean()),
                     "angle_error_max_deg": float(angle_error.max()),
                     "newton_iterations": result.path.newton_iterations, "seconds": seconds})
        results[n] = result
        print(f"{n:3d} rings, {rows[-1]['elements']:6d} quads: L = {L:.5f} mm "
              f"(tension field {field.L:.5f}, error {L - field.L:+.2e}; from the taut field "
              f"{rows[-1]['taut_field_radius_mm'] - field.L:+.2e}); tension angle error "
              f"mean {angle_error.mean():.2f}, max {angle_error.max():.2f} deg; "
              f"{seconds:.1f} s", flush=True)
    h = np.array([r["h_mm"] for r in rows])
    error = np.abs([r["error_mm"] for r in rows])
    rate = float(np.polyfit(np.log(h), np.log(error), 1)[0])
    taut_error = np.abs([r["taut_field_radius_mm"] - field.L for r in rows])
    taut_rate = float(np.polyfit(np.log(h), np.log(taut_error), 1)[0])
    angle_rate = float(np.polyfit(np.log(h), np.log([r["angle_error_mean_deg"] for r in rows]), 1)[0])
    print(f"fitted rate of |L_h - L|: {rate:.2f} (sign change), {taut_rate:.2f} (taut field); "
          f"of the mean angle error: {angle_rate:.2f}")

    fig, ax = plt.subplots(figsize=(5.5, 4), constrained_layout=True)
    ax.loglog(h, error, "o-", label="|L_h - L| (trial-stress sign change)")
    ax.loglog(h, np.abs([r["wrinkled_area_radius_mm"] - field.L for r in rows]), "s--",
              label="|L_h - L| (wrinkled area)")
    ax.loglog(h, taut_error, "^-", label=f"|L_h - L| (taut-field fit), rate {taut_rate:.2f}")
    ax.loglog(h, error[0] * (h / h[0])**rate, "k:", label=f"fitted rate {rate:.2f}")
    ax.set_xlabel("radial element size h [mm]")
    ax.set_ylabel("wrinkled radius error [mm]")
    ax.set_title(f"twisted hub: L = {field.L:.4f} mm (tension field)")
    ax.legend(fontsize=8)
    plotting.save_figure(fig, args.out / "twisted_hub_convergence.png")

    finest = results[rings[-1]]
    fig, ax = plt.subplots(figsize=(6.5, 6.5), constrained_layout=True)
    plotting.wrinkle_map(finest.membrane, ax)
    x = np.asarray(finest.membrane.basis.global_coordinates())[:, :, 0]
    d = finest.membrane.direction[:, :, 0]
    shown = np.flatnonzero(finest.membrane.state[:, 0] == WRINKLED)
    shown = shown[::max(1, shown.size // 250)]
    ax.quiver(x[0, shown], x[1, shown], d[0, shown], d[1, shown], pivot="middle",
              headwidth=0, headlength=0, headaxislength=0, scale=30, width=0.003)
    ax.add_patch(plt.Circle((0, 0), field.L, fill=False, ls="--", color="k"))
    ax.set_xlim(-2.2, 2.2)
    ax.set_ylim(-2.2, 2.2)
    ax.set_title(f"{rings[-1]} rings: tension directions, tension-field radius (dashed)", pad=28)
    plotting.save_figure(fig, args.out / "twisted_hub_wrinkle_map.png")
    io.save_json(args.out / "twisted_hub.json", {
        "problem": {k: getattr(hub, k) for k in ("R_in", "R_out", "N_out", "torque", "E", "nu",
                                                "thickness", "penalty")},
        "tension_field": {"L_mm": field.L, "A": field.A, "B": field.B, "K": field.K,
                          "onset_torque": hub.onset_torque},
        "sequence": rows, "fitted_rate": rate, "taut_field_fitted_rate": taut_rate, "angle_fitted_rate": angle_rate,
        "provenance": io.provenance()})


if __name__ == "__main__":
    main()
