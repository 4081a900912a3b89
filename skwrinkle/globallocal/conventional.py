"""Step 5, the reference: the conventional model CMk, the whole membrane as a shell
(paper §IV; DESIGN.md §1).

The same shell, pins, cables and imperfection statistics as the local model
(:func:`~skwrinkle.globallocal.local.imperfect_shell`), on the whole cut square at
density k, with the in-plane supports of the global model; its w along the AA' line of
a corner patch is what the local model is compared with.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import meshes
from .._compat import renamed_keyword
from ..postprocess import Line
from ..shell import MESH_ELEMENT, check_shell
from ..solvers import System
from ..supports import in_rotated_frame, rotation_matrix
from .local import ShellParts, ShellResult, imperfect_shell, solve_shell


@dataclass(frozen=True)
class ConventionalModel:
    """CMk: the whole membrane as a shell. ``system`` is in the rotated frame of the
    skew support (x = T y)."""

    problem: object
    density: int
    parts: ShellParts
    system: System
    T: object
    imperfection: float = 1e-4          # the random imperfection it was built with
    seed: int = 0
    distribution: str = "uniform"
    shell: str = "dkt"                  # the shell family: 'dkt' (triangles), 'mitc4' (quads)


def conventional_model(problem, density: int, imperfection: float = 1e-4, seed: int = 0,
                       distribution: str = "uniform", shell: str = "dkt") -> ConventionalModel:
    """CMk: the whole membrane as a shell with its four pins, cables and tip loads.

    Parameters
    ----------
    problem : CornerMembrane
        The membrane: its size, material, pins, cables, loads and supports
        (``support_vertices``).
    density : int
        k of CMk: the global mesh subdivided k times (element size about 7/k mm).
    imperfection : float
        Amplitude of the random imperfection as a fraction of the thickness, in (0, 1]
        (:func:`~skwrinkle.imperfections.check_imperfection`; the paper's 1e-4).
    seed : int
        Seed of the imperfection's random numbers, an integer >= 0.
    distribution : str
        Distribution of the imperfection (see :func:`skwrinkle.imperfections.random_imperfection`).
    shell : {'dkt', 'mitc4'}
        The shell family: DKT on the triangulated cut square, or MITC4 on its
        quadrilaterals (the paper's own element counts).

    Returns
    -------
    ConventionalModel
        The shell with its pins and cables and the System in the rotated frame of the
        skew support: the in-plane supports of the global model and w = 0 at the four
        cable tips.
    """
    check_shell(shell)
    mesh = meshes.global_mesh(density, MESH_ELEMENT[shell], side=problem.side,
                              cut_edge=problem.cut_edge, cells_per_side=problem.cells_per_side)
    parts = imperfect_shell(problem, mesh, meshes.CORNERS, imperfection, seed, distribution, shell)
    d = parts.shell.dofs
    centre, diagonal = problem.support_vertices(mesh)
    T = rotation_matrix(parts.ndofs, [d.u[diagonal]], [d.v[diagonal]], np.pi / 4)
    fixed = np.concatenate([[d.u[centre], d.v[centre], d.v[diagonal]], parts.tip_dofs()[2::3]])
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, mass=parts.mass(),
                    energy=parts.coupled.strain_energy, gradient=parts.gradient())
    return ConventionalModel(problem, density, parts, in_rotated_frame(system, T), T,
                             imperfection, seed, distribution, shell)


def solve_conventional(model: ConventionalModel, line: Line, *, solver=None, solve=None,
                       **options) -> ShellResult:
    """Solve CMk (``solver`` and ``options`` as for :func:`solve_shell`; ``solve=`` is the
    old name of ``solver``; a checkpoint records the density and the imperfection's
    settings unless ``metadata`` is given); the result is in x-y axes, w along ``line``."""
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="solve_conventional")
    if options.get("metadata") is None:             # a checkpoint records the model it is of
        options["metadata"] = {"conventional": {
            "density": model.density, "imperfection": model.imperfection, "seed": model.seed,
            "distribution": model.distribution,
            **({} if model.shell == "dkt" else {"shell": model.shell})}}
    x0 = None if options.get("resume") else model.T.T @ model.parts.initial_state()
    result = solve_shell(model.parts, model.system, line, x0=x0, solver=solver, **options)
    x = model.T @ result.x
    w_line = model.parts.shell.deflection_at(x[:model.parts.shell.ndofs], line.points)
    return ShellResult(model.parts, x, result.path, line, w_line, result.seconds)
