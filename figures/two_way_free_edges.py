"""Where the two-way models' region maximum sits on the paper's problem (figures/README.md,
*Two-way coupling*): the states of two_way_coupling.py's checkpoints (the mixed model's
load stepping, the iteration's last iterate, the one-way run) read back, and for each
the largest |w| of the region, where it is (from the free edges and from Gamma), the
largest |w| further than 2.5, 5, 10 and 20 mm from Gamma, the largest on each free edge
and where along it, u, v at Gamma's two ends on the free edges, and how far the
two-way models moved Gamma from the one-way transfer, by distance from the free edges.

    python figures/two_way_free_edges.py --cache DIR [--density 5]
        [--stabilisation NAME=VALUE ...] [--out DIR]

``--cache`` holds ``one-way-<tag>.npz`` and any of ``mixed-<tag>.npz`` and
``iterative-<tag>.npz`` (the names two_way_coupling.py writes). A checkpoint written
before LocalOptions had its ``shell`` field is read too (the DKT was then the only
shell). Writes two_way_free_edges[-stabilisation-<hash>]-d<density>.json into --out.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from skwrinkle import io
from skwrinkle.globallocal import LocalOptions, local_model, mixed_model
from skwrinkle.problems.corner import solve_global
from skwrinkle.solvers import read_checkpoint
from skwrinkle.studies.pairs import (edge_profile, in_region, paper_problem, region_box,
                                     region_heights)

from pairs import stabilisation_of

HERE = Path(__file__).parent
#: distances from Gamma [mm] beyond which the region maximum is also taken
GAMMA_BANDS = (2.5, 5.0, 10.0, 20.0)


def where_it_is(p, w, box, problem) -> dict:
    """The region's largest |w| [µm], its position and distances [mm]; the largest on
    each free edge and how far along it from Gamma."""
    side = problem.side
    inside = in_region(p, box)
    k = int(np.argmax(np.where(inside, np.abs(w), -1.0)))
    numbers = {"heights_um": region_heights({"p": p, "w": w}, box, problem),
               "region_max_um": float(abs(w[k]) * 1e3), "at_mm": p[:, k].tolist(),
               "from_free_edge_mm": float(min(side - p[0, k], side - p[1, k])),
               "from_gamma_mm": float(min(p[0, k] - box[0], p[1, k] - box[1]))}
    from_gamma = np.minimum(p[0] - box[0], p[1] - box[1])
    numbers["region_max_further_from_gamma_um"] = {
        f"{band:g} mm": float(np.abs(w[inside & (from_gamma > band)]).max() * 1e3)
        for band in GAMMA_BANDS}
    for edge in ("top", "right"):
        s, values = edge_profile({"p": p, "w": w}, box, problem, edge)
        j = int(np.argmax(np.abs(values)))
        numbers[f"{edge}_edge"] = {"max_um": float(abs(values[j]) * 1e3),
                                   "from_gamma_mm": float(s[j] - box[0])}
    return numbers


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, required=True)
    parser.add_argument("--density", type=int, default=5)
    parser.add_argument("--stabilisation", nargs="*", default=[
        "max_damping_increases=0", "energy_extrapolation=linear", "gradient_length=2",
        "negative_curvature_modes=16", "newton_rate_check=8"], metavar="NAME=VALUE")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    _, suffix = stabilisation_of(args)
    tag = f"d{args.density}{suffix}"
    problem = paper_problem()
    g = solve_global(problem, max_iter=30)
    options = LocalOptions(density=args.density)
    model = local_model(g, options)
    boundary = model.boundary
    box = region_box({"region": {"size_mm": boundary.region.size}}, problem)
    shell, d, gamma = model.shell, model.shell.dofs, boundary.chain
    states = {}
    for stage in ("one-way", "mixed"):
        path = args.cache / f"{stage}-{tag}.npz"
        if path.exists():
            states[stage] = read_checkpoint(path)[1]["x"]
    if "mixed" in states:
        states["mixed"] = mixed_model(g, options, model).split(states["mixed"])[1]
    path = args.cache / f"iterative-{tag}.npz"
    if path.exists():
        with np.load(path, allow_pickle=False) as data:
            states["iterative"] = data["x_local"]
    rows = {}
    points = boundary.mesh.p[:, gamma]
    off_edge = np.minimum(problem.side - points[0], problem.side - points[1])
    uv_one_way = None
    for name, x in states.items():
        w = shell.total_deflection(x[:shell.ndofs])[0]
        uv = np.array([x[d.u[gamma]], x[d.v[gamma]]])
        rows[name] = {**where_it_is(shell.mesh.p, w, box, problem),
                      "gamma_ends_um": [(uv[:, 0] * 1e3).tolist(), (uv[:, -1] * 1e3).tolist()],
                      "gamma_end_points_mm": [boundary.mesh.p[:, gamma[0]].tolist(),
                                              boundary.mesh.p[:, gamma[-1]].tolist()]}
        if name == "one-way":
            uv_one_way = uv
        elif uv_one_way is not None:          # how the feedback moved Gamma, by place
            shift = np.linalg.norm(uv - uv_one_way, axis=0) * 1e3
            k = int(np.argmax(shift))
            rows[name]["gamma_shift_from_one_way_um"] = {
                "max": float(shift[k]), "max_from_free_edge_mm": float(off_edge[k]),
                **{f"max further than {band:g} mm from the free edges":
                   float(shift[off_edge > band].max()) for band in (10.0, 20.0, 50.0)},
                "at_the_middle_of_gamma": float(shift[int(np.argmax(off_edge))])}
    for name, row in rows.items():
        print(name, json.dumps({k: v for k, v in row.items() if "ends" not in k
                                and "points" not in k}, default=float), flush=True)
    io.save_json(args.out / f"two_way_free_edges{suffix}-d{args.density}.json",
                 {"density": args.density, "region_size_mm": boundary.region.size,
                  "models": rows, "provenance": io.provenance()})


if __name__ == "__main__":
    main()
