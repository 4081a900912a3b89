"""The local model of the paper's problem with the DKT shell on P2 in-plane elements:
the membrane-locking test of the element cross-check (``element_cross_check.py --p2``).

:func:`skwrinkle.globallocal.local_model` builds the DKT with the P1 in-plane field
only (``LocalOptions`` has no in-plane element). :func:`local_model_in_plane` builds the
same model, step for step, with ``shell_model(..., in_plane='P2')``: the same region,
mesh, imperfection (vertex w), pin and cable (tied at the vertices of the cut edge, as
for P1: the pin is a beam through those nodes), LBC, and u, v on Gamma from the global
membrane by the spline transfer at the vertices of Gamma; P2's mid-edge u, v on Gamma
are the mean of the two vertex values (the spline is smooth on the element scale: the
difference is O(h^2 u'') and the transfer itself is only that accurate). With
``in_plane='P1'`` the model is the library's, dof for dof (checked by
:func:`same_as_library`).
"""
from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np

from skwrinkle import meshes
from skwrinkle.globallocal import LocalOptions
from skwrinkle.globallocal.boundary import boundary_displacements, local_boundary, w_supports
from skwrinkle.globallocal.local import LocalModel, ShellParts, check_global_result
from skwrinkle.globallocal.pinned import PinAndCable, outward_normal, pins_and_cables
from skwrinkle.globallocal.region import region_from_wrinkles
from skwrinkle.imperfections import random_imperfection
from skwrinkle.lines import shell_line_nodes
from skwrinkle.materials import Elastic
from skwrinkle.shell import MESH_ELEMENT, shell_model
from skwrinkle.solvers import System
from skwrinkle.studies.cache import Cache, with_code
from skwrinkle.studies.pairs import checkpoint_path, peak_memory_mb

from common import problem
from element_conventional import heights

__all__ = ["local_model_in_plane", "gamma_facets", "same_as_library", "in_plane_settings",
           "solve_in_plane_case", "cached_in_plane", "in_plane_metrics"]


def gamma_facets(mesh, chain: np.ndarray) -> np.ndarray:
    """The facet of each consecutive vertex pair of ``chain`` (n - 1 facets, in order)."""
    index = {tuple(sorted(f)): i for i, f in enumerate(mesh.facets.T)}
    pairs = zip(chain[:-1], chain[1:])
    try:
        return np.array([index[tuple(sorted((int(a), int(b))))] for a, b in pairs])
    except KeyError as missing:
        raise ValueError(f"vertices {missing} of the chain are not joined by a facet") from None


def local_model_in_plane(global_result, options: LocalOptions, in_plane: str) -> LocalModel:
    """The DKT local model of ``options`` with in-plane element ``in_plane`` ('P1', 'P2')."""
    check_global_result(global_result, "local_model_in_plane")
    if options.shell != "dkt" or options.coupling != "one-way":
        raise ValueError("local_model_in_plane builds the one-way DKT model only")
    problem = global_result.problem
    region = region_from_wrinkles(global_result, options.corner, options.margin, options.size)
    boundary = local_boundary(region, global_result.membrane.element_class, options.density,
                              MESH_ELEMENT["dkt"])
    mesh, corner = boundary.mesh, boundary.region.corner
    material = Elastic(problem.E, problem.nu, problem.thickness)
    w0 = random_imperfection(mesh, options.imperfection * problem.thickness,
                             np.random.default_rng(options.seed), options.distribution)
    shell = shell_model(mesh, material, in_plane=in_plane, w0=w0)
    chain = meshes.boundary_chain(mesh, f"cut{corner}")
    pin = PinAndCable(corner, shell_line_nodes(shell.dofs, chain),
                      outward_normal(chain.points, mesh.p.mean(axis=1)), problem.load(corner))
    pinned = pins_and_cables(shell, [pin], problem.pin, problem.cable, problem.cable_length)
    parts = ShellParts(pinned.field, pinned.lines, pinned.coupled, pinned.external)
    uv = boundary_displacements(boundary, global_result.membrane.displacement, options.transfer)
    d, gamma = shell.dofs, boundary.chain
    w_zero = np.concatenate([d.w[w_supports(boundary, options.lbc)], parts.tip_dofs()[2::3]])
    fixed = [d.u[gamma], d.v[gamma]]
    values = [uv[0], uv[1]]
    if d.u_mid.size:
        facets = gamma_facets(mesh, gamma)
        mid = 0.5 * (uv[:, :-1] + uv[:, 1:])
        fixed += [d.u_mid[facets], d.v_mid[facets]]
        values += [mid[0], mid[1]]
    fixed = np.concatenate(fixed + [w_zero])
    values = np.concatenate(values + [np.zeros(w_zero.size)])
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, values,
                    mass=parts.mass(), energy=parts.coupled.strain_energy,
                    gradient=parts.gradient())
    return LocalModel(options, boundary, parts, system, uv)


def same_as_library(global_result, options: LocalOptions, seed: int = 1) -> float:
    """How far the P1 model of :func:`local_model_in_plane` is from the library's
    :func:`~skwrinkle.globallocal.local_model`: the largest relative difference of the
    prescribed values and of the internal force at a random state (0 when they are the
    same model); a ValueError when the dofs or fixed sets differ."""
    from skwrinkle.globallocal import local_model
    ours, theirs = local_model_in_plane(global_result, options, "P1"), local_model(global_result, options)
    a, b = ours.system, theirs.system
    if a.ndofs != b.ndofs or not np.array_equal(np.sort(a.fixed), np.sort(b.fixed)):
        raise ValueError("the P1 model's dofs or fixed set differ from the library's")
    order_a, order_b = np.argsort(a.fixed), np.argsort(b.fixed)
    dv = np.abs(a.prescribed[order_a] - b.prescribed[order_b]).max() / np.abs(b.prescribed).max()
    x = theirs.parts.initial_state() + 1e-3 * np.random.default_rng(seed).standard_normal(a.ndofs)
    fa, fb = a.internal(x), b.internal(x)
    fa, fb = (f[0] if isinstance(f, tuple) else f for f in (fa, fb))
    return float(max(dv, np.abs(fa - fb).max() / np.abs(fb).max()))


