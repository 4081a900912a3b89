"""The thin twisted hub through the whole procedure (issue 19, item 4): the global membrane,
the wrinkled ring's local shell and its spiral wrinkles; the tension-field wrinkled radius
against the global map's, the number of wrinkles round the middle of the ring, their angle
against the tension-field direction and their height, beside our strip estimate
(:func:`skwrinkle.problems.twisted_hub.spiral_estimate`).

    python figures/twisted_hub_local.py [--quick] [--rings N] [--density K] [--solver S] [--out DIR]

Writes twisted_hub_local.json and twisted_hub_local.png (``_quick`` for --quick) next to
this script unless --out. The full size wants PARDISO (the fast extra).
"""
from __future__ import annotations

import argparse
import time
from dataclasses import asdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import io, plotting
from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.globallocal.region import wrinkled_regions
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.twisted_hub import (spiral_estimate, thin_hub, transverse_excess,
                                            wrinkled_radius)

HERE = Path(__file__).parent


def w_on_circle(shell, r: float, n: int = 2048) -> tuple[np.ndarray, np.ndarray]:
    """Angles and total deflection w0 + w [mm] of a local shell on the circle of radius r."""
    theta = 2 * np.pi * np.arange(n) / n
    points = np.array([r * np.cos(theta), r * np.sin(theta)])
    return theta, shell.shell.deflection_at(shell.x[:shell.shell.ndofs], points)


def sign_changes(w: np.ndarray, floor: float = 0.02) -> int:
    """Sign changes of a periodic sampled w, ignoring samples below ``floor`` max|w|."""
    keep = np.abs(w) > floor * np.abs(w).max()
    s = np.sign(w[keep])
    return int(np.count_nonzero(s != np.roll(s, 1))) if s.size else 0


