"""Model solution of assignment 4: choosing the local region and its boundary conditions.

    python tutorials/solutions/s4_local_region.py [answer.json]

writes the answer (default ``answer_4.json`` in the current folder) and checks it.
"""
import json
import sys
from pathlib import Path

import numpy as np

from skwrinkle.boundaries import local_boundary, region_from_wrinkles, w_supports
from skwrinkle.globallocal import LocalOptions, local_model, solve_local
from skwrinkle.membrane import ELEMENT_WRINKLED
from skwrinkle.problems.corner import quadrant_of, solve_global

if __name__ == "__main__":       # run as a script: the checker sits in ../assignments
    sys.path.insert(0, str(Path(sys.argv[0]).resolve().parents[1] / "assignments"))
import check  # noqa: E402


def answer(small: bool = False, global_result=None) -> dict:
    g = solve_global(check.classroom_problem()) if global_result is None else global_result
    problem, membrane = g.problem, g.membrane
    # 1. the corner with the largest wrinkled area (corners 1 and 3 tie by symmetry)
    areas = g.wrinkled_area_by_corner()
    largest = [int(name[-1]) for name, area in areas.items() if area >= 0.999 * max(areas.values())]
    corner = 3 if 3 in largest else largest[0]
    # 2. how far its wrinkled elements reach from the corner (along x or y)
    mesh = membrane.mesh
    centres = mesh.p[:, mesh.t].mean(axis=1)
    wrinkled = (membrane.element_class == ELEMENT_WRINKLED) & (quadrant_of(centres, problem.side) == corner)
    corner_xy = np.array([problem.side if corner in (2, 3) else 0.0,
                          problem.side if corner in (3, 4) else 0.0])
    vertices = mesh.p[:, mesh.t[:, wrinkled]].reshape(2, -1)
    extent = float(np.abs(vertices - corner_xy[:, None]).max())
    # 3. the patch: the extent plus a margin of a tenth of the side (here 3.6 global
    #    elements), laid along the global mesh lines
    region = region_from_wrinkles(g, corner, margin=0.1 * problem.side)
    boundary = local_boundary(region, membrane.element_class, density=1)
    lengths = {"taut": 0.0, "wrinkled": 0.0}
    for _, kind, s0, s1 in boundary.segments:
        lengths[kind] += s1 - s0
    result = {"corner": corner, "wrinkled_extent_mm": extent, "size_mm": float(region.size),
              "gamma_taut_mm": lengths["taut"], "gamma_wrinkled_mm": lengths["wrinkled"],
              "lbc": "LBC1", "w_fixed_on": "taut"}
    # 4. is w on Gamma small? Solve the local model once (LBC1) and compare w on Gamma_W
    #    with the largest |w| in the region.
    density = 1 if small else 2
    model = local_model(g, LocalOptions(density=density, corner=corner, margin=0.1 * problem.side))
    shell = solve_local(model)
    on_gamma_w = np.setdiff1d(model.boundary.chain, w_supports(model.boundary, "LBC1"))
    ratio = float(np.abs(shell.w[on_gamma_w]).max() / np.abs(shell.w).max())
    result["max_w_on_gamma_ratio"] = ratio
    result["justification"] = (
        f"Corners 1 and 3 carry T2 and have the largest wrinkled area ({areas['corner3']:.0f} mm^2); "
        f"the paper's corner 3 is taken. Its wrinkled elements reach {extent:.1f} mm from the corner; "
        f"the {region.size:.1f} mm patch adds a margin of {region.size - extent:.1f} mm, "
        f"{(region.size - extent) / (problem.side / problem.cells_per_side):.1f} global elements, "
        "so Gamma runs along global mesh lines away from the wrinkled elements. Gamma is "
        f"{lengths['taut']:.1f} mm taut and {lengths['wrinkled']:.1f} mm wrinkled (the pieces next "
        "to the free edges, which are partly wrinkled in the global map). LBC1 (w = 0 on the taut "
        "part, u and v from the spline everywhere) follows the paper. But the local solution has "
        f"max |w| on Gamma_W = {100 * ratio:.0f} % of its maximum: the free-edge deflections run "
        "into Gamma at A and A', so for this small membrane the LBC will matter; a larger patch "
        "(up to the quadrant, 50 mm) would move Gamma further from the corner wrinkles.")
    return result


if __name__ == "__main__":
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "answer_4.json")
    path.write_text(json.dumps(answer(), indent=1))
    report = check.check(4, path)
    print(report)
    sys.exit(0 if report.passed else 1)
