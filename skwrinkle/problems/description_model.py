r"""The global analysis of a :class:`~skwrinkle.problems.description.MembraneProblem`: the
wrinkling membrane with its pins and cables, the loads and supports by name, Newton with
load stepping (DESIGN.md §4.1, §4.3, §4.5c).

:func:`described_model` assembles a :class:`DescribedModel`, a
:class:`~skwrinkle.problems.global_model.GlobalModel` built from names: the
membrane on the description's mesh, a pin and cable for each
:class:`~skwrinkle.problems.description.Pin`
(:func:`~skwrinkle.globallocal.pinned.pins_and_cables`), the edge and point loads, and the
supports, skew ones through a rotated frame x = T y (:mod:`skwrinkle.supports`). Before
anything is solved it checks that the supports and prescribed displacements hold all three
rigid-body motions. :func:`solve_description` returns a :class:`DescribedResult`, a
:class:`~skwrinkle.problems.global_model.GlobalResult` whose reactions are named after the
supports: ``<where>_u``, ``<where>_v`` (summed over a boundary; a node where two held
edges meet counts in the first), ``<point>_across``.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from skfem import LinearForm

from .. import lines
from .._compat import renamed_keyword
from ..globallocal.pinned import PinAndCable, outward_normal, pins_and_cables
from ..materials import SMALL_STRAIN_LIMIT
from ..meshes import boundary_chain, nearest_vertex
from ..membrane import boundary_dofs, membrane_model
from ..solvers import System
from ..supports import in_rotated_frame, rotation_matrix
from .global_model import GlobalModel, GlobalResult, membrane_load_path, warn_large_strain
from .description import (EdgeTraction, MembraneProblem, PointLoad,
                          SkewSupport, prescribed_values)

__all__ = ["DescribedModel", "described_model", "DescribedResult", "solve_description",
           "edge_traction_load", "rigid_body_modes"]

@dataclass(frozen=True)
class DescribedModel(GlobalModel):
    """The global model of a description: a :class:`GlobalModel` (``lines`` holds the
    pins, numbered 1, 2, ... in the description's order) plus ``groups``, the dofs (in
    the rotated frame) of each named support or prescribed displacement, whose reactions
    are summed."""

    groups: dict = field(default_factory=dict)


def edge_traction_load(basis, load: EdgeTraction, facets=None) -> np.ndarray:
    r"""The load vector :math:`\int_\Gamma (t + t_n n + t_t \tau)\cdot\delta u\,ds` of an
    :class:`EdgeTraction` on the membrane ``basis`` (n the outward normal,
    :math:`\tau = z \times n`), on the facets of its boundary, or on ``facets`` of it."""
    fb = basis.boundary(load.boundary if facets is None else facets)
    traction, normal, tangential = load.traction, load.normal, load.tangential

    @LinearForm
    def form(v, w):
        n = w.n
        T = [normal * n[0] - tangential * n[1], normal * n[1] + tangential * n[0]]
        if callable(traction):
            given = traction(w.x)
            T = [T[0] + given[0], T[1] + given[1]]
        elif traction is not None:
            T = [T[0] + traction[0], T[1] + traction[1]]
        return T[0] * v[0] + T[1] * v[1]

    return form.assemble(fb)


def rigid_body_modes(basis, ndofs: int) -> np.ndarray:
    """The three rigid-body motions (ndofs, 3) of a vector membrane basis: translations
    along x and y and the (linearised) rotation about z; zero on the extra dofs."""
    modes = np.zeros((ndofs, 3))
    u, v = basis.split_indices()
    x = basis.doflocs
    modes[u, 0] = 1.0
    modes[v, 1] = 1.0
    modes[u, 2], modes[v, 2] = -x[1, u], x[0, v]
    return modes


def _check_rigid_motion(basis, T, fixed, ndofs) -> None:
    if fixed.size == 0:
        raise ValueError("supports: nothing holds the membrane (no Support, SkewSupport, "
                         "FreeFloating or EdgeDisplacement): it can move rigidly; give "
                         "supports, e.g. FreeFloating(held, across) for balanced loads")
    modes = rigid_body_modes(basis, ndofs)
    centre = basis.doflocs.mean(axis=1)             # rotate about the centre: well scaled
    modes[:, 2] += centre[1] * modes[:, 0] - centre[0] * modes[:, 1]
    norms = np.maximum(np.linalg.norm(modes, axis=0), 1e-300)
    held = (T.T @ modes)[fixed] / norms
    _, s, vt = np.linalg.svd(held, full_matrices=True)
    s = np.concatenate([s, np.zeros(3 - s.size)])
    free = s <= 1e-8 * max(s.max(), 1e-300)
    if free.any():
        null = vt[np.flatnonzero(free)[0]]
        tx, ty, omega = null * np.sign(null[np.argmax(np.abs(null))]) / norms
        if abs(omega) * np.ptp(basis.doflocs, axis=1).max() > 1e-6 * np.hypot(tx, ty):
            pivot = centre + np.array([-ty, tx]) / omega
            motion = f"a rotation about ({pivot[0]:.4g}, {pivot[1]:.4g})"
        else:
            d = np.round(np.array([tx, ty]) / np.hypot(tx, ty), 3) + 0.0       # no -0
            motion = f"a translation along ({d[0]:.3g}, {d[1]:.3g})"
        raise ValueError(f"supports: the membrane can still move rigidly ({motion} is not "
                         f"held; the supports and prescribed displacements hold "
                         f"{int((~free).sum())} of the 3 rigid-body motions): add a Support, a "
                         "SkewSupport or use FreeFloating(held, across)")


def _add_group(groups: dict, name: str, dofs: np.ndarray) -> None:
    if name in groups:
        raise ValueError(f"{name}: this component is held or prescribed twice (by a Support "
                         "and an EdgeDisplacement, or by two of either): give it once")
    groups[name] = dofs


def _check_shared(groups: dict, values: dict) -> None:
    """Dofs in two groups (a node where two edges meet) must get one value."""
    seen = {}
    for name, dofs in groups.items():
        given = values.get(name, np.zeros(dofs.size))
        for dof, value in zip(dofs.tolist(), given.tolist()):
            if dof in seen and not np.isclose(seen[dof][1], value, rtol=1e-12, atol=0.0):
                raise ValueError(f"{seen[dof][0]} and {name} prescribe different values "
                                 f"({seen[dof][1]:g} and {value:g} mm) at the node where "
                                 "they meet: make them agree there")
            seen.setdefault(dof, (name, value))


def described_model(problem: MembraneProblem) -> DescribedModel:
    """Assemble the global model of ``problem``: membrane, pins and cables, loads and the
    supports in the rotated frame of its skew supports."""
    if not isinstance(problem, MembraneProblem):
        raise TypeError(f"problem must be a MembraneProblem, got {type(problem).__name__}")
    mesh = problem.mesh
    membrane = membrane_model(mesh, problem.material, problem.element)
    basis = membrane.basis
    pins = []
    for number, pin in enumerate(problem.pins, start=1):
        chain = boundary_chain(mesh, pin.boundary)
        element = mesh.f2t[0, chain.facets[0]]
        direction = (np.asarray(pin.direction) if pin.direction is not None else
                     outward_normal(chain.points, mesh.p[:, mesh.t[:, element]].mean(axis=1)))
        pins.append(PinAndCable(number, lines.membrane_line_nodes(basis, chain), direction,
                                pin.load))
    pinned = pins_and_cables(membrane, pins, problem.pin, problem.cable, problem.cable_length)
    ndofs = pinned.ndofs
    external = pinned.external.copy()
    u_dofs, v_dofs = basis.nodal_dofs
    vertex = {name: nearest_vertex(mesh, xy) for name, xy in problem.points.items()}

    groups, values = {}, {}
    for load in problem.loads:
        if isinstance(load, EdgeTraction):
            external[:membrane.ndofs] += edge_traction_load(basis, load)
        elif isinstance(load, PointLoad):
            i = vertex[load.point]
            external[[u_dofs[i], v_dofs[i]]] += load.force
        else:
            for c in ("u", "v"):
                value = getattr(load, c)
                if value is not None:
                    dofs = boundary_dofs(basis, load.boundary, (c,))
                    _add_group(groups, f"{load.boundary}_{c}", dofs)
                    values[f"{load.boundary}_{c}"] = prescribed_values(
                        f"EdgeDisplacement.{c} on {load.boundary!r}", value, basis.doflocs[:, dofs])
    skew_u, skew_v, angles = [], [], []
    for support in problem.expanded_supports():
        if isinstance(support, SkewSupport):
            i = vertex[support.point]
            skew_u.append(u_dofs[i])
            skew_v.append(v_dofs[i])
            angles.append(np.arctan2(support.direction[1], support.direction[0]))
            _add_group(groups, f"{support.point}_across", np.array([v_dofs[i]]))
            continue
        for c in support.components:
            if support.where in vertex:
                dofs = np.array([(u_dofs if c == "u" else v_dofs)[vertex[support.where]]])
            else:
                dofs = boundary_dofs(basis, support.where, (c,))
            _add_group(groups, f"{support.where}_{c}", dofs)
    skew = set(skew_u) | set(skew_v)
    for name, dofs in groups.items():
        if not name.endswith("_across") and skew & set(dofs.tolist()):
            raise ValueError(f"{name}: a skew-supported point lies on it; its u, v are turned "
                             "to the skew frame and cannot also be held or prescribed in x-y")
    _check_shared(groups, values)
    T = (rotation_matrix(ndofs, skew_u, skew_v, angles) if skew_u
         else sp.identity(ndofs, format="csr"))
    fixed = np.concatenate([groups[n] for n in groups]) if groups else np.zeros(0, int)
    prescribed = np.concatenate([values.get(n, np.zeros(groups[n].size)) for n in groups]) \
        if groups else np.zeros(0)
    _check_rigid_motion(basis, T, fixed, ndofs)
    system = System(ndofs, pinned.coupled.internal, external, fixed, prescribed,
                    energy=pinned.coupled.strain_energy, symmetric=True)
    if skew_u:
        system = in_rotated_frame(system, T)
    supports = {n: int(d[0]) for n, d in groups.items() if d.size == 1}
    return DescribedModel(problem, membrane, pinned.lines, pinned.coupled, system, T,
                          supports, groups)


@dataclass(frozen=True)
class DescribedResult(GlobalResult):
    """The converged global analysis of a description: a
    :class:`~skwrinkle.problems.global_model.GlobalResult`, its reactions keyed by the
    support names."""


def likely_causes(problem: MembraneProblem) -> str:
    """One clause naming what most likely stops the global analysis of ``problem``."""
    causes = [f"Pin on {p.boundary!r} has load 0: an unloaded cable has no stiffness across "
              "it (its tip is a mechanism)" for p in problem.pins if p.load == 0]
    causes.append(f"check the loads against E t = {problem.E * problem.thickness:g} N/mm "
                  "(a small-strain membrane needs strains well under "
                  f"{SMALL_STRAIN_LIMIT:g}), or give a larger max_iter or a smaller increment")
    return "likely at fault: " + "; ".join(causes)


def solve_description(problem: MembraneProblem, progress=None, *, solver=None, solve=None,
                      **stepping) -> DescribedResult:
    """Global analysis of a description: build the model, step the loads with Newton,
    collect the result (as :func:`skwrinkle.problems.corner.solve_global` does).

    Parameters
    ----------
    problem : MembraneProblem
        The membrane, its loads, supports, pins and cables.
    progress : callable, optional
        Called with every load increment (e.g. :func:`skwrinkle.solvers.print_progress`).
    solver : LinearSolver, str or None
        The linear solver of :func:`skwrinkle.solvers.load_stepping`.
    **stepping
        Options of :func:`skwrinkle.solvers.load_stepping` (``increment`` defaults to
        1, the full load at once, cut back only when Newton fails, as
        :func:`~skwrinkle.problems.corner.solve_global`; ``rtol`` to 1e-8, ``max_iter``
        to 30).

    Returns
    -------
    DescribedResult
        Displacements in x-y axes, the membrane's stresses, strains and states, the load
        path, the reactions by support name and the wall times.

    Raises
    ------
    NonConvergenceError
        If the load stepping stops; ``x`` holds the last converged state in x-y axes.
    """
    solver = renamed_keyword(solver, solve, new="solver", old="solve", where="solve_description")
    t0 = time.perf_counter()
    model = described_model(problem)
    t1 = time.perf_counter()
    path, x = membrane_load_path(model, lambda: likely_causes(problem), progress, solver,
                                 **stepping)
    t2 = time.perf_counter()
    forces = model.system.reactions(path.x, internal_force=path.internal_force)
    fixed = model.system.fixed
    reactions, counted = {}, set()
    for name, dofs in model.groups.items():           # a shared dof counts in its first group
        own = np.array([d for d in dofs.tolist() if d not in counted], dtype=np.int64)
        counted.update(own.tolist())
        reactions[name] = float(forces[np.searchsorted(fixed, own)].sum())
    result = DescribedResult(model, x, model.membrane.result(x[:model.membrane.ndofs]), path,
                             reactions, {})
    t3 = time.perf_counter()
    object.__setattr__(result, "seconds", {"build": t1 - t0, "solve": t2 - t1,
                                           "postprocess": t3 - t2})
    warn_large_strain(result)
    return result