def spiral_angle(shell, r: float, dr: float, n: int = 2048) -> float:
    """Angle [rad] of the wrinkle crests from the outward radius at r (positive
    counter-clockwise): the shift of w between the circles r - dr/2 and r + dr/2 that
    correlates them best."""
    _, inner = w_on_circle(shell, r - 0.5 * dr, n)
    _, outer = w_on_circle(shell, r + 0.5 * dr, n)
    correlation = np.fft.ifft(np.fft.fft(outer) * np.conj(np.fft.fft(inner))).real
    k = int(np.argmax(correlation))
    shift = 2 * np.pi * (k if k <= n // 2 else k - n) / n
    return float(np.arctan2(r * shift, dr))


def wrinkle_extent(shell, r_in: float, fraction: float = 0.1) -> float:
    """The largest radius [mm] at which the largest |w| round the circle is above
    ``fraction`` of the shell's largest |w| (from the hub out to the shell's edge)."""
    radii = np.linspace(r_in, np.hypot(*shell.shell.mesh.p).max(), 121)[:-1]
    height = np.array([np.abs(w_on_circle(shell, r, 512)[1]).max() for r in radii])
    return float(radii[np.flatnonzero(height > fraction * height.max())[-1]])


def run(hub, density: int, solver=None) -> dict:
    """Global analysis, the largest wrinkled region's local shell, its spiral numbers."""
    t0 = time.perf_counter()
    result = solve_description(hub.description())
    field = hub.tension_field()
    L_global = wrinkled_radius(result, hub.E, hub.nu)
    region = wrinkled_regions(result)[0]
    model = local_model(result, LocalOptions(density=density), region=region)
    t1 = time.perf_counter()
    local = solve_local(model, solver=solver)
    t2 = time.perf_counter()
    r = 0.5 * (hub.R_in + field.L)
    cell = (hub.R_out - hub.R_in) / hub.radial_divisions
    excess = transverse_excess(result, hub, r, 2 * cell)
    estimate = spiral_estimate(hub, r, excess)
    theta, w = w_on_circle(local, r)
    angle = spiral_angle(local, r, 0.1 * (field.L - hub.R_in))
    extent = wrinkle_extent(local, hub.R_in)
    reaching = spiral_estimate(hub, r, excess, outer=extent)
    summary = local.summary()
    return {"hub": asdict(hub), "density": density,
            "wrinkled_radius_mm": {"tension_field": field.L, "global_map": L_global,
                                   "error": L_global - field.L},
            "onset_torque": hub.onset_torque,
            "region_elements": int(len(region.elements)), "dofs": int(local.parts.ndofs),
            "circle_radius_mm": r, "sign_changes": sign_changes(w),
            "wrinkles": sign_changes(w) / 2,
            "crest_angle_deg": float(np.degrees(angle)),
            "tension_field_angle_deg": float(np.degrees(field.angle(r))),
            "max_height_circle_um": float(np.abs(w).max() * 1e3),
            "max_height_um": summary["max_wrinkle_height_um"],
            "stable": local.path.stable, "increments": len(local.path.table),
            "newton_iterations": local.path.newton_iterations,
            "wrinkle_extent_mm": extent,
            "estimate": asdict(estimate), "estimate_to_the_extent": asdict(reaching),
            "seconds": {"global_and_setup": t1 - t0, "local": t2 - t1},
            "_plot": (local, theta, w, field.L, L_global)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="16 rings")
    parser.add_argument("--rings", type=int, default=32, help="radial divisions of the global mesh")
    parser.add_argument("--density", type=int, default=1, help="local density")
    parser.add_argument("--solver", default=None, help="linear solver: auto, pardiso, scipy")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    hub = thin_hub(radial_divisions=16 if args.quick else args.rings)
    numbers = run(hub, args.density, args.solver)
    local, theta, w, L, L_global = numbers.pop("_plot")
    e = numbers["estimate"]
    print(f"L: tension field {L:.4f} mm, global map {L_global:.4f} mm; {numbers['dofs']} dofs, "
          f"{numbers['increments']} increments, stable {numbers['stable']}, "
          f"{numbers['seconds']['local']:.0f} s", flush=True)
    print(f"r = {numbers['circle_radius_mm']:.3f} mm: {numbers['sign_changes']} sign changes "
          f"({numbers['wrinkles']:.1f} wrinkles; estimate {e['count']:.1f}), crest angle "
          f"{numbers['crest_angle_deg']:.1f} deg (tension field "
          f"{numbers['tension_field_angle_deg']:.1f}), height {numbers['max_height_um']:.1f} um "
          f"(on the circle {numbers['max_height_circle_um']:.1f}; estimate "
          f"{e['amplitude'] * 1e3:.1f})", flush=True)
    x = numbers["estimate_to_the_extent"]
    print(f"the wrinkles reach r = {numbers['wrinkle_extent_mm']:.2f} mm; the estimate with "
          f"that length ({x['ell']:.2f} mm): {x['count']:.1f} wrinkles, half-wavelength "
          f"{x['half_wavelength']:.2f} mm", flush=True)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 5), constrained_layout=True)
    mesh = local.shell.mesh
    image = ax.tripcolor(mesh.p[0], mesh.p[1], mesh.t.T, local.w * 1e3, shading="gouraud",
                         cmap="RdBu_r")
    fig.colorbar(image, ax=ax, label="w [µm]")
    for radius, style in ((L, "k--"), (numbers["circle_radius_mm"], "k:")):
        ax.plot(radius * np.cos(theta), radius * np.sin(theta), style, lw=0.8)
    ax.set_aspect("equal")
    ax.set_title(f"local shell of the ring: w (dashed: tension-field L = {L:.2f} mm)")
    bx.plot(np.degrees(theta), w * 1e3)
    bx.set_xlabel("θ [deg]")
    bx.set_ylabel("w [µm]")
    bx.set_title(f"r = {numbers['circle_radius_mm']:.2f} mm: {numbers['sign_changes']} sign changes")
    suffix = "_quick" if args.quick else ""
    plotting.save_figure(fig, args.out / f"twisted_hub_local{suffix}.png")
    io.save_json(args.out / f"twisted_hub_local{suffix}.json",
                 {**numbers, "provenance": io.provenance()})


if __name__ == "__main__":
    main()