def in_plane_settings(thickness_um: int, density: int, in_plane: str, stabilisation=None) -> dict:
    """Everything a P1/P2 DKT local case depends on (its cache key is their hash)."""
    settings = {"kind": "local", "shell": "dkt", "in_plane": in_plane, "density": int(density),
                "problem": problem(thickness_um).as_dict(), "options": LocalOptions(density=density).as_record()}
    if stabilisation is not None:
        settings["stabilisation"] = stabilisation.changed()
    return settings


def solve_in_plane_case(settings: dict, solver: str = "auto", progress=None,
                        checkpoint: Path | None = None) -> tuple[dict, dict]:
    """Solve GM1 + LMd with the DKT on ``settings['in_plane']``: (numbers, arrays)."""
    from skwrinkle.globallocal import solve_local
    from skwrinkle.problems.corner import CornerMembrane, solve_global
    from skwrinkle.solvers import Stabilisation, linear_solver

    linear = linear_solver(solver)
    resume = checkpoint if checkpoint is not None and Path(checkpoint).exists() else None
    stabilisation = (Stabilisation(**settings["stabilisation"]) if "stabilisation" in settings
                     else None)
    t0 = time.perf_counter()
    global_result = solve_global(CornerMembrane(**settings["problem"]), max_iter=30, solver=linear)
    options = LocalOptions(**settings["options"])
    check = same_as_library(global_result, options)     # this builder's P1 model is the library's
    if check > 1e-12:
        raise RuntimeError(f"the P1 model of local_model_in_plane differs from local_model's by "
                           f"{check:.3e}: the P2 model would not be the same problem")
    model = local_model_in_plane(global_result, options, settings["in_plane"])
    t1 = time.perf_counter()
    print(f"LM{settings['density']} DKT {settings['in_plane']}: {model.shell.mesh.nelements} "
          f"triangles, {model.system.ndofs} unknowns" + (f", resuming from {resume}" if resume
                                                          else ""), flush=True)
    result = solve_local(model, solver=linear, progress=progress, stabilisation=stabilisation,
                         checkpoint=checkpoint, resume=resume)
    t2 = time.perf_counter()
    region = model.boundary.region
    numbers = {"settings": settings, "linear_solver": linear.name,
               "region": {"corner": region.corner, "size_mm": region.size},
               "counts": result.parts.counts(), "unknowns": int(result.parts.ndofs),
               "free_unknowns": int(model.system.free.size), "p1_build_vs_library": check,
               "seconds": {"global_and_setup": t1 - t0, "solve": t2 - t1,
                           "load_stepping": float(result.path.seconds)},
               "increments": len(result.path.table),
               "newton_iterations": result.path.newton_iterations,
               "final_residual": result.path.residual, "stable": result.path.stable,
               "static_equilibrium": True,      # no fallback here: a failed run raises
               "peak_memory_mb": peak_memory_mb()}
    mesh = result.shell.mesh
    arrays = {"p": mesh.p, "t": mesh.t, "w": result.w, "s": result.line.s, "w_line": result.w_line,
              "line": np.array([result.line.start, result.line.end], dtype=float)}
    return numbers, arrays


def cached_in_plane(settings: dict, cache_folder: Path, solver: str = "auto", progress=None,
                    cached_only: bool = False):
    """(numbers, arrays) of a P1/P2 DKT local case from ``cache_folder``, solved and
    stored if it is not there (None with ``cached_only``)."""
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:12]
    cache = Cache(cache_folder, document="numbers")
    name = with_code(f"element_LM{settings['density']}_dkt_{settings['in_plane']}_{digest}")
    found = cache.read(name)
    if found is not None or cached_only:
        return found
    Path(cache_folder).mkdir(parents=True, exist_ok=True)
    numbers, arrays = solve_in_plane_case(settings, solver, progress, checkpoint_path(cache.path(name)))
    cache.save(name, numbers, arrays)
    return numbers, arrays


def in_plane_metrics(numbers: dict, arrays: dict) -> dict:
    """The heights of a P1/P2 DKT local case (:func:`element_conventional.heights`), its
    counts and its cost."""
    s = numbers["settings"]
    return {"label": f"LM{s['density']} DKT {s['in_plane']}", "density": s["density"],
            "in_plane": s["in_plane"], "thickness_um": s["problem"]["thickness"] * 1e3,
            "unknowns": numbers["unknowns"], "shell_elements": numbers["counts"]["shell_elements"],
            **heights(arrays["p"], arrays["w"], arrays["line"], arrays["s"], arrays["w_line"],
                      s["problem"]["side"], numbers["region"]["size_mm"]),
            "newton_iterations": numbers["newton_iterations"], "stable": numbers["stable"],
            "static_equilibrium": numbers["static_equilibrium"],
            "increments": numbers["increments"], "linear_solver": numbers["linear_solver"],
            "wall_time_s": numbers["seconds"]["solve"], "peak_memory_mb": numbers["peak_memory_mb"],
            "p1_build_vs_library": numbers["p1_build_vs_library"]}
