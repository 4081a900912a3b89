"""The sheared rectangle's middle through the whole procedure (issue 19, item 4): the global
membrane, a local shell of the middle half of the panel (Gamma: two lines across it, the
clamped edges held by name), and the conventional shell of the whole panel at the same
density; w along a section through the centre, perpendicular to the homogeneous tension
field's direction, against the wrinkle estimates of
:func:`skwrinkle.problems.sheared_rectangle.wrinkle_estimates`.

    python figures/sheared_rectangle_local.py [--quick] [--density K] [--out DIR]
                                              [--checkpoints DIR] [--progress]
                                              [--stabilisation NAME=VALUE ...]

Writes sheared_rectangle_local[_quick][_dK].json and .png (next to this script unless
--out; ``_dK`` for densities above 1). With ``--checkpoints`` each shell's load stepping
writes a checkpoint there and a second call resumes from it. The full size wants PARDISO (the fast extra): scipy's SuperLU reports no
inertia for these tangents beyond a few hundred unknowns.
"""
from __future__ import annotations

import argparse
import time
from dataclasses import asdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from skwrinkle import io, plotting
from skwrinkle.globallocal import (LocalOptions, conventional_model, local_model,
                                   region_from_polygon, solve_conventional, solve_local)
from skwrinkle.problems.description_model import solve_description
from skwrinkle.problems.sheared_rectangle import ShearedRectangle, wrinkle_estimates
from skwrinkle.solvers import Stabilisation
from skwrinkle.solvers.loadpath import print_progress

HERE = Path(__file__).parent


def middle_section(panel: ShearedRectangle, inset: float = 1.0) -> tuple:
    """The line through the centre perpendicular to the middle's tension direction, from
    ``inset`` mm inside the bottom clamp to ``inset`` inside the top one."""
    theta = np.radians(panel.middle_state().angle)
    across = np.array([-np.sin(theta), np.cos(theta)])
    reach = (0.5 * panel.height - inset) / abs(across[1])
    centre = np.array([0.5 * panel.length, 0.5 * panel.height])
    ends = sorted([tuple(centre - reach * across), tuple(centre + reach * across)])
    return tuple(tuple(float(c) for c in end) for end in ends)


def middle_region(result, panel: ShearedRectangle):
    """The elements of the middle half of the panel's length, clamp to clamp."""
    L, H = panel.length, panel.height
    return region_from_polygon(result.membrane.mesh, [[0.25 * L, -1.0], [0.75 * L, -1.0],
                                                      [0.75 * L, H + 1.0], [0.25 * L, H + 1.0]])


def _checkpoint(folder: Path | None, name: str) -> dict:
    """The checkpoint and resume arguments of one shell's solve (none without a folder)."""
    if folder is None:
        return {}
    path = folder / f"{name}.npz"
    return {"checkpoint": path, "resume": path if path.exists() else None}


def run(panel: ShearedRectangle, density: int, solver=None, checkpoints: Path | None = None,
        progress=None, stabilisation: Stabilisation | None = None) -> dict:
    t0 = time.perf_counter()
    result = solve_description(panel.description())
    section = middle_section(panel)
    options = LocalOptions(density=density, section=section)
    model = local_model(result, options, region=middle_region(result, panel))
    t1 = time.perf_counter()
    tag = f"{panel.cells_x}x{panel.cells_y}_d{density}"
    local = solve_local(model, solver=solver, progress=progress, stabilisation=stabilisation,
                        **_checkpoint(checkpoints, f"sheared_local_{tag}"))
    t2 = time.perf_counter()
    conventional = solve_conventional(conventional_model(panel, density), model.boundary.region
                                      .aa_line(), solver=solver, progress=progress,
                                      stabilisation=stabilisation,
                                      **_checkpoint(checkpoints, f"sheared_conventional_{tag}"))
    t3 = time.perf_counter()
    rows = {}
    for name, shell in (("local", local), ("conventional", conventional)):
        m = shell.metrics()
        rows[name] = {"max_height_section_um": m.max_height * 1e3, "count_section": m.count,
                      "wavelength_section_mm": m.wavelength,
                      "max_height_um": float(np.abs(shell.w).max() * 1e3),
                      "dofs": int(shell.parts.ndofs), "stable": shell.path.stable,
                      "increments": len(shell.path.table)}
    estimate = wrinkle_estimates(panel)
    return {"panel": asdict(panel), "density": density, "section_mm": [list(e) for e in section],
            "stabilisation": (stabilisation or Stabilisation()).changed(),
            "region_elements": int(len(model.boundary.region.elements)),
            "gamma_pieces": len(model.boundary.parts), **rows,
            "estimate": asdict(estimate),
            "seconds": {"global_and_setup": t1 - t0, "local": t2 - t1, "conventional": t3 - t2},
            "_profiles": (local, conventional)}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a 24 x 8 grid")
    parser.add_argument("--density", type=int, default=1, help="local and conventional density")
    parser.add_argument("--solver", default=None, help="linear solver: auto, pardiso, scipy")
    parser.add_argument("--out", type=Path, default=HERE)
    parser.add_argument("--checkpoints", type=Path, default=None,
                        help="folder of the shells' checkpoints (resumed when present)")
    parser.add_argument("--progress", action="store_true", help="print each increment")
    parser.add_argument("--stabilisation", nargs="+", default=None, metavar="NAME=VALUE",
                        help="settings of the shells' Stabilisation (default: its defaults)")
    args = parser.parse_args(argv)
    if args.density < 1:
        parser.error(f"--density must be an integer >= 1, got {args.density}")
    if args.checkpoints is not None:
        args.checkpoints.mkdir(parents=True, exist_ok=True)
    panel = ShearedRectangle(cells_x=24, cells_y=8) if args.quick else ShearedRectangle()
    numbers = run(panel, args.density, args.solver, args.checkpoints,
                  print_progress if args.progress else None,
                  None if args.stabilisation is None
                  else Stabilisation.from_strings(args.stabilisation))
    local, conventional = numbers.pop("_profiles")
    for name in ("local", "conventional"):
        r = numbers[name]
        print(f"{name}: {r['dofs']} dofs, {r['max_height_section_um']:.1f} um on the section, "
              f"{r['count_section']} wrinkles, wavelength {r['wavelength_section_mm']:.2f} mm, "
              f"stable {r['stable']}", flush=True)
    e = numbers["estimate"]
    print(f"estimate: wavelength {e['wavelength']:.2f} mm, amplitude {e['amplitude']:.3f} mm",
          flush=True)
    fig, ax = plt.subplots(figsize=(8, 4), constrained_layout=True)
    ax.plot(local.line.s, local.w_line * 1e3, label="local shell (middle half)")
    ax.plot(conventional.line.s, conventional.w_line * 1e3, "--", label="conventional shell")
    ax.set_xlabel("s along the section [mm]")
    ax.set_ylabel("w [µm]")
    ax.set_title(f"sheared rectangle, {panel.cells_x} x {panel.cells_y} cells, density "
                 f"{args.density}")
    ax.legend()
    suffix = ("_quick" if args.quick else "") + (f"_d{args.density}" if args.density > 1 else "")
    if args.stabilisation is not None:
        suffix += f"-stabilisation-{Stabilisation.from_strings(args.stabilisation).key()}"
    plotting.save_figure(fig, args.out / f"sheared_rectangle_local{suffix}.png")
    io.save_json(args.out / f"sheared_rectangle_local{suffix}.json", numbers)


if __name__ == "__main__":
    main()
