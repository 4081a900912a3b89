"""Step 5, the reference: the conventional model, the whole membrane as a shell
(paper §IV; DESIGN.md §1).

The same shell, pins, cables and imperfection statistics as the local model
(:func:`~skwrinkle.globallocal.local.imperfect_shell`), on the whole membrane refined k
times, with the in-plane supports of the global model: for a description
(:class:`~skwrinkle.problems.description.MembraneProblem`) its pins, loads, supports and
prescribed displacements by name (:mod:`~skwrinkle.globallocal.named`; w = 0 along the
held edges and at the cable tips), its skew supports through a rotated frame; for the
paper's square CMk on GMk. Its w along a local region's section is what the local model
is compared with.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from skfem import MeshQuad1

from .. import meshes
from .._compat import renamed_keyword
from ..postprocess import Line
from ..shell import MESH_ELEMENT, check_shell
from ..solvers import System
from ..supports import in_rotated_frame, rotation_matrix
from .local import ShellParts, ShellResult, imperfect_shell, solve_shell
from .named import edge_and_point_loads, held_edges, point_vertex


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
    """CMk: the whole membrane as a shell with its pins, cables, loads and supports.

    Parameters
    ----------
    problem : MembraneProblem or CornerMembrane
        The membrane: a description (its mesh refined ``density`` times, the pins, loads
        and supports by name, :func:`described_conventional`), or a problem with its own
        ``conventional_model`` (the paper's square:
        :meth:`skwrinkle.problems.corner.CornerMembrane.conventional_model`, CMk on GMk).
        A builder with ``description()`` (a twisted hub, a sheared rectangle) stands for
        its description.
    density : int
        k of CMk: the global mesh subdivided k times (element size about 7/k mm on the
        paper's square).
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
    from ..problems.description import MembraneProblem
    if not isinstance(problem, MembraneProblem) and hasattr(problem, "description"):
        problem = problem.description()
    if isinstance(problem, MembraneProblem):
        return described_conventional(problem, density, imperfection, seed, distribution, shell)
    if not hasattr(problem, "conventional_model"):
        raise TypeError(f"problem must be a MembraneProblem (or a problem with its own "
                        f"conventional_model), got {type(problem).__name__}")
    return problem.conventional_model(density, imperfection, seed, distribution, shell)


def described_conventional(problem, density: int, imperfection: float = 1e-4, seed: int = 0,
                           distribution: str = "uniform", shell: str = "dkt") -> ConventionalModel:
    """The conventional model of a description: its mesh (triangulated for the DKT
    shell) subdivided ``density`` times, every pin with its cable, the edge and point
    loads, the supports and prescribed displacements by name with w = 0 along them,
    w = 0 at the cable tips, and the skew supports (:class:`SkewSupport`,
    :class:`FreeFloating`) as in the global model: in-plane only, in a rotated frame."""
    from ..problems.description import FreeFloating, SkewSupport, Support
    check_shell(shell)
    density = meshes.check_positive_int(density, "density")
    mesh = problem.mesh
    if MESH_ELEMENT[shell] == "tri":
        mesh = meshes.triangulated(mesh) if isinstance(mesh, MeshQuad1) else mesh
    elif not isinstance(mesh, MeshQuad1):
        raise ValueError(f"shell = {shell!r} needs a quadrilateral mesh, and the description's "
                         f"is a {type(mesh).__name__}: use shell = 'dkt'")
    mesh = meshes.subdivided(mesh, density)
    parts = imperfect_shell(problem, mesh, range(1, len(problem.pins) + 1), imperfection, seed,
                            distribution, shell)
    d = parts.shell.dofs
    if problem.loads:
        external = parts.external.copy()
        external[:parts.shell.ndofs] += edge_and_point_loads(parts.shell, mesh, problem)
        parts = dataclasses.replace(parts, external=external)
    fixed, values = held_edges(d, mesh, problem)
    skew_u, skew_v, angles, point_held = [], [], [], []
    for support in problem.supports:         # in-plane only (held_edges has the others)
        if isinstance(support, FreeFloating):
            expanded = support.expand(problem.points)
        elif isinstance(support, SkewSupport):
            expanded = (support,)
        else:
            continue
        for item in expanded:
            i = point_vertex(mesh, problem.points[item.where if isinstance(item, Support)
                                                  else item.point])
            if isinstance(item, Support):
                point_held += [getattr(d, c)[i] for c in item.components]
            else:
                skew_u.append(d.u[i])
                skew_v.append(d.v[i])
                angles.append(np.arctan2(item.direction[1], item.direction[0]))
    tips = parts.tip_dofs()[2::3]
    if tips.size == 0 and not np.isin(d.w, fixed).any():
        raise ValueError(f"{problem.name}: nothing holds the shell out of plane (no held or "
                         "prescribed edge, no Support at a point, no cable): its w can move "
                         "rigidly; hold an edge or a point (Support), or add a pin")
    extra = np.setdiff1d(np.concatenate([point_held, skew_v, tips]).astype(np.int64), fixed)
    fixed = np.concatenate([fixed, extra])
    values = np.concatenate([values, np.zeros(extra.size)])
    T = (rotation_matrix(parts.ndofs, skew_u, skew_v, angles) if skew_u
         else sp.identity(parts.ndofs, format="csr"))
    system = System(parts.ndofs, parts.coupled.internal, parts.external, fixed, values,
                    mass=parts.mass(), energy=parts.coupled.strain_energy,
                    gradient=parts.gradient(), symmetric=True)
    if skew_u:
        system = in_rotated_frame(system, T)
    return ConventionalModel(problem, density, parts, system, T, imperfection, seed,
                             distribution, shell)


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
