"""The sheared rectangular membrane (Wong & Pellegrino 2006): the global wrinkle map with
the tension directions (45 degrees in the middle, fans by the free edges), the middle's
stress against the homogeneous tension field for longer and longer panels, and the
wrinkle estimates across the middle.

    python figures/sheared_rectangle_wrinkle_map.py [--quick] [--out DIR]

Writes sheared_rectangle.json and sheared_rectangle_wrinkle_map.png (next to this script
unless --out).
"""
from __future__ import annotations

import argparse
import time
from dataclasses import asdict, replace
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import io, plotting
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.sheared_rectangle import (ShearedRectangle, tension_direction_degrees,
                                                  wrinkle_estimates)

HERE = Path(__file__).parent


def middle_error(panel, result):
    """Largest |S - S_tension field| / sigma_1 within H/4 of the middle, and the mean angle."""
    state = panel.middle_state()
    x = np.asarray(result.membrane.basis.global_coordinates())
    inside = np.abs(x[0] - 0.5 * panel.length) < 0.25 * panel.height
    error = np.abs(result.membrane.stress[:, inside] - state.stress[:, None]).max() / state.sigma1
    return float(error), float(tension_direction_degrees(result)[inside].mean())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a coarser mesh, two lengths")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    panel = ShearedRectangle(cells_x=30, cells_y=10) if args.quick else ShearedRectangle()
    state = panel.middle_state()
    t0 = time.perf_counter()
    result = solve_description(panel.description())
    seconds = time.perf_counter() - t0
    error, angle = middle_error(panel, result)
    print(f"{panel.length:g} x {panel.height:g} mm, {result.membrane.mesh.nelements} quads: middle "
          f"stress {error:.2e} sigma_1 off the tension field, tension at {angle:.2f} deg "
          f"(tension field {state.angle:.2f}); {seconds:.1f} s", flush=True)
    decay = []
    for factor in ((1, 2) if args.quick else (1, 2, 4)):
        longer = replace(panel, length=factor * panel.length, cells_x=factor * panel.cells_x)
        e, a = middle_error(longer, solve_description(longer.description()))
        decay.append({"length_mm": longer.length, "length_over_height": longer.length / panel.height,
                      "middle_stress_error": e, "middle_angle_deg": a})
        print(f"  length {longer.length:g} mm: middle error {e:.2e}, angle {a:.3f} deg", flush=True)
    estimate = wrinkle_estimates(panel)
    print(f"estimates across the middle: wavelength {estimate.wavelength:.2f} mm, "
          f"{estimate.count:.1f} wrinkles along the length, amplitude {estimate.amplitude:.3f} mm")

    fig, ax = plt.subplots(figsize=(10, 4.2), constrained_layout=True)
    plotting.wrinkle_map(result.membrane, ax)
    x = np.asarray(result.membrane.basis.global_coordinates())[:, :, 0]
    d = result.membrane.direction[:, :, 0]
    shown = np.arange(0, x.shape[1], max(1, x.shape[1] // 400))
    ax.quiver(x[0, shown], x[1, shown], d[0, shown], d[1, shown], pivot="middle",
              headwidth=0, headlength=0, headaxislength=0, scale=45, width=0.002)
    ax.set_title(f"sheared panel {panel.length:g} x {panel.height:g} mm, t = "
                 f"{panel.thickness * 1e3:g} µm, shear {panel.shear:g} mm: tension directions",
                 pad=28)
    plotting.save_figure(fig, args.out / "sheared_rectangle_wrinkle_map.png")
    io.save_json(args.out / "sheared_rectangle.json", {
        "panel": asdict(panel), "middle_tension_field": {
            "strain": state.strain, "eps1": state.eps1, "eps2": state.eps2,
            "angle_deg": state.angle, "sigma1_MPa": state.sigma1},
        "global": {"elements": int(result.membrane.mesh.nelements),
                   "middle_stress_error": error, "middle_angle_deg": angle,
                   "reactions_N": result.reactions, "area_by_element_class_mm2":
                   result.membrane.area_by_class(),
                   "newton_iterations": result.path.newton_iterations, "seconds": seconds},
        "free_edge_decay": decay, "wrinkle_estimates": asdict(estimate),
        "provenance": io.provenance()})


if __name__ == "__main__":
    main()
